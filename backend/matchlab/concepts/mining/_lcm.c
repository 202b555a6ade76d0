/*
 * Closed item sets of a 0/1 incidence matrix by LCM: the C twin of the bitset miner in
 * matchlab/concepts/mining/closed.py (thesis §4.3.3, Listing 4.8: the maximal hubs are the closed sets).
 *
 * ClosedSets(matrix, n, k, min_support, chunk=65536, compress=True) takes a C-contiguous buffer of
 * n * k bytes, the (n, k) matrix row-major (non-zero = 1), and is an iterator of chunks
 *     (masks: bytes, supports: bytes, count: int)
 * with masks (count, ceil(k / 64)) native-endian uint64 (bit j of a row = column j, in the input's
 * column order) and supports (count,) int64. Every closed set with at least min_support rows is
 * produced exactly once, in no particular order; the set shared by every row (the closure of the
 * empty set) is produced when it is not empty, the empty set never. Each call of next() runs the
 * search without the GIL until a chunk is full, so memory stays bounded however many sets exist.
 *
 * The search is LCM's prefix-preserving closure extension (Uno et al., 2004), depth first with an
 * explicit stack so that it can stop between chunks:
 *   - items (columns) are mined in increasing support; a node is a closed set P, its core
 *     position, and for every item e frequent among P's rows and not in P the bitset
 *     T(P) & T(e) (one bit per row of P), with its support;
 *   - a candidate P + j (j after the core) is rejected when an earlier item of the node contains
 *     all of T(P + j): its closure would then not be prefix-preserving, and that closed set is
 *     reached from another parent. Only the node's items can be in any child's closure (a closure
 *     item has at least min_support rows among P's), so the test is over the node's list only;
 *   - an accepted child's later items with the same support as T(P + j) are its closure, the
 *     other frequent ones its extensions; a child with no frequent later item is a leaf: it is
 *     reported and not pushed (nor are its earlier items computed).
 * With popcnt and BMI2 (checked at run time), a child's bitsets are compressed to the rows of
 * T(P + j) with pext, so deep nodes, whose supports are near min_support, AND and count
 * ceil(support / 64) words instead of ceil(n / 64). compress=False (or a CPU without them) runs the
 * portable build of the same search, uncompressed; the tests run both. Working memory is one node
 * per depth: at most (depth + 1) * (mined items) * ceil(n / 64) words, far less once compressed.
 *
 * format_sets(masks, supports, count, k, kind, tokens, min_size=0, max_size=-1) writes such a chunk
 * as text, one closed set a line, in C (the hubs CLI streams it: formatting in Python would cost
 * more than the search): kind 0 is the FIMI format "i j k (support)", kind 1 JSON Lines
 * {"variables": [...], "support": s}; tokens[j] is column j's text (its index for FIMI, its JSON
 * string for JSON Lines). Returns (bytes, lines written); sets outside [min_size, max_size] are skipped.
 *
 * Compiled with -DLCM_NO_PYTHON the file is the bare search and formatter, no Python: the plain-C
 * reference driver of benchmarks/hubs.py (benchmarks/lcm_driver.c) includes it as it is.
 */
#ifndef LCM_NO_PYTHON
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#else
#include <stddef.h>
typedef ptrdiff_t Py_ssize_t;
#define PyObject_HEAD
#endif
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define LCM_X86 1
#define INLINE static inline __attribute__((always_inline))
#else
#define INLINE static inline
#endif

typedef struct {
    int nitems, first, next, w; /* list length, core position (first candidate), next candidate, words */
    int *items;                 /* (nitems,) mined item indices, ascending */
    int64_t *sup;               /* (nitems,) |T(P) & T(item)| */
    uint64_t *bits;             /* (nitems, w) T(P) & T(item), in the node's row coordinates */
    size_t cap;                 /* words allocated in bits */
    uint64_t *closed;           /* (kw,) the closed set P, input column order */
} Level;

typedef struct {
    PyObject_HEAD
    int k, kw, nmined, W, depth;
    int64_t minsup;
    int *orig;           /* (nmined,) input column of each mined item */
    Level *levels;       /* (nmined + 1,) */
    uint64_t *scratch;   /* (nmined, W) a candidate's products with the node's items */
    int64_t *ssup;       /* (nmined,) their supports */
    int *spos;           /* (nmined,) their positions in the node's list */
    int *wordpop;        /* (W,) popcount of each word of the candidate's bitset */
    int *closure;        /* (nmined,) positions of a candidate's closure items */
    uint64_t *out;       /* (chunk, kw) masks of the current chunk */
    int64_t *out_sup;    /* (chunk,) */
    Py_ssize_t chunk, count;
    int compress, done, running, failed;
} Miner;

/* ---- word kernels (inlined into both the generic and the popcnt/BMI2 search) ---- */

INLINE int is_subset(const uint64_t *t, const uint64_t *b, int w) {
    for (int i = 0; i < w; i++)
        if (t[i] & ~b[i]) return 0;
    return 1;
}

INLINE int64_t and_count(const uint64_t *t, const uint64_t *b, uint64_t *dst, int w) {
    int64_t c = 0;
    for (int i = 0; i < w; i++) {
        uint64_t u = t[i] & b[i];
        dst[i] = u;
        c += __builtin_popcountll(u);
    }
    return c;
}

#ifdef LCM_X86
__attribute__((target("bmi2"))) static inline uint64_t pext64(uint64_t x, uint64_t m) { return _pext_u64(x, m); }
#else
static inline uint64_t pext64(uint64_t x, uint64_t m) { (void)x; (void)m; return 0; } /* never called */
#endif

/* x's bits at the set bits of m (w words, wordpop[i] = popcount(m[i])), packed end to end */
INLINE void compress_bits(const uint64_t *x, const uint64_t *m, const int *wordpop, int w, uint64_t *dst) {
    uint64_t acc = 0;
    int fill = 0, q = 0;
    for (int i = 0; i < w; i++) {
        int c = wordpop[i];
        if (c == 0) continue;
        uint64_t v = pext64(x[i], m[i]);
        acc |= v << fill;
        if (fill + c >= 64) {
            dst[q++] = acc;
            acc = fill ? v >> (64 - fill) : 0;
            fill += c - 64;
        } else {
            fill += c;
        }
    }
    if (fill) dst[q] = acc;
}

static int grow(Level *L, size_t words) {
    if (words <= L->cap) return 0;
    size_t cap = words > 2 * L->cap ? words : 2 * L->cap;
    uint64_t *p = realloc(L->bits, cap * sizeof(uint64_t));
    if (!p) return -1;
    L->bits = p;
    L->cap = cap;
    return 0;
}

INLINE void emit(Miner *M, const uint64_t *mask, int64_t support) {
    memcpy(M->out + M->count * M->kw, mask, (size_t)M->kw * sizeof(uint64_t));
    M->out_sup[M->count++] = support;
}

/* One candidate of the top node: report P + j's closure if prefix-preserving, push it if it has
   extensions. Returns -1 when out of memory. */
INLINE int visit(Miner *M, Level *L, int a, const int fast) {
    const int w = L->w, kw = M->kw;
    const uint64_t *t = L->bits + (size_t)a * w;
    const int64_t s = L->sup[a], minsup = M->minsup;
    for (int b = 0; b < a; b++)
        if (L->sup[b] >= s && is_subset(t, L->bits + (size_t)b * w, w)) return 0;
    /* later items: closure (same support) or extensions; slots from a leave room for the earlier */
    int nlater = 0, nclosure = 0;
    for (int b = a + 1; b < L->nitems; b++) {
        int slot = a + nlater;
        int64_t c = and_count(t, L->bits + (size_t)b * w, M->scratch + (size_t)slot * w, w);
        if (c == s) {
            M->closure[nclosure++] = b;
        } else if (c >= minsup) {
            M->ssup[slot] = c;
            M->spos[slot] = b;
            nlater++;
        }
    }
    Level *C = L + 1; /* the child's mask is built in place even for a leaf */
    for (int i = 0; i < kw; i++) C->closed[i] = L->closed[i];
    int col = M->orig[L->items[a]];
    C->closed[col >> 6] |= 1ULL << (col & 63);
    for (int i = 0; i < nclosure; i++) {
        col = M->orig[L->items[M->closure[i]]];
        C->closed[col >> 6] |= 1ULL << (col & 63);
    }
    emit(M, C->closed, s);
    if (nlater == 0) return 0;
    int nearlier = 0;
    for (int b = 0; b < a; b++) {
        int64_t c = and_count(t, L->bits + (size_t)b * w, M->scratch + (size_t)nearlier * w, w);
        if (c >= minsup) {
            M->ssup[nearlier] = c;
            M->spos[nearlier] = b;
            nearlier++;
        }
    }
    int cw = w;
    if (fast) {
        int fw = (int)((s + 63) / 64);
        if (fw < w) {
            cw = fw;
            for (int i = 0; i < w; i++) M->wordpop[i] = __builtin_popcountll(t[i]);
        }
    }
    int total = nearlier + nlater;
    if (grow(C, (size_t)total * cw) < 0) return -1;
    C->nitems = total;
    C->first = C->next = nearlier;
    C->w = cw;
    for (int r = 0; r < total; r++) {
        int slot = r < nearlier ? r : a + (r - nearlier);
        C->items[r] = L->items[M->spos[slot]];
        C->sup[r] = M->ssup[slot];
        const uint64_t *src = M->scratch + (size_t)slot * w;
        if (cw < w)
            compress_bits(src, t, M->wordpop, w, C->bits + (size_t)r * cw);
        else
            memcpy(C->bits + (size_t)r * cw, src, (size_t)w * sizeof(uint64_t));
    }
    M->depth++;
    return 0;
}

/* Depth-first search until the chunk is full (1), the search is over (0) or memory ran out (-1). */
INLINE int search_body(Miner *M, const int fast) {
    while (M->depth >= 0) {
        if (M->count >= M->chunk) return 1;
        Level *L = M->levels + M->depth;
        if (L->next >= L->nitems) {
            M->depth--;
            continue;
        }
        if (visit(M, L, L->next++, fast) < 0) return -1;
    }
    return 0;
}

static int search_generic(Miner *M) { return search_body(M, 0); }

#ifdef LCM_X86
__attribute__((target("popcnt,bmi2"))) static int search_fast(Miner *M) { return search_body(M, 1); }
static int have_fast(void) { return __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("bmi2"); }
#else
static int search_fast(Miner *M) { return search_body(M, 0); }
static int have_fast(void) { return 0; }
#endif

static int use_fast;

/* ---- set-up: column bitsets, mining order, root node ---- */

typedef struct {
    int64_t support;
    int column;
} Ranked;

/* increasing support, then column: the rarest items' subtrees are the smallest */
static int by_support(const void *x, const void *y) {
    const Ranked *a = x, *b = y;
    if (a->support != b->support) return a->support < b->support ? -1 : 1;
    return (a->column > b->column) - (a->column < b->column);
}

/* Builds the root from the (n, k) bytes; needs no Python object (runs without the GIL). */
static int prepare(Miner *M, const unsigned char *data, Py_ssize_t n, int k) {
    const int W = (int)((n + 63) / 64);
    uint64_t *cols = calloc((size_t)k * (W ? W : 1), sizeof(uint64_t));
    int64_t *support = calloc(k ? k : 1, sizeof(int64_t));
    Ranked *order = malloc((k ? k : 1) * sizeof(Ranked));
    if (!cols || !support || !order) goto fail;
    for (Py_ssize_t r = 0; r < n; r++) {
        const unsigned char *row = data + r * k;
        uint64_t bit = 1ULL << (r & 63);
        size_t word = (size_t)(r >> 6);
        for (int j = 0; j < k; j++)
            if (row[j]) cols[(size_t)j * W + word] |= bit;
    }
    for (int j = 0; j < k; j++) {
        int64_t c = 0;
        for (int i = 0; i < W; i++) c += __builtin_popcountll(cols[(size_t)j * W + i]);
        support[j] = c;
    }
    int nmined = 0;
    for (int j = 0; j < k; j++)
        if (support[j] >= M->minsup && support[j] < n) {
            order[nmined].support = support[j];
            order[nmined++].column = j;
        }
    qsort(order, nmined, sizeof(Ranked), by_support);

    M->W = W;
    M->nmined = nmined;
    int levels = nmined + 1;
    M->orig = malloc((nmined ? nmined : 1) * sizeof(int));
    M->levels = calloc(levels + 1, sizeof(Level));
    M->scratch = malloc((size_t)(nmined ? nmined : 1) * (W ? W : 1) * sizeof(uint64_t));
    M->ssup = malloc((nmined ? nmined : 1) * sizeof(int64_t));
    M->spos = malloc((nmined ? nmined : 1) * sizeof(int));
    M->closure = malloc((nmined ? nmined : 1) * sizeof(int));
    M->wordpop = malloc((W ? W : 1) * sizeof(int));
    if (!M->orig || !M->levels || !M->scratch || !M->ssup || !M->spos || !M->closure || !M->wordpop) goto fail;
    for (int d = 0; d <= levels; d++) {
        Level *L = M->levels + d;
        L->items = malloc((nmined ? nmined : 1) * sizeof(int));
        L->sup = malloc((nmined ? nmined : 1) * sizeof(int64_t));
        L->closed = calloc(M->kw, sizeof(uint64_t));
        if (!L->items || !L->sup || !L->closed) goto fail;
    }
    Level *root = M->levels;
    if (grow(root, (size_t)nmined * W) < 0) goto fail;
    root->nitems = nmined;
    root->first = root->next = 0;
    root->w = W;
    for (int i = 0; i < nmined; i++) {
        int j = order[i].column;
        M->orig[i] = j;
        root->items[i] = i;
        root->sup[i] = support[j];
        memcpy(root->bits + (size_t)i * W, cols + (size_t)j * W, (size_t)W * sizeof(uint64_t));
    }
    int everywhere = 0;
    for (int j = 0; j < k; j++)
        if (n > 0 && support[j] == n) {
            root->closed[j >> 6] |= 1ULL << (j & 63);
            everywhere = 1;
        }
    if (everywhere) emit(M, root->closed, n);
    M->depth = 0;
    free(cols);
    free(support);
    free(order);
    return 0;
fail:
    free(cols);
    free(support);
    free(order);
    return -1;
}

#ifndef LCM_NO_PYTHON
static void miner_free_buffers(Miner *M) {
    if (M->levels) {
        for (int d = 0; d <= M->nmined + 1; d++) {
            free(M->levels[d].items);
            free(M->levels[d].sup);
            free(M->levels[d].bits);
            free(M->levels[d].closed);
        }
    }
    free(M->levels);
    free(M->orig);
    free(M->scratch);
    free(M->ssup);
    free(M->spos);
    free(M->closure);
    free(M->wordpop);
    free(M->out);
    free(M->out_sup);
    M->levels = NULL;
    M->orig = NULL;
    M->scratch = NULL;
    M->ssup = NULL;
    M->spos = NULL;
    M->closure = NULL;
    M->wordpop = NULL;
    M->out = NULL;
    M->out_sup = NULL;
}
#endif

/* ---- text: one closed set a line ---- */

typedef struct {
    char *buf;
    size_t len, cap;
} Text;

static int text_reserve(Text *t, size_t more) {
    if (t->len + more <= t->cap) return 0;
    size_t cap = t->cap ? t->cap : 1 << 16;
    while (cap < t->len + more) cap *= 2;
    char *p = realloc(t->buf, cap);
    if (!p) return -1;
    t->buf = p;
    t->cap = cap;
    return 0;
}

INLINE char *put_int(char *p, int64_t v) {
    char tmp[24];
    int n = 0;
    if (v < 0) {
        *p++ = '-';
        v = -v;
    }
    do {
        tmp[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    while (n) *p++ = tmp[--n];
    return p;
}

/* Appends the sets of one chunk to out; returns the lines written or -1 when out of memory.
   masks (count, kw) uint64, tok/toklen (k,) column texts; max_size < 0: no upper bound. */
static Py_ssize_t format_sets(const uint64_t *masks, const int64_t *sup, Py_ssize_t count, int k, int kw, int kind,
                              const char *const *tok, const int *toklen, int min_size, int max_size, Text *out) {
    static const char open[] = "{\"variables\": [", close[] = "], \"support\": ";
    size_t longest = 64;
    for (int j = 0; j < k; j++) longest += (size_t)toklen[j] + 2;
    Py_ssize_t lines = 0;
    for (Py_ssize_t r = 0; r < count; r++) {
        const uint64_t *m = masks + (size_t)r * kw;
        int size = 0;
        for (int i = 0; i < kw; i++) size += __builtin_popcountll(m[i]);
        if (size < min_size || (max_size >= 0 && size > max_size)) continue;
        if (text_reserve(out, longest) < 0) return -1;
        char *p = out->buf + out->len;
        if (kind == 1) {
            memcpy(p, open, sizeof open - 1);
            p += sizeof open - 1;
        }
        int first = 1;
        for (int i = 0; i < kw; i++) {
            uint64_t w = m[i];
            while (w) {
                int j = (i << 6) + __builtin_ctzll(w);
                w &= w - 1;
                if (!first) {
                    if (kind == 1) *p++ = ',';
                    *p++ = ' ';
                }
                first = 0;
                memcpy(p, tok[j], (size_t)toklen[j]);
                p += toklen[j];
            }
        }
        if (kind == 1) {
            memcpy(p, close, sizeof close - 1);
            p += sizeof close - 1;
            p = put_int(p, sup[r]);
            *p++ = '}';
        } else {
            *p++ = ' ';
            *p++ = '(';
            p = put_int(p, sup[r]);
            *p++ = ')';
        }
        *p++ = '\n';
        out->len = (size_t)(p - out->buf);
        lines++;
    }
    return lines;
}

#ifndef LCM_NO_PYTHON
/* ---- the Python type ---- */

static void miner_dealloc(Miner *M) {
    miner_free_buffers(M);
    Py_TYPE(M)->tp_free((PyObject *)M);
}

static PyObject *miner_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"matrix", "n", "k", "min_support", "chunk", "compress", NULL};
    Py_buffer view;
    Py_ssize_t n, k, chunk = 65536;
    long long minsup;
    int compress = 1;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "y*nnL|np", kwlist, &view, &n, &k, &minsup, &chunk, &compress))
        return NULL;
    if (n < 0 || k < 0 || k > INT32_MAX / 2 || view.len != n * k) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_ValueError, "matrix must be a buffer of n * k bytes, (n, k) row-major");
        return NULL;
    }
    if (minsup < 1 || chunk < 1) {
        PyBuffer_Release(&view);
        PyErr_SetString(PyExc_ValueError, "min_support and chunk must be at least 1");
        return NULL;
    }
    Miner *M = (Miner *)type->tp_alloc(type, 0);
    if (!M) {
        PyBuffer_Release(&view);
        return NULL;
    }
    M->k = (int)k;
    M->kw = (int)((k + 63) / 64);
    if (M->kw == 0) M->kw = 1;
    M->minsup = minsup;
    M->chunk = chunk;
    M->compress = compress;
    M->depth = -1;
    M->nmined = -1; /* no levels yet */
    M->out = malloc((size_t)chunk * M->kw * sizeof(uint64_t));
    M->out_sup = malloc((size_t)chunk * sizeof(int64_t));
    int rc = -1;
    if (M->out && M->out_sup) {
        if (n < minsup || k == 0) {
            rc = 0; /* nothing to mine */
            M->done = 1;
        } else {
            Py_BEGIN_ALLOW_THREADS
            rc = prepare(M, (const unsigned char *)view.buf, n, (int)k);
            Py_END_ALLOW_THREADS
        }
    }
    PyBuffer_Release(&view);
    if (rc < 0) {
        Py_DECREF(M);
        return PyErr_NoMemory();
    }
    return (PyObject *)M;
}

static PyObject *miner_next(Miner *M) {
    if (M->running) {
        PyErr_SetString(PyExc_RuntimeError, "ClosedSets is already running in another thread");
        return NULL;
    }
    if (M->failed) return PyErr_NoMemory();
    if (!M->done) {
        int rc;
        M->running = 1;
        Py_BEGIN_ALLOW_THREADS
        rc = use_fast && M->compress ? search_fast(M) : search_generic(M);
        Py_END_ALLOW_THREADS
        M->running = 0;
        if (rc < 0) {
            M->failed = 1;
            return PyErr_NoMemory();
        }
        if (rc == 0) M->done = 1;
    }
    if (M->count == 0) return NULL; /* StopIteration */
    PyObject *masks = PyBytes_FromStringAndSize((const char *)M->out, M->count * M->kw * (Py_ssize_t)sizeof(uint64_t));
    PyObject *sups = PyBytes_FromStringAndSize((const char *)M->out_sup, M->count * (Py_ssize_t)sizeof(int64_t));
    if (!masks || !sups) {
        Py_XDECREF(masks);
        Py_XDECREF(sups);
        return NULL;
    }
    Py_ssize_t count = M->count;
    M->count = 0;
    return Py_BuildValue("(NNn)", masks, sups, count);
}

static PyObject *miner_get_compressed(Miner *M, void *closure) {
    (void)closure;
    return PyBool_FromLong(use_fast && M->compress);
}

/* (root candidates done, root candidates): how far the search is, by its top-level subtrees */
static PyObject *miner_get_progress(Miner *M, void *closure) {
    (void)closure;
    if (M->nmined < 0 || !M->levels) return Py_BuildValue("(ii)", 0, 0);
    int total = M->levels[0].nitems;
    /* a root candidate below which the search still is (depth > 0) is not done yet */
    int done = M->done || M->depth < 0 ? total : M->levels[0].next - (M->depth > 0 ? 1 : 0);
    return Py_BuildValue("(ii)", done < 0 ? 0 : done, total);
}

static PyGetSetDef miner_getset[] = {
    {"compressed", (getter)miner_get_compressed, NULL, "whether the popcnt/BMI2 search (compressed children) runs", NULL},
    {"progress", (getter)miner_get_progress, NULL, "(root candidates done, root candidates)", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject MinerType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "matchlab.concepts.mining._lcm.ClosedSets",
    .tp_basicsize = sizeof(Miner),
    .tp_dealloc = (destructor)miner_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "ClosedSets(matrix, n, k, min_support, chunk=65536, compress=True): iterator of "
              "(masks bytes (count, ceil(k/64)) uint64, supports bytes (count,) int64, count)",
    .tp_iter = PyObject_SelfIter,
    .tp_iternext = (iternextfunc)miner_next,
    .tp_getset = miner_getset,
    .tp_new = miner_new,
};

/* One text buffer kept between calls, so a stream of chunks does not grow a new one each time;
   claimed and released with the GIL held, a concurrent call formats into its own. */
static Text kept;
static int kept_busy;

static PyObject *py_format_sets(PyObject *self, PyObject *args, PyObject *kwds) {
    (void)self;
    static char *kwlist[] = {"masks", "supports", "count", "k", "kind", "tokens", "min_size", "max_size", NULL};
    Py_buffer mv, sv;
    Py_ssize_t count, k;
    int kind, min_size = 0, max_size = -1;
    PyObject *tokens;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "y*y*nniO|ii", kwlist, &mv, &sv, &count, &k, &kind, &tokens,
                                     &min_size, &max_size))
        return NULL;
    PyObject *result = NULL, *seq = NULL;
    const char **tok = NULL;
    int *toklen = NULL;
    int own = kept_busy;
    Text out = {NULL, 0, 0};
    if (!own) {
        kept_busy = 1;
        out = kept;
        out.len = 0;
    }
    int kw = (int)((k + 63) / 64);
    if (kw == 0) kw = 1;
    if (k < 0 || count < 0 || (kind != 0 && kind != 1) || mv.len != count * kw * (Py_ssize_t)sizeof(uint64_t) ||
        sv.len != count * (Py_ssize_t)sizeof(int64_t)) {
        PyErr_SetString(PyExc_ValueError, "masks must be (count, ceil(k/64)) uint64, supports (count,) int64, kind 0 or 1");
        goto done;
    }
    seq = PySequence_Fast(tokens, "tokens must be a sequence of bytes");
    if (!seq) goto done;
    if (PySequence_Fast_GET_SIZE(seq) != k) {
        PyErr_SetString(PyExc_ValueError, "one token per column");
        goto done;
    }
    tok = malloc((k ? k : 1) * sizeof(char *));
    toklen = malloc((k ? k : 1) * sizeof(int));
    if (!tok || !toklen) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t j = 0; j < k; j++) {
        PyObject *t = PySequence_Fast_GET_ITEM(seq, j);
        char *b;
        Py_ssize_t n;
        if (PyBytes_AsStringAndSize(t, &b, &n) < 0) goto done;
        tok[j] = b;
        toklen[j] = (int)n;
    }
    Py_ssize_t lines;
    Py_BEGIN_ALLOW_THREADS
    lines = format_sets((const uint64_t *)mv.buf, (const int64_t *)sv.buf, count, (int)k, kw, kind, tok, toklen,
                        min_size, max_size, &out);
    Py_END_ALLOW_THREADS
    if (lines < 0) {
        PyErr_NoMemory();
        goto done;
    }
    result = Py_BuildValue("(y#n)", out.buf ? out.buf : "", (Py_ssize_t)out.len, lines);
done:
    if (own) {
        free(out.buf);
    } else {
        kept = out;
        kept_busy = 0;
    }
    free(tok);
    free(toklen);
    Py_XDECREF(seq);
    PyBuffer_Release(&mv);
    PyBuffer_Release(&sv);
    return result;
}

static PyMethodDef methods[] = {
    {"format_sets", (PyCFunction)(void (*)(void))py_format_sets, METH_VARARGS | METH_KEYWORDS,
     "format_sets(masks, supports, count, k, kind, tokens, min_size=0, max_size=-1) -> (bytes, lines): "
     "kind 0 FIMI 'i j (s)', kind 1 JSON Lines"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_lcm", "LCM closed item sets over bitsets", -1, methods};

PyMODINIT_FUNC PyInit__lcm(void) {
    use_fast = have_fast();
    if (PyType_Ready(&MinerType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Py_INCREF(&MinerType);
    if (PyModule_AddObject(m, "ClosedSets", (PyObject *)&MinerType) < 0) {
        Py_DECREF(&MinerType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
#endif /* LCM_NO_PYTHON */
