/*
 * Bounded Voronoi edges, frame by frame: the C twin of matchlab/spatial/_edges.py.
 *
 * edges(x, y, hx, hy, keep) with x, y C-contiguous float64 (T, P), sites relative to the centre
 * of the rectangle [-hx, hx] x [-hy, hy], finite and distinct within a frame (the caller parks
 * absent sites far away and merges coincident ones). Returns bytes objects holding
 *   areas   (T, P)          cell areas
 *   pair_lo, pair_hi (T, n) bisector parameter interval of pair q = (I[q], J[q]), the pairs in
 *                           numpy.triu_indices(P, 1) order (empty when hi <= lo)
 *   wall_lo, wall_hi (T, 4, P) coordinate interval of each side (x=+hx, x=-hx, y=+hy, y=-hy)
 *                           owned by each site
 * (the last four only when keep is true, else None).
 *
 * The geometry is the one _edges.py documents: the bisector of i and j is M + t e with
 * e = perp(p_j - p_i) / 2; site k bounds t by c/s with c = (p_k - p_i).(p_k - p_j) and
 * s = cross(p_j - p_i, p_k - p_i), from above when s > 0 and from below when s < 0; a site on
 * the line between i and j (s = 0, c < 0) separates them. Every site is used, so the result is
 * exact; the loops are O(P^3) per frame but tight, which for P <= 22 beats pruning.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static PyObject *new_bytes(Py_ssize_t n, double **out) {
    PyObject *b = PyBytes_FromStringAndSize(NULL, n * (Py_ssize_t)sizeof(double));
    if (b) *out = (double *)PyBytes_AS_STRING(b);
    return b;
}

static void frame(const double *x, const double *y, int P, double hx, double hy, double *area,
                  double *plo, double *phi, double *wlo, double *whi) {
    for (int i = 0; i < P; i++) area[i] = 0.0;
    int q = 0;
    for (int i = 0; i < P; i++) {
        for (int j = i + 1; j < P; j++, q++) {
            double xi = x[i], yi = y[i], xj = x[j], yj = y[j];
            double dx = xj - xi, dy = yj - yi;
            double lo = -INFINITY, hi = INFINITY;
            for (int k = 0; k < P && lo < hi; k++) {
                if (k == i || k == j) continue;
                double ax = x[k] - xi, ay = y[k] - yi;
                double s = dx * ay - dy * ax;
                double c = ax * (x[k] - xj) + ay * (y[k] - yj);
                if (s > 0.0) {
                    double t = c / s;
                    if (t < hi) hi = t;
                } else if (s < 0.0) {
                    double t = c / s;
                    if (t > lo) lo = t;
                } else if (c < 0.0) {
                    hi = -INFINITY; /* k lies between i and j on their line */
                }
            }
            /* slab clip to the rectangle: x = mx + t ex, y = my + t ey */
            double mx = 0.5 * (xi + xj), my = 0.5 * (yi + yj);
            double ex = -0.5 * dy, ey = 0.5 * dx;
            if (ex != 0.0) {
                double t1 = (-hx - mx) / ex, t2 = (hx - mx) / ex;
                if (t1 > t2) { double tmp = t1; t1 = t2; t2 = tmp; }
                if (t1 > lo) lo = t1;
                if (t2 < hi) hi = t2;
            } else if (mx >= hx || mx <= -hx) {
                hi = -INFINITY; /* on or beyond a side: that side's edge belongs to the inner site */
            }
            if (ey != 0.0) {
                double t1 = (-hy - my) / ey, t2 = (hy - my) / ey;
                if (t1 > t2) { double tmp = t1; t1 = t2; t2 = tmp; }
                if (t1 > lo) lo = t1;
                if (t2 < hi) hi = t2;
            } else if (my >= hy || my <= -hy) {
                hi = -INFINITY;
            }
            if (plo) { plo[q] = lo; phi[q] = hi; }
            if (hi > lo) {
                /* height |D|/2 times length (hi - lo)|D|/2, halved, for both cells */
                double a = (hi - lo) * (dx * dx + dy * dy) * 0.125;
                area[i] += a;
                area[j] += a;
            }
        }
    }
    /* sides: on `across = W` (across = x for sides 0, 1; y for 2, 3) the point (W, u) is closer to
       i than to k when a u <= b, a = u_k - u_i, b = ((W - v_k)^2 + u_k^2 - (W - v_i)^2 - u_i^2) / 2 */
    for (int side = 0; side < 4; side++) {
        const double *along = side < 2 ? y : x;
        const double *across = side < 2 ? x : y;
        double W = side == 0 ? hx : side == 1 ? -hx : side == 2 ? hy : -hy;
        double lim = side < 2 ? hy : hx;
        for (int i = 0; i < P; i++) {
            double lo = -lim, hi = lim;
            double vi = W - across[i], ui = along[i];
            double ri = vi * vi + ui * ui;
            for (int k = 0; k < P && lo < hi; k++) {
                if (k == i) continue;
                double vk = W - across[k], uk = along[k];
                double a = uk - ui;
                double b = 0.5 * (vk * vk + uk * uk - ri);
                if (a > 0.0) {
                    double t = b / a;
                    if (t < hi) hi = t;
                } else if (a < 0.0) {
                    double t = b / a;
                    if (t > lo) lo = t;
                } else if (b < 0.0) {
                    hi = -INFINITY; /* k is nearer along the whole side */
                }
            }
            if (wlo) { wlo[side * P + i] = lo; whi[side * P + i] = hi; }
            if (hi > lo) area[i] += 0.5 * vi * (hi - lo) * (side == 1 || side == 3 ? -1.0 : 1.0);
        }
    }
    for (int i = 0; i < P; i++) if (area[i] < 0.0) area[i] = 0.0;
}

static PyObject *edges(PyObject *self, PyObject *args) {
    Py_buffer bx, by;
    double hx, hy;
    Py_ssize_t T, P;
    int keep;
    if (!PyArg_ParseTuple(args, "y*y*nnddp", &bx, &by, &T, &P, &hx, &hy, &keep)) return NULL;
    if (bx.len != T * P * (Py_ssize_t)sizeof(double) || by.len != bx.len) {
        PyBuffer_Release(&bx);
        PyBuffer_Release(&by);
        PyErr_SetString(PyExc_ValueError, "x and y must be float64 buffers of T * P values");
        return NULL;
    }
    Py_ssize_t n = P * (P - 1) / 2;
    double *area, *plo = NULL, *phi = NULL, *wlo = NULL, *whi = NULL;
    PyObject *o_area = new_bytes(T * P, &area);
    PyObject *o_plo = NULL, *o_phi = NULL, *o_wlo = NULL, *o_whi = NULL;
    if (keep) {
        o_plo = new_bytes(T * n, &plo);
        o_phi = new_bytes(T * n, &phi);
        o_wlo = new_bytes(T * 4 * P, &wlo);
        o_whi = new_bytes(T * 4 * P, &whi);
    }
    if (!o_area || (keep && (!o_plo || !o_phi || !o_wlo || !o_whi))) {
        Py_XDECREF(o_area); Py_XDECREF(o_plo); Py_XDECREF(o_phi); Py_XDECREF(o_wlo); Py_XDECREF(o_whi);
        PyBuffer_Release(&bx);
        PyBuffer_Release(&by);
        return NULL;
    }
    const double *x = (const double *)bx.buf, *y = (const double *)by.buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t t = 0; t < T; t++) {
        frame(x + t * P, y + t * P, (int)P, hx, hy, area + t * P,
              keep ? plo + t * n : NULL, keep ? phi + t * n : NULL,
              keep ? wlo + t * 4 * P : NULL, keep ? whi + t * 4 * P : NULL);
    }
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&bx);
    PyBuffer_Release(&by);
    if (!keep) return Py_BuildValue("(NOOOO)", o_area, Py_None, Py_None, Py_None, Py_None);
    return Py_BuildValue("(NNNNN)", o_area, o_plo, o_phi, o_wlo, o_whi);
}

static PyMethodDef methods[] = {
    {"edges", edges, METH_VARARGS, "edges(x, y, T, P, hx, hy, keep) -> (areas, pair_lo, pair_hi, wall_lo, wall_hi)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_voronoi", NULL, -1, methods};

PyMODINIT_FUNC PyInit__voronoi(void) { return PyModule_Create(&module); }
