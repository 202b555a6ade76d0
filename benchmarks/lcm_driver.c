/*
 * The plain-C reference of `matchlab hubs`: the same LCM kernel (backend/matchlab/concepts/mining/_lcm.c,
 * included as it is, without Python) behind a thin driver that reads the incidence CSV, mines every
 * closed set with at least MIN_SUPPORT rows and writes them to stdout, one a line, in FIMI text
 * ("i j k (support)", 0-based column indices) or JSON Lines. It is what a C program doing the CLI's
 * work as a whole process costs; benchmarks/hubs.py times both and prints the ratio.
 *
 *     cc -O2 -o lcm_driver benchmarks/lcm_driver.c
 *     ./lcm_driver F.csv MIN_SUPPORT [fimi|jsonl] > out
 *
 * The CSV is `matchlab hubs --incidence`'s: a header "primitive,<variable>,..." then one row per
 * primitive, its name and a 0 or 1 per variable. Variable names are written as they are in JSON
 * Lines (the benchmark's names need no escaping).
 */
#define LCM_NO_PYTHON
#include "../backend/matchlab/concepts/mining/_lcm.c"

#include <stdio.h>

static char *slurp(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 20, n = 0;
    char *buf = malloc(cap + 1);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
        n += got;
        if (n == cap) {
            char *p = realloc(buf, 2 * cap + 1);
            if (!p) { free(buf); buf = NULL; break; }
            buf = p;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf) buf[n] = 0;
    *len = n;
    return buf;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s F.csv MIN_SUPPORT [fimi|jsonl]\n", argv[0]);
        return 2;
    }
    int kind = argc > 3 && strcmp(argv[3], "jsonl") == 0;
    long long minsup = atoll(argv[2]);
    size_t len;
    char *csv = slurp(argv[1], &len);
    if (!csv || minsup < 1) {
        fprintf(stderr, "cannot read %s or bad MIN_SUPPORT\n", argv[1]);
        return 2;
    }
    /* header: the columns after the first name the variables */
    char *p = csv, *eol = strchr(p, '\n');
    if (!eol) eol = csv + len;
    int k = 0;
    for (char *q = p; q < eol; q++) k += *q == ',';
    char **names = malloc((k ? k : 1) * sizeof(char *));
    int *namelen = malloc((k ? k : 1) * sizeof(int));
    {
        char *q = strchr(p, ',');
        for (int j = 0; j < k; j++) {
            char *start = q + 1, *end = start;
            while (end < eol && *end != ',' && *end != '\r') end++;
            names[j] = start;
            namelen[j] = (int)(end - start);
            q = end;
        }
    }
    /* rows: skip the name, then one byte per cell */
    size_t cap = 1024, n = 0;
    unsigned char *matrix = malloc(cap * (k ? k : 1));
    for (p = eol + (*eol == '\n'); p < csv + len;) {
        eol = strchr(p, '\n');
        if (!eol) eol = csv + len;
        char *q = memchr(p, ',', (size_t)(eol - p));
        if (q) {
            if (n == cap) {
                cap *= 2;
                matrix = realloc(matrix, cap * k);
            }
            unsigned char *row = matrix + n * k;
            int j = 0;
            for (q++; q < eol && j < k; q++)
                if (*q == '0' || *q == '1') row[j++] = *q == '1';
            if (j != k) {
                fprintf(stderr, "row %zu: expected %d cells\n", n + 1, k);
                return 2;
            }
            n++;
        }
        p = eol + 1;
    }
    /* column texts: indices for FIMI, JSON strings for JSON Lines */
    char **tok = malloc((k ? k : 1) * sizeof(char *));
    int *toklen = malloc((k ? k : 1) * sizeof(int));
    for (int j = 0; j < k; j++) {
        tok[j] = malloc((size_t)namelen[j] + 24);
        toklen[j] = kind ? sprintf(tok[j], "\"%.*s\"", namelen[j], names[j]) : sprintf(tok[j], "%d", j);
    }

    use_fast = have_fast();
    Miner M;
    memset(&M, 0, sizeof M);
    M.k = k;
    M.kw = (k + 63) / 64 ? (k + 63) / 64 : 1;
    M.minsup = minsup;
    M.chunk = 65536;
    M.compress = 1;
    M.depth = -1;
    M.nmined = -1;
    M.out = malloc((size_t)M.chunk * M.kw * sizeof(uint64_t));
    M.out_sup = malloc((size_t)M.chunk * sizeof(int64_t));
    if ((long long)n >= minsup && k > 0 && prepare(&M, matrix, (Py_ssize_t)n, k) < 0) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    Text out = {NULL, 0, 0};
    long long total = 0;
    for (int rc = (long long)n >= minsup && k > 0;;) {
        if (rc) rc = use_fast ? search_fast(&M) : search_generic(&M);
        if (rc < 0 || format_sets(M.out, M.out_sup, M.count, k, M.kw, kind, (const char *const *)tok, toklen, 0, -1,
                                  &out) < 0) {
            fprintf(stderr, "out of memory\n");
            return 1;
        }
        total += M.count;
        M.count = 0;
        fwrite(out.buf, 1, out.len, stdout);
        out.len = 0;
        if (rc == 0) break;
    }
    fprintf(stderr, "%lld closed sets\n", total);
    return 0;
}
