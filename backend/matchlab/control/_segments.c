/*
 * The point classification of matchlab/control/actions.py (classify) and segmentation.py
 * (PitchModel.evaluate) in C: for every point the controller's segment search looks at (about
 * 1700 a frame: the grid, the probes, the robots and last frame's targets), its signature (which
 * regions hold it, packed into an int64 key as segmentation.pack packs it), its distance to the
 * nearest region boundary, and its clearance (actions.clearance: that distance, the field lines
 * less half a robot, the opponents and the ball less their gaps). It exists for the per-frame
 * budget: numpy spent a third of a segment search on these few passes over the points, one
 * temporary array per region and opponent, and a tenth of a millisecond on each few points.
 *
 * Each value is computed with the same operations in the same order as the numpy twins
 * (actions.classify_numpy, PitchModel.evaluate_numpy), so they agree bit for bit
 * (tests/control/test_kernels.py); setup.py builds this file with -ffp-contract=off so that no
 * multiply-add is fused.
 *
 * classify(xy, P, discs, column, outside, D, edges, owner, Q, R, lines, opponents, M, ball)
 *   xy:        bytes of P * 2 float64, the points;
 *   discs:     bytes of D * 3 float64 (centre x, centre y, radius; an infinite radius is the
 *              whole plane), column: D int64 the region of each disc, outside: D uint8 (the
 *              disc's complement);
 *   edges:     bytes of Q * 4 float64 (ax, ay, bx, by) the sides of the convex polygons,
 *              owner: Q int64 the region of each side (a polygon's sides are consecutive);
 *   R:         regions (at most 62);
 *   lines:     bytes of 5 float64 (half length, half width, robot half width, opponent gap,
 *              ball gap);
 *   opponents: bytes of M * 2 float64; ball: bytes of 2 float64 (NaN: no ball).
 * -> (keys: bytes of P int64, region margin: bytes of P float64, clearance: bytes of P float64)
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* One disc over all the points (classify): the point-by-point loop's disc step. The flags are
 * constants at each call: each of the four versions is one branch-free loop. */
static inline __attribute__((always_inline)) void disc_pass(const double *restrict X, const double *restrict Y,
        Py_ssize_t P, double cx, double cy, double r, int c, int outside, int finite, int64_t *restrict keys,
        double *restrict margin) {
    for (Py_ssize_t p = 0; p < P; p++) {
        const double x = X[p], y = Y[p];
        const double d = sqrt((x - cx) * (x - cx) + (y - cy) * (y - cy));
        const int64_t in = outside ? d > r : d < r;
        keys[p] |= in << c;
        if (finite) {
            const double b = fabs(d - r), m = margin[p];
            margin[p] = b < m ? b : m;
        }
    }
}

/* One side of a convex polygon over all the points (classify): its cross products' signs and the
 * distance to it, the point-by-point loop's side step. */
static inline __attribute__((always_inline)) void side_pass(const double *restrict X, const double *restrict Y,
        Py_ssize_t P, double ax, double ay, double dx, double dy, double L2, int along, uint8_t *restrict neg,
        uint8_t *restrict pos, double *restrict margin) {
    for (Py_ssize_t p = 0; p < P; p++) {
        const double x = X[p], y = Y[p];
        const double cross = dx * (y - ay) - dy * (x - ax);
        neg[p] |= cross < 0;
        pos[p] |= cross > 0;
        double u = 0.0;
        if (along) {
            u = ((x - ax) * dx + (y - ay) * dy) / L2;
            u = u < 0.0 ? 0.0 : u;
            u = u > 1.0 ? 1.0 : u;
        }
        const double ex = x - ax - u * dx, ey = y - ay - u * dy;
        const double b = sqrt(ex * ex + ey * ey), m = margin[p];
        margin[p] = b < m ? b : m;
    }
}

static PyObject *classify(PyObject *self, PyObject *args) {
    Py_buffer bxy, bdisc, bcol, bout, bedge, bown, blines, bopp, bball;
    Py_ssize_t P, D, Q, R, M;
    if (!PyArg_ParseTuple(args, "y*ny*y*y*ny*y*nny*y*ny*", &bxy, &P, &bdisc, &bcol, &bout, &D, &bedge, &bown, &Q, &R,
                          &blines, &bopp, &M, &bball))
        return NULL;
    PyObject *out = NULL, *kb = NULL, *mb = NULL, *cb = NULL;
    if (bxy.len != P * 16 || bdisc.len != D * 24 || bcol.len != D * 8 || bout.len != D || bedge.len != Q * 32 ||
        bown.len != Q * 8 || blines.len != 40 || bopp.len != M * 16 || bball.len != 16 || R < 0 || R > 62 || P < 0) {
        PyErr_SetString(PyExc_ValueError, "classify: inconsistent sizes");
        goto release;
    }
    const double *xy = bxy.buf, *disc = bdisc.buf, *edge = bedge.buf, *lines = blines.buf, *opp = bopp.buf,
                 *ball = bball.buf;
    const int64_t *col = bcol.buf, *own = bown.buf;
    const uint8_t *outside = bout.buf;
    for (Py_ssize_t i = 0; i < D; i++)
        if (col[i] < 0 || col[i] >= R) { PyErr_SetString(PyExc_ValueError, "classify: disc region out of range"); goto release; }
    for (Py_ssize_t i = 0; i < Q; i++)
        if (own[i] < 0 || own[i] >= R) { PyErr_SetString(PyExc_ValueError, "classify: side region out of range"); goto release; }
    kb = PyBytes_FromStringAndSize(NULL, P * 8);
    mb = PyBytes_FromStringAndSize(NULL, P * 8);
    cb = PyBytes_FromStringAndSize(NULL, P * 8);
    if (!kb || !mb || !cb) goto release;
    int64_t *keys = (int64_t *)PyBytes_AS_STRING(kb);
    double *margin = (double *)PyBytes_AS_STRING(mb), *clear = (double *)PyBytes_AS_STRING(cb);
    const double hl = lines[0], hw = lines[1], rh = lines[2], og = lines[3], bg = lines[4];
    const int has_ball = isfinite(ball[0]) && isfinite(ball[1]);
    /* Shape by shape over all the points (not point by point over the shapes): each inner loop
     * is one short branch-free pass over contiguous x and y (a third faster than the point-by-
     * point loop on a segment search's 1700 points), and every point still meets the same
     * operations in the same order, so the bits are those of the numpy twin. */
    double *X = PyMem_Malloc(sizeof(double) * (size_t)(3 * P + 1)), *Y = X + P, *D2 = X + 2 * P;
    uint8_t *neg = PyMem_Malloc((size_t)(2 * P + 1)), *pos = neg + P;
    if (!X || !neg) {
        PyMem_Free(X); PyMem_Free(neg);
        PyErr_NoMemory();
        goto release;
    }
    for (Py_ssize_t p = 0; p < P; p++) {
        X[p] = xy[2 * p], Y[p] = xy[2 * p + 1];
        keys[p] = 0;
        margin[p] = INFINITY;
    }
    for (Py_ssize_t i = 0; i < D; i++) {
        const double cx = disc[3 * i], cy = disc[3 * i + 1], r = disc[3 * i + 2];
        const int c = (int)col[i];
        if (outside[i] && isfinite(r)) disc_pass(X, Y, P, cx, cy, r, c, 1, 1, keys, margin);
        else if (outside[i]) disc_pass(X, Y, P, cx, cy, r, c, 1, 0, keys, margin);
        else if (isfinite(r)) disc_pass(X, Y, P, cx, cy, r, c, 0, 1, keys, margin);
        else disc_pass(X, Y, P, cx, cy, r, c, 0, 0, keys, margin);
    }
    for (Py_ssize_t q0 = 0; q0 < Q;) {  /* one polygon: its run of sides */
        Py_ssize_t q1 = q0;
        while (q1 < Q && own[q1] == own[q0]) q1++;
        memset(neg, 0, (size_t)(2 * P));
        for (Py_ssize_t q = q0; q < q1; q++) {
            const double ax = edge[4 * q], ay = edge[4 * q + 1], dx = edge[4 * q + 2] - ax, dy = edge[4 * q + 3] - ay;
            const double L2 = dx * dx + dy * dy;
            if (L2 > 0) side_pass(X, Y, P, ax, ay, dx, dy, L2, 1, neg, pos, margin);
            else side_pass(X, Y, P, ax, ay, dx, dy, L2, 0, neg, pos, margin);
        }
        const int c = (int)own[q0];
        for (Py_ssize_t p = 0; p < P; p++) keys[p] |= (int64_t)(1 - (neg[p] & pos[p])) << c;
        q0 = q1;
    }
    for (Py_ssize_t p = 0; p < P; p++) {
        double c = margin[p], v = hl - rh - fabs(X[p]);
        c = v < c ? v : c;
        v = hw - rh - fabs(Y[p]);
        clear[p] = v < c ? v : c;
        D2[p] = INFINITY;
    }
    if (M > 0) {
        for (Py_ssize_t o = 0; o < M; o++) {
            const double px = opp[2 * o], py = opp[2 * o + 1];
            for (Py_ssize_t p = 0; p < P; p++) {
                const double ox = X[p] - px, oy = Y[p] - py;
                const double e = ox * ox + oy * oy;
                D2[p] = e < D2[p] ? e : D2[p];
            }
        }
        for (Py_ssize_t p = 0; p < P; p++) {
            const double v = sqrt(D2[p]) - og;
            clear[p] = v < clear[p] ? v : clear[p];
        }
    }
    if (has_ball) {
        for (Py_ssize_t p = 0; p < P; p++) {
            const double bx = X[p] - ball[0], by = Y[p] - ball[1];
            const double v = sqrt(bx * bx + by * by) - bg;
            clear[p] = v < clear[p] ? v : clear[p];
        }
    }
    PyMem_Free(X);
    PyMem_Free(neg);
    out = PyTuple_Pack(3, kb, mb, cb);
release:
    Py_XDECREF(kb); Py_XDECREF(mb); Py_XDECREF(cb);
    PyBuffer_Release(&bxy); PyBuffer_Release(&bdisc); PyBuffer_Release(&bcol); PyBuffer_Release(&bout);
    PyBuffer_Release(&bedge); PyBuffer_Release(&bown); PyBuffer_Release(&blines); PyBuffer_Release(&bopp);
    PyBuffer_Release(&bball);
    return out;
}

/*
 * reach(points, margin, P, starts, need, S, xy, k) -> bytes of k * S float64: actions.Segments.reach,
 * from each of the k points xy to the nearest point of each segment lying need[s] deep (its
 * deepest, the first of its run, whatever its depth). points: P * 2 float64 grouped by segment
 * (starts: S + 1 int64), margin: P float64; need: S float64.
 */
static PyObject *reach(PyObject *self, PyObject *args) {
    Py_buffer bp, bm, bs, bn, bx;
    Py_ssize_t P, S, k;
    if (!PyArg_ParseTuple(args, "y*y*ny*y*ny*n", &bp, &bm, &P, &bs, &bn, &S, &bx, &k)) return NULL;
    PyObject *out = NULL;
    const double *pts = bp.buf, *margin = bm.buf, *need = bn.buf, *xy = bx.buf;
    const int64_t *starts = bs.buf;
    if (bp.len != P * 16 || bm.len != P * 8 || bs.len != (S + 1) * 8 || bn.len != S * 8 || bx.len != k * 16 || S < 0 ||
        k < 0 || (S > 0 && (starts[0] < 0 || starts[S] > P))) {
        PyErr_SetString(PyExc_ValueError, "reach: inconsistent sizes");
        goto release;
    }
    for (Py_ssize_t s = 0; s < S; s++)
        if (starts[s + 1] <= starts[s]) { PyErr_SetString(PyExc_ValueError, "reach: an empty segment"); goto release; }
    out = PyBytes_FromStringAndSize(NULL, k * S * 8);
    if (!out) goto release;
    double *d = (double *)PyBytes_AS_STRING(out);
    for (Py_ssize_t r = 0; r < k; r++) {
        const double x = xy[2 * r], y = xy[2 * r + 1];
        for (Py_ssize_t s = 0; s < S; s++) {
            double best = INFINITY;
            for (Py_ssize_t i = starts[s]; i < starts[s + 1]; i++) {
                if (i > starts[s] && !(margin[i] >= need[s])) continue;
                const double dx = x - pts[2 * i], dy = y - pts[2 * i + 1];
                const double e = sqrt(dx * dx + dy * dy);
                if (e < best) best = e;
            }
            d[r * S + s] = best;
        }
    }
release:
    PyBuffer_Release(&bp); PyBuffer_Release(&bm); PyBuffer_Release(&bs); PyBuffer_Release(&bn); PyBuffer_Release(&bx);
    return out;
}

/*
 * place(points, margin, P, starts, S, spacing, segment, xy, need, k, taken, T) -> bytes of k * 2 float64:
 * steps._place's loop over the robots sent to the nearest deep point of their segment (in the
 * order given), each Segments.nearest with the targets given so far (taken: T * 2 float64 first,
 * then those placed here): the point of segment[r] nearest xy[r] among its first points lying
 * need[r] deep (at least its deepest) that is spacing or more from every target given; failing
 * that, its first point (deepest first) that far from them, else the one furthest from them.
 */
static PyObject *place(PyObject *self, PyObject *args) {
    Py_buffer bp, bm, bs, bg, bx, bn, bt;
    Py_ssize_t P, S, k, T;
    double spacing;
    if (!PyArg_ParseTuple(args, "y*y*ny*ndy*y*y*ny*n", &bp, &bm, &P, &bs, &S, &spacing, &bg, &bx, &bn, &k, &bt, &T))
        return NULL;
    PyObject *out = NULL;
    double *given = NULL;
    const double *pts = bp.buf, *margin = bm.buf, *xy = bx.buf, *need = bn.buf, *taken0 = bt.buf;
    const int64_t *starts = bs.buf, *segment = bg.buf;
    if (bp.len != P * 16 || bm.len != P * 8 || bs.len != (S + 1) * 8 || bg.len != k * 8 || bx.len != k * 16 ||
        bn.len != k * 8 || bt.len != T * 16 || S < 0 || k < 0 || T < 0) {
        PyErr_SetString(PyExc_ValueError, "place: inconsistent sizes");
        goto release;
    }
    for (Py_ssize_t r = 0; r < k; r++) {
        int64_t g = segment[r];
        if (g < 0 || g >= S || starts[g] < 0 || starts[g + 1] > P || starts[g + 1] <= starts[g]) {
            PyErr_SetString(PyExc_ValueError, "place: a segment out of range or empty");
            goto release;
        }
    }
    given = malloc(sizeof(double) * 2 * (T + k + 1));
    out = PyBytes_FromStringAndSize(NULL, k * 16);
    if (!given || !out) { Py_CLEAR(out); PyErr_NoMemory(); goto release; }
    double *res = (double *)PyBytes_AS_STRING(out);
    Py_ssize_t n = T;
    for (Py_ssize_t i = 0; i < 2 * T; i++) given[i] = taken0[i];
    for (Py_ssize_t r = 0; r < k; r++) {
        const Py_ssize_t a = starts[segment[r]], b = starts[segment[r] + 1];
        Py_ssize_t deep = 0;
        for (Py_ssize_t i = a; i < b; i++) deep += margin[i] >= need[r];
        if (deep < 1) deep = 1;
        const double x = xy[2 * r], y = xy[2 * r + 1];
        Py_ssize_t best = -1;
        double bestd = INFINITY;
        for (Py_ssize_t i = a; i < a + deep; i++) {
            double g2 = INFINITY;
            for (Py_ssize_t t = 0; t < n; t++) {
                const double dx = pts[2 * i] - given[2 * t], dy = pts[2 * i + 1] - given[2 * t + 1];
                const double e = dx * dx + dy * dy;
                if (e < g2) g2 = e;
            }
            if (!(sqrt(g2) >= spacing)) continue;
            const double dx = pts[2 * i] - x, dy = pts[2 * i + 1] - y;
            const double d = sqrt(dx * dx + dy * dy);
            if (d < bestd) { bestd = d; best = i; }
        }
        if (best < 0) {  /* Segments.targets over the whole segment: deepest first, else furthest */
            Py_ssize_t far = a;
            double far_gap = -INFINITY;
            for (Py_ssize_t i = a; i < b; i++) {
                double gap = INFINITY;
                for (Py_ssize_t t = 0; t < n; t++) {
                    const double dx = pts[2 * i] - given[2 * t], dy = pts[2 * i + 1] - given[2 * t + 1];
                    const double e = sqrt(dx * dx + dy * dy);
                    if (e < gap) gap = e;
                }
                if (gap >= spacing) { best = i; break; }
                if (gap > far_gap) { far_gap = gap; far = i; }
            }
            if (best < 0) best = far;
        }
        res[2 * r] = given[2 * n] = pts[2 * best];
        res[2 * r + 1] = given[2 * n + 1] = pts[2 * best + 1];
        n++;
    }
release:
    free(given);
    PyBuffer_Release(&bp); PyBuffer_Release(&bm); PyBuffer_Release(&bs); PyBuffer_Release(&bg); PyBuffer_Release(&bx);
    PyBuffer_Release(&bn); PyBuffer_Release(&bt);
    return out;
}

/*
 * probes(centres, radii, C, distance, dirs8, dirs16, vertices, counts, K, fractions, half length,
 *        half width) -> (probes: bytes of P * 2 float64 on the field, crossings: bytes of X * 2 float64)
 *
 * actions.probe_points_numpy in C, point for point in its order: a little way (distance) from
 * every crossing of two circles in the 8 directions of dirs8; every centre; just inside and just
 * outside every circle in the 16 of dirs16; along the lines from each polygon's vertices to its
 * centroid at the given fractions (vertices: V * 2 float64, counts: K int64 vertices per polygon);
 * then only those on the field (|x| <= half length, |y| <= half width). The crossings come
 * first the "+" point of every crossing pair (pairs i < j in numpy.triu_indices's order), then
 * the "-" points, as _circle_circle returns them.
 */
static PyObject *probes(PyObject *self, PyObject *args) {
    Py_buffer bc, br, b8, b16, bv, bk, bf;
    Py_ssize_t C, K;
    double dist, hl, hw;
    if (!PyArg_ParseTuple(args, "y*y*ndy*y*y*y*ny*dd", &bc, &br, &C, &dist, &b8, &b16, &bv, &bk, &K, &bf, &hl, &hw))
        return NULL;
    PyObject *out = NULL;
    double *cross = NULL, *pts = NULL;
    const int64_t *counts = bk.buf;
    Py_ssize_t V = 0;
    for (Py_ssize_t k = 0; k < K && bk.len == K * 8; k++) V += counts[k];
    if (bc.len != C * 16 || br.len != C * 8 || b8.len != 8 * 16 || b16.len != 16 * 16 || bk.len != K * 8 ||
        bv.len != V * 16 || bf.len % 8 != 0 || C < 0 || K < 0) {
        PyErr_SetString(PyExc_ValueError, "probes: inconsistent sizes");
        goto release;
    }
    const double *c = bc.buf, *r = br.buf, *d8 = b8.buf, *d16 = b16.buf, *v = bv.buf, *fr = bf.buf;
    const Py_ssize_t F = bf.len / 8, pairs = C * (C - 1) / 2;
    cross = malloc(sizeof(double) * (4 * pairs + 2));
    if (!cross) { PyErr_NoMemory(); goto release; }
    /* the crossings: "+" points in the first half of a 2 * pairs buffer, "-" in the second */
    Py_ssize_t X = 0;
    double *minus = cross + 2 * pairs;
    for (Py_ssize_t i = 0; i < C; i++)
        for (Py_ssize_t j = i + 1; j < C; j++) {
            const double dx = c[2 * j] - c[2 * i], dy = c[2 * j + 1] - c[2 * i + 1];
            const double d = hypot(dx, dy);
            const double ri = r[i], rj = r[j];
            if (!((d > 0) && (d <= ri + rj) && (d >= fabs(ri - rj)))) continue;
            const double a = (ri * ri - rj * rj + d * d) / (2 * d);
            const double h2 = ri * ri - a * a;
            const double h = sqrt(h2 > 0.0 ? h2 : 0.0);
            const double ux = dx / d, uy = dy / d;
            const double mx = c[2 * i] + a * ux, my = c[2 * i + 1] + a * uy;
            const double px = -uy, py = ux;
            cross[2 * X] = mx + h * px; cross[2 * X + 1] = my + h * py;
            minus[2 * X] = mx - h * px; minus[2 * X + 1] = my - h * py;
            X++;
        }
    for (Py_ssize_t x = 0; x < X; x++) {  /* close up: the "-" points right after the X "+" ones */
        cross[2 * (X + x)] = minus[2 * x];
        cross[2 * (X + x) + 1] = minus[2 * x + 1];
    }
    X *= 2;
    const Py_ssize_t P = X * 8 + C + C * 32 + V * F;
    pts = malloc(sizeof(double) * (2 * P + 2));
    if (!pts) { PyErr_NoMemory(); goto release; }
    Py_ssize_t n = 0;
#define KEEP(X_, Y_) do { const double x_ = (X_), y_ = (Y_); \
        if (fabs(x_) <= hl && fabs(y_) <= hw) { pts[2 * n] = x_; pts[2 * n + 1] = y_; n++; } } while (0)
    for (Py_ssize_t x = 0; x < X; x++)
        for (int k = 0; k < 8; k++) KEEP(cross[2 * x] + dist * d8[2 * k], cross[2 * x + 1] + dist * d8[2 * k + 1]);
    for (Py_ssize_t i = 0; i < C; i++) KEEP(c[2 * i], c[2 * i + 1]);
    for (Py_ssize_t i = 0; i < C; i++)
        for (int side = 0; side < 2; side++) {
            double rad = r[i] + (side ? dist : -dist);
            if (!(rad >= 0.0)) rad = isnan(rad) ? rad : 0.0;  /* numpy.maximum(., 0): NaN stays NaN */
            for (int k = 0; k < 16; k++)
                KEEP(c[2 * i] + rad * d16[2 * k], c[2 * i + 1] + rad * d16[2 * k + 1]);
        }
    for (Py_ssize_t k = 0, first = 0; k < K; first += counts[k], k++) {
        double sx = 0.0, sy = 0.0;  /* the centroid as numpy's mean(axis=0): summed in order, then divided */
        for (Py_ssize_t q = first; q < first + counts[k]; q++) { sx += v[2 * q]; sy += v[2 * q + 1]; }
        const double mx = sx / (double)counts[k], my = sy / (double)counts[k];
        for (Py_ssize_t q = first; q < first + counts[k]; q++)
            for (Py_ssize_t f = 0; f < F; f++)
                KEEP(v[2 * q] + fr[f] * (mx - v[2 * q]), v[2 * q + 1] + fr[f] * (my - v[2 * q + 1]));
    }
#undef KEEP
    out = Py_BuildValue("(y#y#)", (const char *)pts, (Py_ssize_t)(n * 16), (const char *)cross, (Py_ssize_t)(X * 16));
release:
    free(cross);
    free(pts);
    PyBuffer_Release(&bc); PyBuffer_Release(&br); PyBuffer_Release(&b8); PyBuffer_Release(&b16);
    PyBuffer_Release(&bv); PyBuffer_Release(&bk); PyBuffer_Release(&bf);
    return out;
}

/*
 * group(xy, keys, region margin, clearance, P, boundary, length, R, extra_ok, k)
 *   -> (segment keys S int64, effect S * R uint8, deepest point S * 2 float64, its clearance S
 *       float64, points N * 2 float64 grouped by segment and deepest first, their clearances N
 *       float64, starts S + 1 int64, extra segment k int64, extra clearance k float64)
 *
 * The rest of actions.segment_actions after the classification, in one pass: the points whose
 * region margin exceeds ``boundary`` (the others lie on a boundary), sorted stably by signature
 * and then deepest first (actions._sort_key: the signature above 21 bits of quantised depth,
 * for R <= 41), grouped by signature; the last points, one per True of ``extra_ok`` (k bytes),
 * are the extra points, each given its segment (-1 and -inf when it was not kept).
 */
static PyObject *group(PyObject *self, PyObject *args) {
    Py_buffer bxy, bk, brm, bm, be;
    Py_ssize_t P, R, K;
    double boundary, length;
    if (!PyArg_ParseTuple(args, "y*y*y*y*nddny*n", &bxy, &bk, &brm, &bm, &P, &boundary, &length, &R, &be, &K))
        return NULL;
    PyObject *out = NULL;
    int64_t *idx = NULL, *tmp = NULL, *sk = NULL, *starts = NULL, *segk = NULL, *exseg = NULL, *where = NULL;
    double *best = NULL, *depth = NULL, *spts = NULL, *smar = NULL, *exmar = NULL;
    uint8_t *eff = NULL;
    if (bxy.len != P * 16 || bk.len != P * 8 || brm.len != P * 8 || bm.len != P * 8 || be.len != K || R < 0 ||
        R > 41 || P < 0 || K < 0) {
        PyErr_SetString(PyExc_ValueError, "group: inconsistent sizes");
        goto release;
    }
    const double *xy = bxy.buf, *rm = brm.buf, *mar = bm.buf;
    const int64_t *keys = bk.buf;
    const uint8_t *extra_ok = be.buf;
    Py_ssize_t tail = 0;
    for (Py_ssize_t j = 0; j < K; j++) tail += extra_ok[j] != 0;
    if (tail > P) { PyErr_SetString(PyExc_ValueError, "group: more extra points than points"); goto release; }
    idx = malloc(sizeof(int64_t) * (P + 1)); tmp = malloc(sizeof(int64_t) * (P + 1));
    sk = malloc(sizeof(int64_t) * (P + 1)); where = malloc(sizeof(int64_t) * (P + 1));
    if (!idx || !tmp || !sk || !where) { PyErr_NoMemory(); goto release; }
    Py_ssize_t N = 0;
    for (Py_ssize_t p = 0; p < P; p++) {
        where[p] = -1;
        if (!(rm[p] > boundary)) continue;
        double q = (length - mar[p]) / (2 * length) * 2097152.0;  /* 1 << 21 */
        q = q < 0 ? 0 : (q > 2097151.0 ? 2097151.0 : q);
        sk[p] = (keys[p] << 21) | (int64_t)q;
        idx[N++] = p;
    }
    /* bottom-up merge sort, ping-ponging between idx and tmp; the result is in `run` */
    int64_t *run = idx, *other = tmp;
    for (Py_ssize_t w = 1; w < N; w *= 2) {
        for (Py_ssize_t lo = 0; lo < N; lo += 2 * w) {
            const Py_ssize_t mid = lo + w < N ? lo + w : N, hi = lo + 2 * w < N ? lo + 2 * w : N;
            Py_ssize_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) other[o++] = sk[run[b]] < sk[run[a]] ? run[b++] : run[a++];
            while (a < mid) other[o++] = run[a++];
            while (b < hi) other[o++] = run[b++];
        }
        int64_t *t = run; run = other; other = t;
    }
    Py_ssize_t S = 0;
    for (Py_ssize_t i = 0; i < N; i++) S += (i == 0 || keys[run[i]] != keys[run[i - 1]]);
    starts = malloc(sizeof(int64_t) * (S + 1)); segk = malloc(sizeof(int64_t) * (S + 1));
    best = malloc(sizeof(double) * (2 * S + 1)); depth = malloc(sizeof(double) * (S + 1));
    spts = malloc(sizeof(double) * (2 * N + 1)); smar = malloc(sizeof(double) * (N + 1));
    eff = malloc(S * R + 1); exseg = malloc(sizeof(int64_t) * (K + 1)); exmar = malloc(sizeof(double) * (K + 1));
    if (!starts || !segk || !best || !depth || !spts || !smar || !eff || !exseg || !exmar) { PyErr_NoMemory(); goto release; }
    Py_ssize_t g = -1;
    for (Py_ssize_t i = 0; i < N; i++) {
        const int64_t p = run[i];
        if (i == 0 || keys[p] != keys[run[i - 1]]) {
            g++;
            starts[g] = i; segk[g] = keys[p];
            best[2 * g] = xy[2 * p]; best[2 * g + 1] = xy[2 * p + 1]; depth[g] = mar[p];
            for (Py_ssize_t r = 0; r < R; r++) eff[g * R + r] = (uint8_t)((keys[p] >> r) & 1);
        }
        where[p] = g;
        spts[2 * i] = xy[2 * p]; spts[2 * i + 1] = xy[2 * p + 1]; smar[i] = mar[p];
    }
    starts[S] = N;
    for (Py_ssize_t j = 0, p = P - tail; j < K; j++) {
        exseg[j] = -1; exmar[j] = -INFINITY;
        if (!extra_ok[j]) continue;
        if (where[p] >= 0) { exseg[j] = where[p]; exmar[j] = mar[p]; }
        p++;
    }
    out = Py_BuildValue("(y#y#y#y#y#y#y#y#y#)", (const char *)segk, (Py_ssize_t)(S * 8), (const char *)eff,
                        (Py_ssize_t)(S * R), (const char *)best, (Py_ssize_t)(S * 16), (const char *)depth,
                        (Py_ssize_t)(S * 8), (const char *)spts, (Py_ssize_t)(N * 16), (const char *)smar,
                        (Py_ssize_t)(N * 8), (const char *)starts, (Py_ssize_t)((S + 1) * 8), (const char *)exseg,
                        (Py_ssize_t)(K * 8), (const char *)exmar, (Py_ssize_t)(K * 8));
release:
    free(idx); free(tmp); free(sk); free(where); free(starts); free(segk); free(best); free(depth); free(spts);
    free(smar); free(eff); free(exseg); free(exmar);
    PyBuffer_Release(&bxy); PyBuffer_Release(&bk); PyBuffer_Release(&brm); PyBuffer_Release(&bm); PyBuffer_Release(&be);
    return out;
}

/*
 * near(cost, n, S, need, depth, extra_segment, extra_margin, k, robots, mine, has_mine, keep, bonus)
 *   -> (cost: bytes of n * S float64, how: bytes of n * S int8)
 *
 * steps._near_cost for every segment, after Segments.reach gave ``cost`` (n * S, each robot's
 * distance to the nearest point ``need`` deep of each segment): how 3 everywhere; where a robot
 * stands ``need`` deep inside a segment (its own position, the last n extra points) cost 0 and
 * how 2; with ``mine`` (the previous targets, the first n extra points) where one still lies
 * min(keep, depth / 2) deep in its segment, its distance to the robot less ``bonus`` and how 1.
 */
static PyObject *near(PyObject *self, PyObject *args) {
    Py_buffer bc, bn, bd, bs, bm, br, bmine;
    Py_ssize_t n, S, K;
    int has_mine;
    double keep, bonus;
    if (!PyArg_ParseTuple(args, "y*nny*y*y*y*ny*y*pdd", &bc, &n, &S, &bn, &bd, &bs, &bm, &K, &br, &bmine, &has_mine,
                          &keep, &bonus))
        return NULL;
    PyObject *out = NULL;
    double *cost = NULL;
    int8_t *how = NULL;
    const Py_ssize_t k0 = has_mine ? n : 0;
    if (bc.len != n * S * 8 || bn.len != S * 8 || bd.len != S * 8 || bs.len != K * 8 || bm.len != K * 8 ||
        br.len != n * 16 || (has_mine && bmine.len != n * 16) || K != k0 + n || n < 0 || S < 0) {
        PyErr_SetString(PyExc_ValueError, "near: inconsistent sizes");
        goto release;
    }
    const double *c0 = bc.buf, *need = bn.buf, *depth = bd.buf, *em = bm.buf, *rob = br.buf, *mine = bmine.buf;
    const int64_t *es = bs.buf;
    cost = malloc(sizeof(double) * (n * S + 1));
    how = malloc(n * S + 1);
    if (!cost || !how) { PyErr_NoMemory(); goto release; }
    memcpy(cost, c0, sizeof(double) * n * S);
    memset(how, 3, n * S);
    for (Py_ssize_t r = 0; r < n; r++) {
        const int64_t here = es[k0 + r];
        if (here >= 0 && here < S && em[k0 + r] >= need[here]) {
            cost[r * S + here] = 0.0;
            how[r * S + here] = 2;
        }
    }
    if (has_mine)
        for (Py_ssize_t r = 0; r < n; r++) {
            const int64_t seg = es[r];
            if (seg < 0 || seg >= S) continue;
            const double half = 0.5 * depth[seg];
            const double floor = keep < half ? keep : half;  /* numpy.minimum(keep, depth / 2) */
            if (!(em[r] >= floor)) continue;
            const double dx = rob[2 * r] - mine[2 * r], dy = rob[2 * r + 1] - mine[2 * r + 1];
            cost[r * S + seg] = sqrt(dx * dx + dy * dy) - bonus;
            how[r * S + seg] = 1;
        }
    out = Py_BuildValue("(y#y#)", (const char *)cost, (Py_ssize_t)(n * S * 8), (const char *)how, (Py_ssize_t)(n * S));
release:
    free(cost);
    free(how);
    PyBuffer_Release(&bc); PyBuffer_Release(&bn); PyBuffer_Release(&bd); PyBuffer_Release(&bs);
    PyBuffer_Release(&bm); PyBuffer_Release(&br); PyBuffer_Release(&bmine);
    return out;
}

static PyMethodDef methods[] = {
    {"place", place, METH_VARARGS, "the nearest deep points of their segments for robots in turn (steps._place)"},
    {"classify", classify, METH_VARARGS, "signatures, region margins and clearances of points (actions.classify)"},
    {"probes", probes, METH_VARARGS, "the probe points and circle crossings of a frame's regions (actions.probe_points)"},
    {"group", group, METH_VARARGS, "the segments of classified points, grouped and sorted (actions.segment_actions)"},
    {"near", near, METH_VARARGS, "the near placement's cost and way for every segment (steps._near_cost)"},
    {"reach", reach, METH_VARARGS, "from points to the nearest deep enough point of every segment (Segments.reach)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_segments", "the controller's point classification", -1,
                                    methods};

PyMODINIT_FUNC PyInit__segments(void) { return PyModule_Create(&module); }
