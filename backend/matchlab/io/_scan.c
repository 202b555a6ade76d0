/*
 * Token scanner for text logs (RoboCup .rcg show lines and similar S-expressions).
 *
 * scan(buf) -> (values: bytes of float64, kinds: bytes of uint8)
 *
 * Tokens are separated by whitespace and parentheses. Each newline is emitted as a token of
 * kind '\n' so callers can find line boundaries in token space. A numeric token (decimal with
 * optional sign, fraction and exponent, or 0x hexadecimal) has kind 0 and its value; any other
 * token has kind = its first byte and value NaN; a token that starts like a number but is not
 * one has kind 0xFF.
 *
 * Decimal values are exact: mantissa / 10^k with an exact mantissa (< 2^53) and k <= 22 is a
 * single correctly rounded IEEE operation, the same double strtod returns; other cases go
 * through strtod itself. The pure-Python fallback in matchlab/io/scan.py produces identical
 * arrays and is what the tests compare this kernel against.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static const double POW10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* Character classes: 1 = delimiter, 2 = newline (also a delimiter), 4 = starts a number. */
static unsigned char CLASS[256];

static void init_classes(void) {
    CLASS[(unsigned char)' '] = CLASS[(unsigned char)'\t'] = CLASS[(unsigned char)'\r'] = 1;
    CLASS[(unsigned char)'('] = CLASS[(unsigned char)')'] = 1;
    CLASS[(unsigned char)'\n'] = 1 | 2;
    for (int c = '0'; c <= '9'; c++) CLASS[c] = 4;
    CLASS[(unsigned char)'-'] = CLASS[(unsigned char)'+'] = CLASS[(unsigned char)'.'] = 4;
}


static int hexval(unsigned char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Parse s[0:n) as a number. Returns 1 and sets *out on success. */
static int parse_number(const unsigned char *s, Py_ssize_t n, double *out) {
    Py_ssize_t i = 0;
    int neg = 0;
    if (n >= 3 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
        uint64_t v = 0;
        for (i = 2; i < n; i++) {
            int h = hexval(s[i]);
            if (h < 0 || i > 17) return 0;
            v = (v << 4) | (uint64_t)h;
        }
        *out = (double)v;
        return 1;
    }
    if (s[i] == '-' || s[i] == '+') { neg = s[i] == '-'; i++; }
    uint64_t mant = 0;
    int frac = 0, seen_digit = 0, exact = 1;
    for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) {
        seen_digit = 1;
        if (mant < 900719925474099ULL) mant = mant * 10 + (s[i] - '0');
        else exact = 0;
    }
    if (i < n && s[i] == '.') {
        i++;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) {
            seen_digit = 1;
            if (mant < 900719925474099ULL) { mant = mant * 10 + (s[i] - '0'); frac++; }
            else exact = 0;
        }
    }
    if (!seen_digit) return 0;
    int exp10 = 0;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        int eneg = 0, edig = 0, e = 0;
        if (i < n && (s[i] == '-' || s[i] == '+')) { eneg = s[i] == '-'; i++; }
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) { edig = 1; if (e < 10000) e = e * 10 + (s[i] - '0'); }
        if (!edig) return 0;
        exp10 = eneg ? -e : e;
    }
    if (i != n) return 0;
    int p = exp10 - frac;
    double v;
    if (exact && mant < (1ULL << 53) && p >= -22 && p <= 22) {
        v = p < 0 ? (double)mant / POW10[-p] : (double)mant * POW10[p];
    } else {
        char tmp[128];
        if (n >= (Py_ssize_t)sizeof(tmp)) return 0;
        memcpy(tmp, s, (size_t)n);
        tmp[n] = 0;
        char *end = NULL;
        v = strtod(tmp, &end);
        if (end != tmp + n) return 0;
        *out = v;
        return 1;
    }
    *out = neg ? -v : v;
    return 1;
}

static PyObject *scan(PyObject *self, PyObject *args) {
    Py_buffer view;
    if (!PyArg_ParseTuple(args, "y*", &view)) return NULL;
    const unsigned char *s = (const unsigned char *)view.buf;
    Py_ssize_t n = view.len;

    /* One pass into buffers that grow geometrically; text logs hold about one token per
       four bytes, so a third of the length is rarely exceeded. */
    Py_ssize_t cap = n / 3 + 16, t = 0, i = 0;
    double *v = (double *)malloc((size_t)cap * sizeof(double));
    unsigned char *k = (unsigned char *)malloc((size_t)cap);
    int oom = (v == NULL || k == NULL);

    Py_BEGIN_ALLOW_THREADS
    while (!oom && i < n) {
        unsigned char c = s[i];
        unsigned char cls = CLASS[c];
        if (cls == 1) { i++; continue; }
        if (t == cap) {
            cap *= 2;
            double *v2 = (double *)realloc(v, (size_t)cap * sizeof(double));
            unsigned char *k2 = (unsigned char *)realloc(k, (size_t)cap);
            if (v2) v = v2;
            if (k2) k = k2;
            if (!v2 || !k2) { oom = 1; break; }
        }
        if (cls & 2) { v[t] = NAN; k[t] = '\n'; t++; i++; continue; }
        Py_ssize_t j = i + 1;
        while (j < n && !(CLASS[s[j]] & 1)) j++;
        if (cls & 4) {
            double x;
            if (parse_number(s + i, j - i, &x)) { v[t] = x; k[t] = 0; }
            else { v[t] = NAN; k[t] = 0xFF; }
        } else {
            v[t] = NAN;
            k[t] = c;
        }
        t++;
        i = j;
    }
    Py_END_ALLOW_THREADS

    PyBuffer_Release(&view);
    if (oom) { free(v); free(k); return PyErr_NoMemory(); }
    PyObject *values = PyBytes_FromStringAndSize((const char *)v, t * (Py_ssize_t)sizeof(double));
    PyObject *kinds = PyBytes_FromStringAndSize((const char *)k, t);
    free(v);
    free(k);
    if (!values || !kinds) { Py_XDECREF(values); Py_XDECREF(kinds); return NULL; }
    return Py_BuildValue("(NN)", values, kinds);
}

static PyMethodDef methods[] = {
    {"scan", scan, METH_VARARGS, "scan(buf) -> (float64 values bytes, uint8 kinds bytes)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_scan", NULL, -1, methods};

PyMODINIT_FUNC PyInit__scan(void) {
    init_classes();
    return PyModule_Create(&module);
}
