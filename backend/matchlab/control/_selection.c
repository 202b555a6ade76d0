/*
 * The branch and bound of matchlab/control/selection.py (_branch) in C: the exact action
 * selection's search over placements of n robots in S segments, taken in non-decreasing segment
 * order, one robot per level, keeping the partial placements whose bounds can still reach
 * (best_met, best_dist). selection.py documents the bounds; this file is their twin, visiting the
 * same states in the same order (so it returns the same arrays), tested against the numpy
 * version (tests/control/test_selection.py). It exists for the per-frame budget: the numpy
 * version spends most of a millisecond in array overhead on a few thousand states.
 *
 * branch(sig, S, R, cap, n, lo, hi, values, best_met, best_dist, max_states)
 *   sig:    bytes of S * R native int16, 0/1, the segments' signatures;
 *   cap:    bytes of S int64, targets each segment offers (at most n);
 *   lo, hi: bytes of R int16, the counts that meet each requirement;
 *   values: bytes of R float64, the aim;
 *   best_dist: inf to prune by the requirements met only.
 * -> (counts: bytes of K * R int16, paths: bytes of K * n int64 segment indices, K, complete)
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TIE 1e-9 /* selection._TIE */

typedef struct {
    int64_t k, s;  /* parent state, segment */
    int met;       /* upper bound of requirements met */
    double dist;   /* lower bound of the distance to the aim */
} Cand;

static int cand_cmp(const void *a, const void *b) {
    /* np.lexsort((dist_lb, -met_ub)): most met first, then least distance, then candidate order */
    const Cand *x = (const Cand *)a, *y = (const Cand *)b;
    if (x->met != y->met) return x->met > y->met ? -1 : 1;
    if (x->dist != y->dist) return x->dist < y->dist ? -1 : 1;
    if (x->k != y->k) return x->k < y->k ? -1 : 1;
    return x->s < y->s ? -1 : (x->s > y->s);
}

static PyObject *branch(PyObject *self, PyObject *args) {
    Py_buffer bsig, bcap, blo, bhi, bval;
    Py_ssize_t S0, R, n, max_states;
    int best_met;
    double best_dist;
    if (!PyArg_ParseTuple(args, "y*nny*ny*y*y*idn", &bsig, &S0, &R, &bcap, &n, &blo, &bhi, &bval, &best_met,
                          &best_dist, &max_states))
        return NULL;
    PyObject *out = NULL;
    const int16_t *sig0 = (const int16_t *)bsig.buf, *lo = (const int16_t *)blo.buf, *hi = (const int16_t *)bhi.buf;
    const int64_t *cap0 = (const int64_t *)bcap.buf;
    const double *values = (const double *)bval.buf;
    if (bsig.len != S0 * R * 2 || bcap.len != S0 * 8 || blo.len != R * 2 || bhi.len != R * 2 || bval.len != R * 8 ||
        n < 1 || max_states < 1) {
        PyErr_SetString(PyExc_ValueError, "branch: inconsistent sizes");
        goto release;
    }
    /* the segments searched: all, or (every requirement to hold) those breaking none by themselves */
    int64_t *index = malloc(sizeof(int64_t) * (S0 + 1));
    int *sig = malloc(sizeof(int) * (S0 * R + 1));
    int64_t *cap = malloc(sizeof(int64_t) * (S0 + 1));
    int *any_after = malloc(sizeof(int) * (S0 * R + 1)), *all_after = malloc(sizeof(int) * (S0 * R + 1));
    double *nearest = malloc(sizeof(double) * (R + 1));
    Py_ssize_t S = 0;
    for (Py_ssize_t s = 0; s < S0; s++) {
        int ok = 1;
        if (best_met >= R) {
            ok = cap0[s] > 0;
            for (Py_ssize_t j = 0; j < R && ok; j++) {
                int v = sig0[s * R + j], h1 = hi[j] < 1 ? hi[j] : 1, l1 = lo[j] >= n;
                ok = v <= h1 && v >= l1;
            }
        }
        if (!ok) continue;
        index[S] = s;
        cap[S] = cap0[s];
        for (Py_ssize_t j = 0; j < R; j++) sig[S * R + j] = sig0[s * R + j];
        S++;
    }
    for (Py_ssize_t j = 0; j < R; j++) nearest[j] = floor(values[j] + 0.5);
    for (Py_ssize_t s = S - 1; s >= 0; s--)
        for (Py_ssize_t j = 0; j < R; j++) {
            int v = sig[s * R + j];
            if (s == S - 1) {
                any_after[s * R + j] = all_after[s * R + j] = v;
            } else {
                int a = any_after[(s + 1) * R + j], b = all_after[(s + 1) * R + j];
                any_after[s * R + j] = v > a ? v : a;
                all_after[s * R + j] = v < b ? v : b;
            }
        }
    int use_dist = isfinite(best_dist);
    /* the states of one level: counts (K, R), last segment, robots in it, path (K, depth) */
    Py_ssize_t K = 1, depth_done = 0;
    int16_t *counts = calloc(R + 1, sizeof(int16_t));
    int64_t *last = calloc(1, sizeof(int64_t)), *run = calloc(1, sizeof(int64_t)), *path = calloc(1, sizeof(int64_t));
    Cand *cand = NULL;
    Py_ssize_t ncand_alloc = 0;
    int complete = 1, failed = 0;
    if (S == 0) K = 0;
    for (Py_ssize_t depth = 0; depth < n && K > 0 && !failed; depth++) {
        Py_ssize_t nc = 0, r = n - depth - 1;
        for (Py_ssize_t k = 0; k < K; k++) {
            for (Py_ssize_t s = last[k]; s < S; s++) {
                if (s == last[k] && run[k] >= cap[s]) continue;
                int met = 0;
                double dist = 0.0;
                for (Py_ssize_t j = 0; j < R; j++) {
                    int cj = counts[k * R + j] + sig[s * R + j];
                    int low = cj + (int)r * all_after[s * R + j], high = cj + (int)r * any_after[s * R + j];
                    met += (low <= hi[j]) && (high >= lo[j]);
                    if (use_dist) {
                        double v = nearest[j];
                        if (v < low) v = low;
                        if (v > high) v = high;
                        dist += fabs(v - values[j]);
                    }
                }
                int keep = use_dist ? (met > best_met || (met == best_met && dist <= best_dist + TIE)) : met >= best_met;
                if (!keep) continue;
                if (nc == ncand_alloc) {
                    ncand_alloc = ncand_alloc ? 2 * ncand_alloc : 1024;
                    Cand *grown = realloc(cand, sizeof(Cand) * ncand_alloc);
                    if (!grown) { failed = 1; break; }
                    cand = grown;
                }
                cand[nc].k = k; cand[nc].s = s; cand[nc].met = met; cand[nc].dist = use_dist ? dist : 0.0;
                nc++;
            }
            if (failed) break;
        }
        if (failed) break;
        if (nc > max_states) {
            qsort(cand, nc, sizeof(Cand), cand_cmp);
            nc = max_states;
            complete = 0;
        }
        int16_t *counts2 = malloc(sizeof(int16_t) * (nc * R + 1));
        int64_t *last2 = malloc(sizeof(int64_t) * (nc + 1)), *run2 = malloc(sizeof(int64_t) * (nc + 1));
        int64_t *path2 = malloc(sizeof(int64_t) * (nc * (depth + 1) + 1));
        if (!counts2 || !last2 || !run2 || !path2) {
            free(counts2); free(last2); free(run2); free(path2);
            failed = 1;
            break;
        }
        for (Py_ssize_t i = 0; i < nc; i++) {
            int64_t k = cand[i].k, s = cand[i].s;
            for (Py_ssize_t j = 0; j < R; j++) counts2[i * R + j] = (int16_t)(counts[k * R + j] + sig[s * R + j]);
            run2[i] = s == last[k] ? run[k] + 1 : 1;
            last2[i] = s;
            memcpy(path2 + i * (depth + 1), path + k * depth, sizeof(int64_t) * depth);
            path2[i * (depth + 1) + depth] = s;
        }
        free(counts); free(last); free(run); free(path);
        counts = counts2; last = last2; run = run2; path = path2;
        K = nc;
        depth_done = depth + 1;
    }
    if (failed) {
        PyErr_NoMemory();
    } else {
        if (depth_done < n) K = 0; /* the search ran dry before the last robot */
        PyObject *pc = PyBytes_FromStringAndSize(NULL, K * R * 2);
        PyObject *pp = PyBytes_FromStringAndSize(NULL, K * n * 8);
        if (pc && pp) {
            memcpy(PyBytes_AS_STRING(pc), counts, K * R * 2);
            int64_t *dst = (int64_t *)PyBytes_AS_STRING(pp);
            for (Py_ssize_t i = 0; i < K * n; i++) dst[i] = index[path[i]];
            out = Py_BuildValue("(OOnO)", pc, pp, K, complete ? Py_True : Py_False);
        }
        Py_XDECREF(pc);
        Py_XDECREF(pp);
    }
    free(cand); free(counts); free(last); free(run); free(path);
    free(index); free(sig); free(cap); free(any_after); free(all_after); free(nearest);
release:
    PyBuffer_Release(&bsig); PyBuffer_Release(&bcap); PyBuffer_Release(&blo); PyBuffer_Release(&bhi);
    PyBuffer_Release(&bval);
    return out;
}

/*
 * greedy(effect, A, R, lo, hi, n, full) -> bytes of (min(n, A)) int64: Listing 5.4, selection.greedy.
 * effect: bytes of A * R int64. The scan over the alive actions keeps the first of equals and
 * replaces the best by a later action touching no more overvalued and no fewer undervalued
 * variables and differing in one (criteria 1-3), as selection._scan.
 */
static PyObject *greedy(PyObject *self, PyObject *args) {
    Py_buffer be, blo, bhi;
    Py_ssize_t A, R, n;
    int full;
    if (!PyArg_ParseTuple(args, "y*nny*y*np", &be, &A, &R, &blo, &bhi, &n, &full)) return NULL;
    PyObject *out = NULL;
    if (be.len != A * R * 8 || blo.len != R * 8 || bhi.len != R * 8) {
        PyErr_SetString(PyExc_ValueError, "greedy: inconsistent sizes");
        goto release;
    }
    const int64_t *E = (const int64_t *)be.buf, *lo = (const int64_t *)blo.buf, *hi = (const int64_t *)bhi.buf;
    Py_ssize_t m = n < A ? n : A;
    int64_t *temp = calloc(R + 1, sizeof(int64_t)), *taken = malloc(sizeof(int64_t) * (m + 1));
    char *alive = malloc(A + 1), *over = malloc(R + 1), *under = malloc(R + 1);
    if (!temp || !taken || !alive || !over || !under) {
        PyErr_NoMemory();
        goto done;
    }
    memset(alive, 1, A);
    for (Py_ssize_t t = 0; t < m; t++) {
        for (Py_ssize_t j = 0; j < R; j++) {
            over[j] = full ? temp[j] >= hi[j] : temp[j] > hi[j];
            under[j] = temp[j] < lo[j];
        }
        Py_ssize_t best = -1;
        int64_t bo = 0, bu = 0;
        for (Py_ssize_t a = 0; a < A; a++) {
            if (!alive[a]) continue;
            int64_t o = 0, u = 0;
            for (Py_ssize_t j = 0; j < R; j++) {
                o += over[j] ? E[a * R + j] : 0;
                u += under[j] ? E[a * R + j] : 0;
            }
            if (best < 0 || (o <= bo && u >= bu && (o < bo || u > bu))) {
                best = a; bo = o; bu = u;
            }
        }
        if (best < 0) { /* cannot happen (A - t >= 1 actions are alive): for the compiler's bounds check */
            m = t;
            break;
        }
        taken[t] = best;
        alive[best] = 0;
        for (Py_ssize_t j = 0; j < R; j++) temp[j] += E[best * R + j];
    }
    out = PyBytes_FromStringAndSize((const char *)taken, m * 8);
done:
    free(temp); free(taken); free(alive); free(over); free(under);
release:
    PyBuffer_Release(&be); PyBuffer_Release(&blo); PyBuffer_Release(&bhi);
    return out;
}

/*
 * improve(sig, S, R, cap, placed, lo, hi, values, rounds) -> bytes of n int64: selection.improve,
 * one robot moved per round to the move meeting the most requirements, then closest to the
 * values, then the first (robot, segment) in order, while it gains.
 */
static PyObject *improve(PyObject *self, PyObject *args) {
    Py_buffer bsig, bcap, bpl, blo, bhi, bval;
    Py_ssize_t S, R, rounds;
    if (!PyArg_ParseTuple(args, "y*nny*y*y*y*y*n", &bsig, &S, &R, &bcap, &bpl, &blo, &bhi, &bval, &rounds))
        return NULL;
    PyObject *out = NULL;
    Py_ssize_t n = bpl.len / 8;
    if (bsig.len != S * R * 2 || bcap.len != S * 8 || blo.len != R * 2 || bhi.len != R * 2 || bval.len != R * 8) {
        PyErr_SetString(PyExc_ValueError, "improve: inconsistent sizes");
        goto release;
    }
    const int16_t *sig = (const int16_t *)bsig.buf, *lo = (const int16_t *)blo.buf, *hi = (const int16_t *)bhi.buf;
    const int64_t *cap = (const int64_t *)bcap.buf;
    const double *values = (const double *)bval.buf;
    int64_t *placed = malloc(sizeof(int64_t) * (n + 1)), *used = malloc(sizeof(int64_t) * (S + 1));
    int *c = malloc(sizeof(int) * (R + 1));
    if (!placed || !used || !c) {
        PyErr_NoMemory();
        goto done;
    }
    memcpy(placed, bpl.buf, n * 8);
    for (Py_ssize_t round = 0; round < rounds; round++) {
        memset(c, 0, sizeof(int) * R);
        memset(used, 0, sizeof(int64_t) * S);
        for (Py_ssize_t i = 0; i < n; i++) {
            used[placed[i]]++;
            for (Py_ssize_t j = 0; j < R; j++) c[j] += sig[placed[i] * R + j];
        }
        int cur_met = 0;
        double cur_dist = 0.0;
        for (Py_ssize_t j = 0; j < R; j++) {
            cur_met += c[j] >= lo[j] && c[j] <= hi[j];
            cur_dist += fabs(c[j] - values[j]);
        }
        int best_met = -2;
        double best_dist = 0.0;
        Py_ssize_t bi = 0, bs = 0;
        for (Py_ssize_t i = 0; i < n; i++) {
            const int16_t *from = sig + placed[i] * R;
            for (Py_ssize_t s = 0; s < S; s++) {
                int met = 0;
                double dist = 0.0;
                for (Py_ssize_t j = 0; j < R; j++) {
                    int v = c[j] - from[j] + sig[s * R + j];
                    met += v >= lo[j] && v <= hi[j];
                    dist += fabs(v - values[j]);
                }
                if (!(used[s] < cap[s] || placed[i] == s)) met = -1;
                if (met > best_met || (met == best_met && dist < best_dist)) {
                    best_met = met; best_dist = dist; bi = i; bs = s;
                }
            }
        }
        if (!(best_met > cur_met || (best_met == cur_met && -best_dist > -cur_dist + TIE))) break;
        placed[bi] = bs;
    }
    out = PyBytes_FromStringAndSize((const char *)placed, n * 8);
done:
    free(placed); free(used); free(c);
release:
    PyBuffer_Release(&bsig); PyBuffer_Release(&bcap); PyBuffer_Release(&bpl); PyBuffer_Release(&blo);
    PyBuffer_Release(&bhi); PyBuffer_Release(&bval);
    return out;
}

/*
 * cheapest(sig, S, W, cost, n, lo, hi, reach, top, bits, max_states) -> (counts, total, path, K) or None:
 * the levels of placement.cheapest's dynamic programme (robot r placed at level r), returning the
 * last level's states (count vectors in key order, or cheapest first once a level was capped),
 * each with the least total cost reaching it and one path. sig: S * W int16; cost: n * S float64
 * (inf: not allowed); lo, hi, reach, top: W int16 (a count is kept at most top: placement.py says why);
 * bits: bits per count in the packed key.
 * counts: K * W int16, total: K float64, path: K * n int64. None when a level empties.
 */
typedef struct {
    int64_t key, k, s;
    double t;
} Step;

static inline uint64_t mix(int64_t key) {
    /* splitmix64's finaliser: every bit of the packed counts reaches the table's low bits */
    uint64_t x = (uint64_t)key;
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

/* The states of a level in key order (their keys are distinct): a bottom-up merge sort with the
   comparison inlined -- qsort's call per comparison was a third of the kernel's time. */
static int sort_steps(Step *a, Py_ssize_t n) {
    Step *b = malloc(sizeof(Step) * (n + 1));
    if (!b) return -1;
    const Py_ssize_t RUN = 16;
    for (Py_ssize_t lo = 0; lo < n; lo += RUN) {  /* insertion sort of runs of 16 */
        Py_ssize_t hi = lo + RUN < n ? lo + RUN : n;
        for (Py_ssize_t i = lo + 1; i < hi; i++) {
            Step x = a[i];
            Py_ssize_t j = i;
            while (j > lo && a[j - 1].key > x.key) { a[j] = a[j - 1]; j--; }
            a[j] = x;
        }
    }
    Step *src = a, *dst = b;
    for (Py_ssize_t w = RUN; w < n; w *= 2) {
        for (Py_ssize_t lo = 0; lo < n; lo += 2 * w) {
            Py_ssize_t mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n;
            Py_ssize_t i = lo, j = mid, k = lo;
            while (i < mid && j < hi) dst[k++] = src[j].key < src[i].key ? src[j++] : src[i++];
            while (i < mid) dst[k++] = src[i++];
            while (j < hi) dst[k++] = src[j++];
        }
        Step *t = src; src = dst; dst = t;
    }
    if (src != a) memcpy(a, src, sizeof(Step) * n);
    free(b);
    return 0;
}

typedef struct {
    double t;
    Py_ssize_t i;
} Rank;

static int rank_cmp(const void *a, const void *b) {
    const Rank *x = (const Rank *)a, *y = (const Rank *)b;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    return x->i < y->i ? -1 : (x->i > y->i);
}

static PyObject *cheapest(PyObject *self, PyObject *args) {
    Py_buffer bsig, bcost, blo, bhi, breach;
    Py_ssize_t S, W, n, max_states;
    int bits;
    Py_buffer btop;
    if (!PyArg_ParseTuple(args, "y*nny*ny*y*y*y*in", &bsig, &S, &W, &bcost, &n, &blo, &bhi, &breach, &btop, &bits,
                          &max_states))
        return NULL;
    PyObject *out = NULL;
    if (bsig.len != S * W * 2 || bcost.len != n * S * 8 || blo.len != W * 2 || bhi.len != W * 2 ||
        breach.len != W * 2 || btop.len != W * 2 || n < 1 || S < 1 || W * bits > 62 || max_states < 1) {
        PyErr_SetString(PyExc_ValueError, "cheapest: inconsistent sizes");
        goto release;
    }
    const int16_t *sig = (const int16_t *)bsig.buf, *lo = (const int16_t *)blo.buf, *hi = (const int16_t *)bhi.buf,
                  *reach = (const int16_t *)breach.buf, *top = (const int16_t *)btop.buf;
    const double *cost = (const double *)bcost.buf;
    Py_ssize_t K = 1;
    int16_t *counts = calloc(W + 1, sizeof(int16_t));
    double *total = calloc(1, sizeof(double));
    int64_t *path = calloc(1, sizeof(int64_t));
    Step *cand = NULL;
    Rank *rank = NULL;
    Py_ssize_t *table = NULL, table_alloc = 0;
    Py_ssize_t alloc = 0;
    int failed = 0, empty = 0;
    /* The packed (SWAR) form of the bound checks, used when it fits: every count vector as one
       uint64 of fields fw = bits + 2 wide (a count plus left * reach is at most 2n - 1 < 2^(bits+1),
       and one guard bit on top), so "c <= hi and c + left * reach >= lo for every variable" is two
       subtractions and two masks instead of a branch per variable -- the per-variable loop
       mispredicted its early exits on most of the 10-20 thousand (state, segment) pairs of a
       frame. The packed value orders count vectors as the key below does (both put variable j at
       a higher place than j - 1, every count below its field's size), so the states come out in
       the same order. Not used where a count is clamped (top < hi: soft requirements), where
       the fields do not fit, for a negative bound or for signatures other than 0/1. */
    int fw = bits + 2, swar = W * fw <= 64;
    for (Py_ssize_t j = 0; j < W && swar; j++) {
        int h = hi[j] < n ? hi[j] : (int)n;
        swar = hi[j] >= 0 && top[j] >= h && reach[j] >= 0 && reach[j] <= 1;
    }
    for (Py_ssize_t i = 0; i < S * W && swar; i++) swar = sig[i] == 0 || sig[i] == 1;
    uint64_t G = 0, PHI = 0, PLO = 0, PREACH = 0;
    uint64_t *psig = malloc(sizeof(uint64_t) * (S + 1)), *pk = calloc(1, sizeof(uint64_t));
    if (!psig || !pk) failed = 1;
    if (swar && !failed) {
        for (Py_ssize_t j = 0; j < W; j++) {
            int sh = (int)j * fw;
            int h = hi[j] < n ? hi[j] : (int)n, l = lo[j] < 0 ? 0 : (lo[j] > 2 * n ? 2 * (int)n : lo[j]);
            G |= (uint64_t)1 << (sh + fw - 1);
            PHI |= (uint64_t)h << sh;
            PLO |= (uint64_t)l << sh;
            PREACH |= (uint64_t)reach[j] << sh;
        }
        PHI |= G;
        for (Py_ssize_t s = 0; s < S; s++) {
            uint64_t v = 0;
            for (Py_ssize_t j = 0; j < W; j++) v |= (uint64_t)sig[s * W + j] << (j * fw);
            psig[s] = v;
        }
    }
    for (Py_ssize_t r = 0; r < n && !failed; r++) {
        Py_ssize_t nc = 0, left = n - r - 1;
        uint64_t LR = (uint64_t)left * PREACH;
        /* the cheapest way to each count vector: an open-addressing table keyed by the packed
           counts; among equal costs the first candidate (parent, then segment order) stays, as
           np.lexsort((t, key)) keeps it */
        Py_ssize_t size = 64;  /* grown (and rehashed) while more than half full */
        while (size < 4 * K) size <<= 1;
        if (size > table_alloc) {
            Py_ssize_t *grown = realloc(table, sizeof(Py_ssize_t) * size);
            if (!grown) { failed = 1; break; }
            table = grown;
            table_alloc = size;
        }
        for (Py_ssize_t i = 0; i < size; i++) table[i] = -1;
        for (Py_ssize_t k = 0; k < K && !failed; k++) {
            for (Py_ssize_t s = 0; s < S; s++) {
                double cs = cost[r * S + s];
                if (!isfinite(cs)) continue;
                int64_t key = 0;
                if (swar) {
                    uint64_t c = pk[k] + psig[s];
                    if (((PHI - c) & G) != G || ((((c + LR) | G) - PLO) & G) != G) continue;
                    key = (int64_t)c;
                } else {
                    int fine = 1;
                    for (Py_ssize_t j = 0; j < W; j++) {
                        int c = counts[k * W + j] + sig[s * W + j];
                        if (c > hi[j] || c + left * reach[j] < lo[j]) { fine = 0; break; }
                        if (c > top[j]) c = top[j];
                        key += (int64_t)c << (j * bits);
                    }
                    if (!fine) continue;
                }
                double tk = total[k] + cs;
                Py_ssize_t slot = (Py_ssize_t)(mix(key) & (uint64_t)(size - 1));
                while (table[slot] >= 0 && cand[table[slot]].key != key) slot = (slot + 1) & (size - 1);
                if (table[slot] >= 0) {
                    Step *old = cand + table[slot];
                    if (tk < old->t) { old->k = k; old->s = s; old->t = tk; }
                    continue;
                }
                if (nc == alloc) {
                    alloc = alloc ? 2 * alloc : 1024;
                    Step *grown = realloc(cand, sizeof(Step) * alloc);
                    if (!grown) { failed = 1; break; }
                    cand = grown;
                }
                cand[nc].key = key; cand[nc].k = k; cand[nc].s = s; cand[nc].t = tk;
                table[slot] = nc++;
                if (2 * nc > size) {
                    size <<= 1;
                    if (size > table_alloc) {
                        Py_ssize_t *grown = realloc(table, sizeof(Py_ssize_t) * size);
                        if (!grown) { failed = 1; break; }
                        table = grown;
                        table_alloc = size;
                    }
                    for (Py_ssize_t i = 0; i < size; i++) table[i] = -1;
                    for (Py_ssize_t i = 0; i < nc; i++) {
                        Py_ssize_t q = (Py_ssize_t)(mix(cand[i].key) & (uint64_t)(size - 1));
                        while (table[q] >= 0) q = (q + 1) & (size - 1);
                        table[q] = i;
                    }
                }
            }
        }
        if (failed) break;
        if (nc == 0) { empty = 1; break; }
        if (sort_steps(cand, nc) < 0) { failed = 1; break; }
        Py_ssize_t m = nc;
        Py_ssize_t keep = m;
        Rank *grown = realloc(rank, sizeof(Rank) * (m + 1));
        if (!grown) { failed = 1; break; }
        rank = grown;
        for (Py_ssize_t i = 0; i < m; i++) { rank[i].t = cand[i].t; rank[i].i = i; }
        if (m > max_states) {  /* the cheapest, cheapest first (argsort, stable) */
            qsort(rank, m, sizeof(Rank), rank_cmp);
            keep = max_states;
        }
        int16_t *counts2 = malloc(sizeof(int16_t) * (keep * W + 1));
        double *total2 = malloc(sizeof(double) * (keep + 1));
        int64_t *path2 = malloc(sizeof(int64_t) * (keep * (r + 1) + 1));
        uint64_t *pk2 = malloc(sizeof(uint64_t) * (keep + 1));
        if (!counts2 || !total2 || !path2 || !pk2) {
            free(counts2); free(total2); free(path2); free(pk2);
            failed = 1;
            break;
        }
        for (Py_ssize_t q = 0; q < keep; q++) {
            Step *c = cand + rank[q].i;
            pk2[q] = (uint64_t)c->key;
            for (Py_ssize_t j = 0; j < W; j++) {
                int v = counts[c->k * W + j] + sig[c->s * W + j];
                counts2[q * W + j] = (int16_t)(v > top[j] ? top[j] : v);
            }
            total2[q] = c->t;
            memcpy(path2 + q * (r + 1), path + c->k * r, sizeof(int64_t) * r);
            path2[q * (r + 1) + r] = c->s;
        }
        free(counts); free(total); free(path); free(pk);
        counts = counts2; total = total2; path = path2; pk = pk2;
        K = keep;
    }
    if (failed) {
        PyErr_NoMemory();
    } else if (empty) {
        Py_INCREF(Py_None);
        out = Py_None;
    } else {
        out = Py_BuildValue("(y#y#y#n)", (const char *)counts, K * W * 2, (const char *)total, K * 8,
                            (const char *)path, K * n * 8, K);
    }
    free(cand); free(rank); free(table); free(counts); free(total); free(path); free(psig); free(pk);
release:
    PyBuffer_Release(&bsig); PyBuffer_Release(&bcost); PyBuffer_Release(&blo); PyBuffer_Release(&bhi);
    PyBuffer_Release(&breach); PyBuffer_Release(&btop);
    return out;
}

/*
 * pick(counts, total, K, W, R, aim, weight, soft_lo, soft_hi, soft_weight) -> (k, distance)
 *
 * placement.cheapest's choice among the last level's K states (counts: K * W int16, total: K
 * float64): the L1 distance of each state's first R counts to ``aim`` (R float64), summed column
 * by column from 0.0 as its numpy twin does; the score total + weight * distance, plus
 * soft_weight for each of the last W - R counts outside [soft_lo, soft_hi] (int16 each; empty
 * when there is no soft aim); the first state of least score, as numpy.argmin picks it.
 */
static PyObject *pick(PyObject *self, PyObject *args) {
    Py_buffer bc, bt, ba, bsl, bsh;
    Py_ssize_t K, W, R;
    double weight, soft_weight;
    if (!PyArg_ParseTuple(args, "y*y*nnny*dy*y*d", &bc, &bt, &K, &W, &R, &ba, &weight, &bsl, &bsh, &soft_weight))
        return NULL;
    PyObject *out = NULL;
    const Py_ssize_t SR = W - R;
    if (bc.len != K * W * 2 || bt.len != K * 8 || ba.len != R * 8 || K < 1 || R < 0 || SR < 0 ||
        (bsl.len != 0 && bsl.len != SR * 2) || bsl.len != bsh.len) {
        PyErr_SetString(PyExc_ValueError, "pick: inconsistent sizes");
        goto release;
    }
    const int16_t *counts = bc.buf, *slo = bsl.buf, *shi = bsh.buf;
    const double *total = bt.buf, *aim = ba.buf;
    const int soft = bsl.len != 0;
    Py_ssize_t best = -1;
    double best_score = 0.0, best_dist = 0.0;
    for (Py_ssize_t k = 0; k < K; k++) {
        const int16_t *c = counts + k * W;
        double dist = 0.0;
        for (Py_ssize_t j = 0; j < R; j++) dist += fabs((double)c[j] - aim[j]);
        double score = total[k] + weight * dist;
        if (soft) {
            int64_t broken = 0;
            for (Py_ssize_t j = 0; j < SR; j++) broken += (c[R + j] < slo[j]) | (c[R + j] > shi[j]);
            score = score + soft_weight * (double)broken;
        }
        if (isnan(score)) { best = k; best_dist = dist; break; }  /* numpy.argmin: the first NaN */
        if (best < 0 || score < best_score) { best = k; best_score = score; best_dist = dist; }
    }
    out = Py_BuildValue("(nd)", best, best_dist);
release:
    PyBuffer_Release(&bc); PyBuffer_Release(&bt); PyBuffer_Release(&ba); PyBuffer_Release(&bsl); PyBuffer_Release(&bsh);
    return out;
}

/*
 * usable(sig, S, W, cost, n, lo, hi) -> (cols: C int64, sig: C * W int16, cost: n * C float64,
 *                                        reach: W int16) or None
 *
 * placement.cheapest's first step: the segments that break no requirement by themselves (no
 * robot where at most 0 may stand, none outside a region that must hold all n), their rows of
 * sig (S * W int16) and columns of cost (n * S float64), and reach: the largest count one more
 * robot can add to each column. None when no segment is usable.
 */
static PyObject *usable(PyObject *self, PyObject *args) {
    Py_buffer bs, bc, bl, bh;
    Py_ssize_t S, W, n;
    if (!PyArg_ParseTuple(args, "y*nny*ny*y*", &bs, &S, &W, &bc, &n, &bl, &bh)) return NULL;
    PyObject *out = NULL;
    int64_t *cols = NULL;
    int16_t *sig2 = NULL, *reach = NULL;
    double *cost2 = NULL;
    if (bs.len != S * W * 2 || bc.len != n * S * 8 || bl.len != W * 2 || bh.len != W * 2 || S < 0 || W < 0 || n < 0) {
        PyErr_SetString(PyExc_ValueError, "usable: inconsistent sizes");
        goto release;
    }
    const int16_t *sig = bs.buf, *lo = bl.buf, *hi = bh.buf;
    const double *cost = bc.buf;
    cols = malloc(sizeof(int64_t) * (S + 1));
    reach = calloc(W + 1, sizeof(int16_t));
    if (!cols || !reach) { PyErr_NoMemory(); goto release; }
    Py_ssize_t C = 0;
    for (Py_ssize_t g = 0; g < S; g++) {
        int ok = 1;
        for (Py_ssize_t j = 0; j < W && ok; j++) {
            const int16_t v = sig[g * W + j], cap = hi[j] < 1 ? hi[j] : 1, need = lo[j] >= n;
            ok = v <= cap && v >= need;
        }
        if (ok) cols[C++] = g;
    }
    if (C == 0) { Py_INCREF(Py_None); out = Py_None; goto release; }
    sig2 = malloc(sizeof(int16_t) * C * (W ? W : 1));
    cost2 = malloc(sizeof(double) * (n * C + 1));
    if (!sig2 || !cost2) { PyErr_NoMemory(); goto release; }
    for (Py_ssize_t c = 0; c < C; c++)
        for (Py_ssize_t j = 0; j < W; j++) {
            const int16_t v = sig[cols[c] * W + j];
            sig2[c * W + j] = v;
            if (c == 0 || v > reach[j]) reach[j] = v;
        }
    for (Py_ssize_t r = 0; r < n; r++)
        for (Py_ssize_t c = 0; c < C; c++) cost2[r * C + c] = cost[r * S + cols[c]];
    out = Py_BuildValue("(y#y#y#y#)", (const char *)cols, C * 8, (const char *)sig2, C * W * 2, (const char *)cost2,
                        n * C * 8, (const char *)reach, W * 2);
release:
    free(cols); free(sig2); free(reach); free(cost2);
    PyBuffer_Release(&bs); PyBuffer_Release(&bc); PyBuffer_Release(&bl); PyBuffer_Release(&bh);
    return out;
}

static PyMethodDef methods[] = {
    {"usable", usable, METH_VARARGS, "the segments a placement may use, their signatures and costs (placement.cheapest)"},
    {"pick", pick, METH_VARARGS, "the least-score state of the placement's last level (placement.cheapest)"},
    {"cheapest", cheapest, METH_VARARGS, "the least-movement placement's levels (placement.cheapest)"},
    {"branch", branch, METH_VARARGS, "the exact selection's branch and bound (see the file's comment)"},
    {"greedy", greedy, METH_VARARGS, "Listing 5.4 (selection.greedy)"},
    {"improve", improve, METH_VARARGS, "the exact selection's local search (selection.improve)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_selection", "the controller's exact selection", -1,
                                    methods};

PyMODINIT_FUNC PyInit__selection(void) { return PyModule_Create(&module); }
