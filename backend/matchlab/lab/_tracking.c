/*
 * The robots' alpha-beta filters of matchlab/lab/tracking.py (Tracker.update) in C: one camera
 * frame's sightings of both colours into the tracks, in place. It exists for the loop's budget:
 * the same filter on Python floats cost 0.25 ms of every frame inside the 60 Hz loop (its
 * interpreter runs cold between frames there, about 3x its back-to-back time), on 2 x N tracks
 * of three numbers.
 *
 * Each value comes from the same operations in the same order as Tracker.update_numpy, the
 * reference (Python's float %, which numpy's mod matches, for the heading wrap), so the two agree
 * bit for bit (tests/lab/test_vision.py); setup.py builds this file with -ffp-contract=off so
 * that no multiply-add is fused.
 *
 * robots(pose, vel, last, seen, age, blue, yellow, n, t, dt, a, b, a_th, b_th, jump2, lost_after)
 *   pose, vel: writable float64 (2, n, 3) C-contiguous (x, y, heading / vx, vy, omega), updated;
 *   last:      writable float64 (2, n), each track's last sighting (s), updated;
 *   seen:      writable uint8 (2, n), set to 1 where this frame saw the robot (else 0);
 *   age:       writable float64 (2, n), set to t - last;
 *   blue, yellow: dicts {robot id: (x, y, heading)};
 *   b, b_th:   the velocity gains already divided by dt; jump2: max_jump squared.
 * -> the number of sightings of ids outside 0..n-1
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* Python's float % (Objects/floatobject.c float_rem): the remainder takes the divisor's sign */
static double py_mod(double x, double w) {
    double mod = fmod(x, w);
    if (mod) {
        if ((w < 0) != (mod < 0)) mod += w;
    } else {
        mod = copysign(0.0, w);
    }
    return mod;
}

/* tracking._wrap1 */
static double wrap(double a) { return py_mod(a + M_PI, 2 * M_PI) - M_PI; }

/* Python's float ** 2.0 (float_pow): the platform pow of the magnitude */
static double square(double x) { return pow(fabs(x), 2.0); }

typedef struct {
    Py_ssize_t k;  /* colour * n + id */
    double x, y, heading;
} Sighting;

static int writable(Py_buffer *b, Py_ssize_t len, const char *name) {
    if (b->len != len || !PyBuffer_IsContiguous(b, 'C')) {
        PyErr_Format(PyExc_ValueError, "robots: %s must be %zd contiguous bytes", name, len);
        return 0;
    }
    return 1;
}

static PyObject *robots(PyObject *self, PyObject *args) {
    Py_buffer bpose, bvel, blast, bseen, bage;
    PyObject *teams[2];
    Py_ssize_t n;
    double t, dt, a, b, a_th, b_th, jump2, lost_after;
    if (!PyArg_ParseTuple(args, "w*w*w*w*w*O!O!ndddddddd", &bpose, &bvel, &blast, &bseen, &bage, &PyDict_Type,
                          &teams[0], &PyDict_Type, &teams[1], &n, &t, &dt, &a, &b, &a_th, &b_th, &jump2, &lost_after))
        return NULL;
    PyObject *out = NULL;
    long long unknown = 0;
    if (n < 0 || !writable(&bpose, 2 * n * 3 * 8, "pose") || !writable(&bvel, 2 * n * 3 * 8, "vel") ||
        !writable(&blast, 2 * n * 8, "last") || !writable(&bseen, 2 * n, "seen") || !writable(&bage, 2 * n * 8, "age"))
        goto release;
    double *pose = (double *)bpose.buf, *vel = (double *)bvel.buf, *last = (double *)blast.buf,
           *age = (double *)bage.buf;
    unsigned char *seen = (unsigned char *)bseen.buf;
    /* read every sighting first: a malformed one raises before any track has changed */
    Py_ssize_t cap = PyDict_GET_SIZE(teams[0]) + PyDict_GET_SIZE(teams[1]), m = 0;
    Sighting *got = PyMem_Malloc(sizeof(Sighting) * (size_t)(cap > 0 ? cap : 1));
    if (got == NULL) {
        PyErr_NoMemory();
        goto release;
    }
    for (int c = 0; c < 2; c++) {
        Py_ssize_t pos = 0;
        PyObject *key, *value;
        while (PyDict_Next(teams[c], &pos, &key, &value)) {
            long long rid = PyLong_AsLongLong(key);
            if (rid == -1 && PyErr_Occurred()) goto free;
            if (rid < 0 || rid >= n) {
                unknown++;
                continue;
            }
            PyObject *z = PySequence_Fast(value, "robots: a sighting must be (x, y, heading)");
            if (z == NULL) goto free;
            if (PySequence_Fast_GET_SIZE(z) != 3) {
                Py_DECREF(z);
                PyErr_SetString(PyExc_ValueError, "robots: a sighting must be (x, y, heading)");
                goto free;
            }
            PyObject **item = PySequence_Fast_ITEMS(z);
            Sighting g = {c * n + rid, PyFloat_AsDouble(item[0]), PyFloat_AsDouble(item[1]), PyFloat_AsDouble(item[2])};
            Py_DECREF(z);
            if (PyErr_Occurred()) goto free;
            got[m++] = g;
        }
    }
    memset(seen, 0, (size_t)(2 * n));
    for (Py_ssize_t i = 0; i < m; i++) {
        Py_ssize_t k = got[i].k;
        double zx = got[i].x, zy = got[i].y, zt = got[i].heading;
        if (!(isfinite(zx) && isfinite(zy) && isfinite(zt))) continue;
        double *P = pose + 3 * k, *V = vel + 3 * k;
        seen[k] = 1;
        last[k] = t;
        double x = P[0], y = P[1], th = P[2], vx = V[0], vy = V[1], w = V[2];
        double px = x + vx * dt, py = y + vy * dt;
        if (!isfinite(px) || square(zx - px) + square(zy - py) > jump2) { /* a new track */
            P[0] = zx, P[1] = zy, P[2] = wrap(zt);
            V[0] = V[1] = V[2] = 0.0;
            continue;
        }
        double pt = wrap(th + w * dt);
        double rx = zx - px, ry = zy - py, rt = wrap(zt - pt);
        P[0] = px + a * rx, P[1] = py + a * ry, P[2] = wrap(pt + a_th * rt);
        V[0] = vx + b * rx, V[1] = vy + b * ry, V[2] = w + b_th * rt;
    }
    for (Py_ssize_t k = 0; k < 2 * n; k++) age[k] = t - last[k];
    for (Py_ssize_t k = 0; k < 2 * n; k++) {
        if (seen[k]) continue;
        double *P = pose + 3 * k, *V = vel + 3 * k;
        if (age[k] > lost_after) {
            P[0] = P[1] = P[2] = NAN;
            V[0] = V[1] = V[2] = 0.0;
        } else { /* coasting on the prediction */
            double x = P[0], y = P[1], th = P[2];
            P[0] = x + V[0] * dt, P[1] = y + V[1] * dt, P[2] = wrap(th + V[2] * dt);
        }
    }
    out = PyLong_FromLongLong(unknown);
free:
    PyMem_Free(got);
release:
    PyBuffer_Release(&bpose);
    PyBuffer_Release(&bvel);
    PyBuffer_Release(&blast);
    PyBuffer_Release(&bseen);
    PyBuffer_Release(&bage);
    return out;
}

static PyMethodDef methods[] = {
    {"robots", robots, METH_VARARGS, "one frame's sightings into the robots' alpha-beta tracks (Tracker.update)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_tracking", "the lab's tracking filter", -1, methods};

PyMODINIT_FUNC PyInit__tracking(void) { return PyModule_Create(&module); }
