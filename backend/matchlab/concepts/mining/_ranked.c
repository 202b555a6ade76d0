/*
 * The ranked exact hub search of matchlab/concepts/mining/ranked.py in C (thesis §4.3.4, §4.7): the best
 * `top` combinations of `size` significant variables by the full ranking key
 *     specificity (g / (g + b)), then contained primitives (g + b), then smaller variable indices,
 * where g and b count the desirable and undesirable primitives containing the combination.
 * ranked.py documents the bounds; this file is their word-level twin, tested against the numpy
 * engine and brute force (tests/concepts/test_ranked.py).
 *
 * Search(columns, k, W, wd, items, c_min, min_support, min_specificity, top, closed)
 *   columns: bytes of k * W native uint64, one bitset per variable: the desirable primitives in
 *            words [0, wd), the undesirable ones in [wd, W);
 *   items:   bytes of int32, the (ascending) variables that may enter a combination.
 * .begin(size, seeds)  starts the search for one size; seeds (bytes of int32, rows of size - 1
 *                      variables, e.g. the best hubs of the size below) are extended by every item
 *                      first, so the threshold is high before the search starts;
 * .step(max_nodes)     runs the depth-first search without the GIL for at most max_nodes node
 *                      expansions; True when the search is over (the entries are then exact);
 * .entries()           [(indices, g, b), ...] best first;
 * .nodes, .evaluated, .root_done, .root_total  counters (expanded nodes, combinations scored,
 *                      progress among the root's children).
 *
 * The search state is an explicit stack of levels (one per depth), so a search can stop between
 * steps (progress, cancellation, a time budget) and resume.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int n, next;       /* candidates, next position of `order` to visit */
    int64_t gmax;      /* max g over the candidates */
    int *pos;          /* (n,) item positions, ascending */
    int64_t *g, *b;    /* (n,) counts of node + candidate */
    uint64_t *bits;    /* (n, W) bitsets of node + candidate */
    int *order;        /* (n,) visiting order: g descending, then position */
} Level;

typedef struct {
    PyObject_HEAD
    int k, W, wd, nitems, top, closed, size, levels_alloc, depth, done, running;
    int64_t c_min, min_support;
    double min_spec;
    uint64_t *cols;    /* (k, W) */
    int *items;        /* (nitems,) variable of each item position */
    int64_t *ig, *ib;  /* (nitems,) counts of each item */
    Level *lv;         /* (levels_alloc,) */
    int *prefix;       /* (levels_alloc + 1,) variables of the current path */
    uint64_t *acc;     /* (W,) scratch */
    uint64_t *sortkey; /* (nitems,) scratch */
    /* heap of the best `top` entries, the worst at the root */
    int hn;
    int64_t *hg, *hc;
    int *hidx;         /* (top, size) */
    int *tmp;          /* (size,) scratch tuple */
    long long nodes, evaluated;
    int root_done;
} Search;

static inline int64_t popc(const uint64_t *w, int from, int to) {
    int64_t c = 0;
    for (int i = from; i < to; i++) c += __builtin_popcountll(w[i]);
    return c;
}

/* > 0 when entry 1 ranks above entry 2: specificity, then contained, then smaller indices */
static int cmp_key(int64_t g1, int64_t c1, const int *i1, int64_t g2, int64_t c2, const int *i2, int len) {
    int64_t x = g1 * c2, y = g2 * c1;
    if (x != y) return x > y ? 1 : -1;
    if (c1 != c2) return c1 > c2 ? 1 : -1;
    for (int i = 0; i < len; i++)
        if (i1[i] != i2[i]) return i1[i] < i2[i] ? 1 : -1;
    return 0;
}

static int heap_worse(Search *S, int a, int b) { /* entry a ranks below entry b */
    return cmp_key(S->hg[a], S->hc[a], S->hidx + (size_t)a * S->size, S->hg[b], S->hc[b],
                   S->hidx + (size_t)b * S->size, S->size) < 0;
}

static void heap_swap(Search *S, int a, int b) {
    int64_t t = S->hg[a]; S->hg[a] = S->hg[b]; S->hg[b] = t;
    t = S->hc[a]; S->hc[a] = S->hc[b]; S->hc[b] = t;
    int *x = S->hidx + (size_t)a * S->size, *y = S->hidx + (size_t)b * S->size;
    for (int i = 0; i < S->size; i++) { int u = x[i]; x[i] = y[i]; y[i] = u; }
}

static void sift_down(Search *S, int i) {
    for (;;) {
        int l = 2 * i + 1, r = l + 1, m = i;
        if (l < S->hn && heap_worse(S, l, m)) m = l;
        if (r < S->hn && heap_worse(S, r, m)) m = r;
        if (m == i) return;
        heap_swap(S, i, m);
        i = m;
    }
}

static void sift_up(Search *S, int i) {
    while (i > 0) {
        int p = (i - 1) / 2;
        if (!heap_worse(S, i, p)) return;
        heap_swap(S, i, p);
        i = p;
    }
}

/* no variable outside the combination holds every desirable primitive that contains it */
static int is_closed(Search *S, const int *idx, const uint64_t *bits) {
    for (int v = 0, j = 0; v < S->k; v++) {
        if (j < S->size && idx[j] == v) { j++; continue; }
        const uint64_t *c = S->cols + (size_t)v * S->W;
        int sub = 1;
        for (int w = 0; w < S->wd && sub; w++) sub = (bits[w] & ~c[w]) == 0;
        if (sub) return 0;
    }
    return 1;
}

/* a combination of `size` variables (ascending) with its counts and bitset */
static void offer(Search *S, const int *idx, int64_t g, int64_t b, const uint64_t *bits) {
    int64_t c = g + b;
    S->evaluated++;
    if (S->closed && g == 0) return;
    if ((double)g / (double)(c > 0 ? c : 1) < S->min_spec) return;
    int full = S->hn >= S->top;
    if (full && cmp_key(g, c, idx, S->hg[0], S->hc[0], S->hidx, S->size) <= 0) return;
    for (int e = 0; e < S->hn; e++) /* a seeded combination met again */
        if (S->hg[e] == g && S->hc[e] == c && !memcmp(S->hidx + (size_t)e * S->size, idx, S->size * sizeof(int)))
            return;
    if (S->closed && !is_closed(S, idx, bits)) return;
    int at = full ? 0 : S->hn++;
    S->hg[at] = g;
    S->hc[at] = c;
    memcpy(S->hidx + (size_t)at * S->size, idx, S->size * sizeof(int));
    if (full) sift_down(S, 0); else sift_up(S, at);
}

/* lexicographic t <= the threshold's first len indices */
static int lex_le(Search *S, const int *t, int len) {
    for (int i = 0; i < len; i++)
        if (t[i] != S->hidx[i]) return t[i] < S->hidx[i];
    return 1;
}

/* can a combination with g' = v desirable and b' = q undesirable primitives, whose indices start
   with t, rank above the threshold (the heap's worst entry)? */
static int beats(Search *S, int64_t v, int64_t q, const int *t, int len) {
    int64_t tg = S->hg[0], tc = S->hc[0];
    int64_t x = v * tc, y = tg * (v + q);
    if (x != y) return x > y;
    if (v + q != tc) return v + q > tc;
    return lex_le(S, t, len);
}

/* Bound without the candidates: every descendant has g' <= g, b' <= b, g' + b' >= c_min, so its
   specificity is at most g / max(g, c_min), and at that specificity s it holds at most
   min(g + b, g / s) primitives. */
static int can_beat(Search *S, int64_t g, int64_t b, const int *t, int len) {
    if (g < S->min_support) return 0;
    int64_t den = g > S->c_min ? g : S->c_min;
    if (S->hn < S->top) return (double)g / (double)den >= S->min_spec;
    int64_t tg = S->hg[0], tc = S->hc[0];
    int64_t x = g * tc, y = tg * den;
    if (x != y) return x > y;
    int64_t cmax = g + b;
    if (tg > 0 && g * tc / tg < cmax) cmax = g * tc / tg;
    if (cmax != tc) return cmax > tc;
    return lex_le(S, t, len);
}

static int by_key_desc(const void *x, const void *y) {
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a < b) - (a > b);
}

/* visiting order: g descending, then position (the level is ascending in position) */
static void fill_order(Search *S, Level *C) {
    for (int i = 0; i < C->n; i++) S->sortkey[i] = ((uint64_t)C->g[i] << 24) | (uint64_t)(0xFFFFFF - i);
    qsort(S->sortkey, C->n, sizeof(uint64_t), by_key_desc);
    for (int i = 0; i < C->n; i++) C->order[i] = 0xFFFFFF - (int)(S->sortkey[i] & 0xFFFFFF);
    C->next = 0;
}

/* Bound with the candidates of node Y (counts g, b; bitset ybits; indices t): a descendant adds
   at least one candidate j, so g' <= max g_j; and every undesirable primitive r of Y it loses is
   lost to some added candidate j (r lacks j), so g' <= M_r = max g_j over the candidates r lacks.
   With at most q of Y's b undesirable primitives kept, at least one of the q + 1 with the
   smallest M_r is lost: g' <= m_q, the (q + 1)-th smallest M_r. m_q is read off by adding the
   candidates in decreasing g: it is the g at which the lost primitives first number b - q. */
static int viable(Search *S, Level *C, int64_t b, const uint64_t *ybits, const int *t, int len) {
    int64_t G = C->gmax;
    if (!can_beat(S, G, b, t, len)) return 0;
    if (S->hn < S->top) return 1;
    int64_t tg = S->hg[0], tc = S->hc[0];
    if (tg == 0) return 1;
    int64_t qmax = G * (tc - tg) / tg; /* more kept undesirable primitives cannot reach the threshold's specificity */
    if (b <= qmax && beats(S, G, b, t, len)) return 1;
    if (b == 0) return 0;
    int64_t qhigh = qmax < b - 1 ? qmax : b - 1;
    const int W = S->W, wd = S->wd;
    memset(S->acc, 0, W * sizeof(uint64_t));
    for (int i = 0; i < C->n && qhigh >= 0; i++) {
        int j = C->order[i];
        int64_t v = C->g[j];
        if (v < S->min_support || v <= 0) break;
        const uint64_t *cb = C->bits + (size_t)j * W;
        int64_t lost = 0;
        for (int w = wd; w < W; w++) {
            S->acc[w] |= ybits[w] & ~cb[w];
            lost += __builtin_popcountll(S->acc[w]);
        }
        int64_t qnew = b - lost; /* every q >= qnew now has m_q >= v */
        if (qnew > qhigh) continue;
        int64_t q = qnew > 0 ? qnew : 0;
        if (q < S->c_min - v) q = S->c_min - v;
        if (q <= qhigh && beats(S, v, q, t, len)) return 1;
        qhigh = qnew - 1;
    }
    return 0;
}

static int ensure_levels(Search *S, int n) {
    if (n <= S->levels_alloc) return 0;
    Level *lv = realloc(S->lv, n * sizeof(Level));
    if (!lv) return -1;
    S->lv = lv;
    for (int d = S->levels_alloc; d < n; d++) {
        Level *L = lv + d;
        memset(L, 0, sizeof(Level));
        int m = S->nitems ? S->nitems : 1;
        L->pos = malloc(m * sizeof(int));
        L->g = malloc(m * sizeof(int64_t));
        L->b = malloc(m * sizeof(int64_t));
        L->order = malloc(m * sizeof(int));
        L->bits = malloc((size_t)m * S->W * sizeof(uint64_t));
        S->levels_alloc = d + 1;
        if (!L->pos || !L->g || !L->b || !L->order || !L->bits) return -1;
    }
    int *p = realloc(S->prefix, (n + 1) * sizeof(int));
    if (!p) return -1;
    S->prefix = p;
    return 0;
}

/* The depth-first search: 1 when over, 0 when max_nodes expansions were made. */
static int run(Search *S, long long max_nodes) {
    const int W = S->W, wd = S->wd, size = S->size;
    long long start = S->nodes;
    while (S->depth >= 0) {
        if (S->nodes - start >= max_nodes) return 0;
        int d = S->depth;
        Level *L = S->lv + d;
        if (L->next >= L->n) {
            S->depth--;
            continue;
        }
        int a = L->order[L->next++];
        if (d == 0) S->root_done = L->next;
        if (a == L->n - 1) continue; /* no later candidate */
        int *t = S->prefix;
        t[d] = S->items[L->pos[a]];
        int len = d + 1;
        if (!can_beat(S, L->g[a], L->b[a], t, len)) continue;
        Level *C = S->lv + d + 1;
        const uint64_t *ta = L->bits + (size_t)a * W;
        C->n = 0;
        C->gmax = -1;
        for (int p = a + 1; p < L->n; p++) {
            uint64_t *dst = C->bits + (size_t)C->n * W;
            const uint64_t *tp = L->bits + (size_t)p * W;
            int64_t g = 0, b = 0;
            for (int w = 0; w < wd; w++) g += __builtin_popcountll(dst[w] = ta[w] & tp[w]);
            for (int w = wd; w < W; w++) b += __builtin_popcountll(dst[w] = ta[w] & tp[w]);
            if (g + b < S->c_min || g < S->min_support) continue;
            C->pos[C->n] = L->pos[p];
            C->g[C->n] = g;
            C->b[C->n] = b;
            if (g > C->gmax) C->gmax = g;
            C->n++;
        }
        S->nodes++;
        if (C->n == 0) continue;
        if (d + 2 == size) { /* the candidates are combinations of the searched size */
            for (int i = 0; i < C->n; i++) {
                t[d + 1] = S->items[C->pos[i]];
                offer(S, t, C->g[i], C->b[i], C->bits + (size_t)i * W);
            }
            continue;
        }
        fill_order(S, C);
        if (!viable(S, C, L->b[a], ta, t, len)) continue;
        S->depth++;
    }
    return 1;
}

/* ---- the Python type ---- */

static void search_free(Search *S) {
    if (S->lv)
        for (int d = 0; d < S->levels_alloc; d++) {
            free(S->lv[d].pos);
            free(S->lv[d].g);
            free(S->lv[d].b);
            free(S->lv[d].order);
            free(S->lv[d].bits);
        }
    free(S->lv);
    free(S->cols);
    free(S->items);
    free(S->ig);
    free(S->ib);
    free(S->prefix);
    free(S->acc);
    free(S->sortkey);
    free(S->hg);
    free(S->hc);
    free(S->hidx);
    free(S->tmp);
    S->lv = NULL;
    S->levels_alloc = 0;
}

static void search_dealloc(Search *S) {
    search_free(S);
    Py_TYPE(S)->tp_free((PyObject *)S);
}

static PyObject *search_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"columns", "k", "W", "wd", "items", "c_min", "min_support", "min_specificity",
                             "top", "closed", NULL};
    Py_buffer cols, items;
    int k, W, wd, top, closed;
    long long c_min, min_support;
    double min_spec;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "y*iiiy*LLdip", kwlist, &cols, &k, &W, &wd, &items, &c_min,
                                     &min_support, &min_spec, &top, &closed))
        return NULL;
    Search *S = NULL;
    const char *err = NULL;
    if (k < 0 || W < 1 || wd < 0 || wd > W || cols.len != (Py_ssize_t)k * W * 8 || items.len % 4) err = "bad shapes";
    else if (top < 1 || c_min < 1 || min_support < 0) err = "top and c_min must be at least 1, min_support >= 0";
    if (!err) {
        const int32_t *it = items.buf;
        for (Py_ssize_t i = 0; i < items.len / 4 && !err; i++)
            if (it[i] < 0 || it[i] >= k || (i && it[i] <= it[i - 1])) err = "items must be ascending variables";
    }
    if (err) {
        PyBuffer_Release(&cols);
        PyBuffer_Release(&items);
        PyErr_SetString(PyExc_ValueError, err);
        return NULL;
    }
    S = (Search *)type->tp_alloc(type, 0);
    if (!S) goto fail;
    S->k = k; S->W = W; S->wd = wd; S->top = top; S->closed = closed;
    S->c_min = c_min; S->min_support = min_support; S->min_spec = min_spec;
    S->nitems = (int)(items.len / 4);
    S->depth = -1;
    S->done = 1;
    int m = S->nitems ? S->nitems : 1;
    S->cols = malloc((size_t)(k ? k : 1) * W * sizeof(uint64_t));
    S->items = malloc(m * sizeof(int));
    S->ig = malloc(m * sizeof(int64_t));
    S->ib = malloc(m * sizeof(int64_t));
    S->acc = malloc(W * sizeof(uint64_t));
    S->sortkey = malloc(m * sizeof(uint64_t));
    if (!S->cols || !S->items || !S->ig || !S->ib || !S->acc || !S->sortkey) goto nomem;
    memcpy(S->cols, cols.buf, cols.len);
    for (int i = 0; i < S->nitems; i++) {
        int v = ((const int32_t *)items.buf)[i];
        S->items[i] = v;
        S->ig[i] = popc(S->cols + (size_t)v * W, 0, wd);
        S->ib[i] = popc(S->cols + (size_t)v * W, wd, W);
    }
    PyBuffer_Release(&cols);
    PyBuffer_Release(&items);
    return (PyObject *)S;
nomem:
    Py_DECREF(S);
    S = NULL;
    PyErr_NoMemory();
fail:
    PyBuffer_Release(&cols);
    PyBuffer_Release(&items);
    return NULL;
}

static PyObject *search_begin(Search *S, PyObject *args) {
    int size;
    Py_buffer seeds;
    if (!PyArg_ParseTuple(args, "iy*", &size, &seeds)) return NULL;
    if (S->running) {
        PyBuffer_Release(&seeds);
        PyErr_SetString(PyExc_RuntimeError, "the search is running in another thread");
        return NULL;
    }
    if (size < 1 || (size > 1 && seeds.len % (4 * (size - 1)))) {
        PyBuffer_Release(&seeds);
        PyErr_SetString(PyExc_ValueError, "size must be positive and seeds rows of size - 1 int32 variables");
        return NULL;
    }
    free(S->hg); free(S->hc); free(S->hidx); free(S->tmp);
    S->hg = malloc(S->top * sizeof(int64_t));
    S->hc = malloc(S->top * sizeof(int64_t));
    S->hidx = malloc((size_t)S->top * size * sizeof(int));
    S->tmp = malloc(size * sizeof(int));
    if (!S->hg || !S->hc || !S->hidx || !S->tmp || ensure_levels(S, size) < 0) {
        PyBuffer_Release(&seeds);
        return PyErr_NoMemory();
    }
    S->size = size;
    S->hn = 0;
    S->nodes = S->evaluated = 0;
    S->root_done = 0;
    const int W = S->W, wd = S->wd;
    Level *R = S->lv;
    R->n = 0;
    R->gmax = -1;
    for (int i = 0; i < S->nitems; i++) {
        R->pos[R->n] = i;
        R->g[R->n] = S->ig[i];
        R->b[R->n] = S->ib[i];
        memcpy(R->bits + (size_t)R->n * W, S->cols + (size_t)S->items[i] * W, W * sizeof(uint64_t));
        if (S->ig[i] > R->gmax) R->gmax = S->ig[i];
        R->n++;
    }
    if (size == 1) {
        for (int i = 0; i < R->n; i++) offer(S, S->items + i, R->g[i], R->b[i], R->bits + (size_t)i * W);
        S->done = 1;
        S->depth = -1;
        PyBuffer_Release(&seeds);
        Py_RETURN_NONE;
    }
    /* seeds: each extended by every item it lacks */
    const int32_t *sd = seeds.buf;
    Py_ssize_t nseeds = seeds.len / (4 * (size - 1));
    for (Py_ssize_t s = 0; s < nseeds; s++) {
        const int32_t *seed = sd + s * (size - 1);
        int bad = 0;
        for (int i = 0; i < size - 1; i++)
            if (seed[i] < 0 || seed[i] >= S->k || (i && seed[i] <= seed[i - 1])) bad = 1;
        if (bad) continue;
        for (int w = 0; w < W; w++) S->acc[w] = ~0ULL;
        for (int i = 0; i < size - 1; i++)
            for (int w = 0; w < W; w++) S->acc[w] &= S->cols[(size_t)seed[i] * W + w];
        for (int p = 0; p < S->nitems; p++) {
            int v = S->items[p], in = 0, at = 0;
            for (int i = 0; i < size - 1; i++) {
                if (seed[i] == v) in = 1;
                if (seed[i] < v) at = i + 1;
            }
            if (in) continue;
            int64_t g = 0, b = 0;
            const uint64_t *c = S->cols + (size_t)v * W;
            uint64_t *dst = S->lv[size - 1].bits; /* a free row: deeper levels are empty now */
            for (int w = 0; w < wd; w++) g += __builtin_popcountll(dst[w] = S->acc[w] & c[w]);
            for (int w = wd; w < W; w++) b += __builtin_popcountll(dst[w] = S->acc[w] & c[w]);
            if (g + b < S->c_min || g < S->min_support) continue;
            for (int i = 0, o = 0; i < size; i++) S->tmp[i] = i == at ? v : seed[o++];
            offer(S, S->tmp, g, b, dst);
        }
    }
    PyBuffer_Release(&seeds);
    fill_order(S, R);
    S->depth = 0;
    S->done = 0;
    Py_RETURN_NONE;
}

static PyObject *search_step(Search *S, PyObject *args) {
    long long max_nodes;
    if (!PyArg_ParseTuple(args, "L", &max_nodes)) return NULL;
    if (S->running) {
        PyErr_SetString(PyExc_RuntimeError, "the search is running in another thread");
        return NULL;
    }
    if (!S->done) {
        int rc;
        S->running = 1;
        Py_BEGIN_ALLOW_THREADS
        rc = run(S, max_nodes < 1 ? 1 : max_nodes);
        Py_END_ALLOW_THREADS
        S->running = 0;
        if (rc) S->done = 1;
    }
    return PyBool_FromLong(S->done);
}

static PyObject *search_entries(Search *S, PyObject *noargs) {
    (void)noargs;
    int n = S->hn;
    int *ord = malloc((n ? n : 1) * sizeof(int));
    if (!ord) return PyErr_NoMemory();
    for (int i = 0; i < n; i++) ord[i] = i;
    for (int i = 1; i < n; i++) { /* best first; n <= top is small */
        int x = ord[i], j = i - 1;
        while (j >= 0 && heap_worse(S, ord[j], x)) { ord[j + 1] = ord[j]; j--; }
        ord[j + 1] = x;
    }
    PyObject *out = PyList_New(n);
    for (int i = 0; out && i < n; i++) {
        int e = ord[i];
        PyObject *idx = PyTuple_New(S->size);
        if (!idx) { Py_CLEAR(out); break; }
        for (int j = 0; j < S->size; j++) PyTuple_SET_ITEM(idx, j, PyLong_FromLong(S->hidx[(size_t)e * S->size + j]));
        PyObject *row = Py_BuildValue("(NLL)", idx, (long long)S->hg[e], (long long)(S->hc[e] - S->hg[e]));
        if (!row) { Py_CLEAR(out); break; }
        PyList_SET_ITEM(out, i, row);
    }
    free(ord);
    return out;
}

static PyObject *get_nodes(Search *S, void *c) { (void)c; return PyLong_FromLongLong(S->nodes); }
static PyObject *get_evaluated(Search *S, void *c) { (void)c; return PyLong_FromLongLong(S->evaluated); }
static PyObject *get_root_done(Search *S, void *c) { (void)c; return PyLong_FromLong(S->root_done); }
static PyObject *get_root_total(Search *S, void *c) { (void)c; return PyLong_FromLong(S->lv ? S->lv[0].n : 0); }

static PyGetSetDef search_getset[] = {
    {"nodes", (getter)get_nodes, NULL, "nodes expanded in this size's search", NULL},
    {"evaluated", (getter)get_evaluated, NULL, "combinations scored in this size's search", NULL},
    {"root_done", (getter)get_root_done, NULL, "root children visited", NULL},
    {"root_total", (getter)get_root_total, NULL, "root children", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef search_methods[] = {
    {"begin", (PyCFunction)search_begin, METH_VARARGS, "begin(size, seeds: bytes of int32 rows of size - 1)"},
    {"step", (PyCFunction)search_step, METH_VARARGS, "step(max_nodes) -> True when the search is over"},
    {"entries", (PyCFunction)search_entries, METH_NOARGS, "[(indices, g, b), ...] best first"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject SearchType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "matchlab.concepts.mining._ranked.Search",
    .tp_basicsize = sizeof(Search),
    .tp_dealloc = (destructor)search_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Search(columns, k, W, wd, items, c_min, min_support, min_specificity, top, closed)",
    .tp_methods = search_methods,
    .tp_getset = search_getset,
    .tp_new = search_new,
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_ranked", "ranked exact hub search over bitsets", -1,
                                    NULL};

PyMODINIT_FUNC PyInit__ranked(void) {
    if (PyType_Ready(&SearchType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Py_INCREF(&SearchType);
    if (PyModule_AddObject(m, "Search", (PyObject *)&SearchType) < 0) {
        Py_DECREF(&SearchType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
