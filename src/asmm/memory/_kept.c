/*
 * The k nearest of the points kept about a centre, for each row of a query
 * (asmm.memory.neighbours, where the numpy version of the same steps lives).
 *
 * For each query row i, following kept set j[i]:
 *   sq[t]  = sum over coordinates c, in order, of (kept[j, c, t] - x[c])^2
 *   the k smallest sq[t], ascending, ties by t (numpy's stable argsort);
 *   hit[i] = sqrt(sq of the k-th) + |x - centre[j]| < radius[j] * (1 - margin), and radius[j] > min_radius
 * and, where hit[i], the k distances and row numbers are written out.
 * The sums are those numpy forms from the same (d, m) layout, one
 * coordinate after another with no fused multiply-add, so that the answers
 * are the same to the bit.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* The element kinds a buffer may hold: float64, a Py_ssize_t-sized integer, a bool. */
enum kind { F64, INTP, BOOL };

static int
kind_ok(const Py_buffer *view, enum kind kind)
{
    const char *f = view->format ? view->format : "B";
    if (*f == '@' || *f == '=' || *f == '<')
        f++;
    if (f[0] == '\0' || f[1] != '\0')
        return 0;
    switch (kind) {
    case F64:
        return *f == 'd' && view->itemsize == 8;
    case INTP:
        return (*f == 'n' || *f == 'l' || *f == 'q') && view->itemsize == (Py_ssize_t)sizeof(Py_ssize_t);
    default:
        return *f == '?' && view->itemsize == 1;
    }
}

/* Acquire a C-contiguous buffer of `count` elements of `kind` (count < 0: too large to be one). */
static int
get(PyObject *obj, Py_buffer *view, int writable, enum kind kind, Py_ssize_t count, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    static const char *kinds[] = {"float64", "intp", "bool"};
    if (!kind_ok(view, kind)) {
        PyErr_Format(PyExc_ValueError, "%s must be an array of %s, got format %s", name, kinds[kind],
                     view->format ? view->format : "B");
    } else if (count < 0 || view->len != count * view->itemsize) {
        PyErr_Format(PyExc_ValueError, "%s must hold %zd elements, got %zd", name, count, view->len / view->itemsize);
    } else {
        return 0;
    }
    PyBuffer_Release(view);
    return -1;
}

/* a * b, or -1 when either is negative or the product would not fit. */
static Py_ssize_t
times(Py_ssize_t a, Py_ssize_t b)
{
    if (a < 0 || b < 0 || (a && b > PY_SSIZE_T_MAX / 8 / a))
        return -1;
    return a * b;
}

static PyObject *
kept_knn(PyObject *self, PyObject *args)
{
    PyObject *o_kept, *o_rows, *o_centres, *o_radius, *o_j, *o_points, *o_sq, *o_ix, *o_hit;
    Py_ssize_t p, d, m, n, k;
    double margin, min_radius;
    if (!PyArg_ParseTuple(args, "OOOOOOnnnnnddOOO", &o_kept, &o_rows, &o_centres, &o_radius, &o_j, &o_points,
                          &p, &d, &m, &n, &k, &margin, &min_radius, &o_sq, &o_ix, &o_hit))
        return NULL;
    if (p < 1 || d < 1 || n < 0 || k < 1 || m < k) {
        PyErr_SetString(PyExc_ValueError, "kept_knn needs p >= 1, d >= 1, n >= 0 and 1 <= k <= m");
        return NULL;
    }
    Py_buffer b[9];
    int got = 0;
    struct { PyObject *o; int w; enum kind kind; Py_ssize_t count; const char *name; } want[9] = {
        {o_kept, 0, F64, times(times(p, d), m), "kept"}, {o_rows, 0, INTP, times(p, m), "rows"},
        {o_centres, 0, F64, times(p, d), "centres"}, {o_radius, 0, F64, p, "radius"}, {o_j, 0, INTP, n, "j"},
        {o_points, 0, F64, times(n, d), "points"}, {o_sq, 1, F64, times(n, k), "out_sq"},
        {o_ix, 1, INTP, times(n, k), "out_ix"}, {o_hit, 1, BOOL, n, "hit"}};
    for (; got < 9; got++)
        if (get(want[got].o, &b[got], want[got].w, want[got].kind, want[got].count, want[got].name) < 0)
            goto fail;

    const double *kept = b[0].buf, *centres = b[2].buf, *radius = b[3].buf, *points = b[5].buf;
    const Py_ssize_t *rows = b[1].buf, *jj = b[4].buf;
    double *out_sq = b[6].buf;
    Py_ssize_t *out_ix = b[7].buf;
    char *hit = b[8].buf;
    double *sq = PyMem_Malloc((size_t)(m + k) * sizeof(double));
    Py_ssize_t *best = PyMem_Malloc((size_t)k * sizeof(Py_ssize_t));
    if (!sq || !best) {
        PyMem_Free(sq);
        PyMem_Free(best);
        PyErr_NoMemory();
        goto fail;
    }
    double *top = sq + m;
    Py_ssize_t n_hit = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        const Py_ssize_t j = jj[i];
        if (j < 0 || j >= p) {  /* not a kept set: leave the row to the tree */
            hit[i] = 0;
            continue;
        }
        const double *x = points + i * d, *set = kept + j * d * m, *c = centres + j * d;
        double shift = 0.0;
        for (Py_ssize_t a = 0; a < d; a++) {
            const double t = x[a] - c[a];
            shift += t * t;
        }
        shift = sqrt(shift);
        for (Py_ssize_t t = 0; t < m; t++) {
            const double u = set[t] - x[0];
            sq[t] = u * u;
        }
        for (Py_ssize_t a = 1; a < d; a++) {
            const double *row = set + a * m, xa = x[a];
            for (Py_ssize_t t = 0; t < m; t++) {
                const double u = row[t] - xa;
                sq[t] += u * u;
            }
        }
        /* the k smallest, ascending, the earlier first among equals: insertion into a sorted list */
        Py_ssize_t filled = 0;
        for (Py_ssize_t t = 0; t < m; t++) {
            const double v = sq[t];
            if (filled == k && !(v < top[k - 1]))
                continue;
            Py_ssize_t at = filled < k ? filled++ : k - 1;
            while (at > 0 && v < top[at - 1]) {
                top[at] = top[at - 1];
                best[at] = best[at - 1];
                at--;
            }
            top[at] = v;
            best[at] = t;
        }
        hit[i] = radius[j] > min_radius && sqrt(top[k - 1]) + shift < radius[j] * (1.0 - margin);
        if (hit[i]) {
            n_hit++;
            const Py_ssize_t *r = rows + j * m;
            for (Py_ssize_t a = 0; a < k; a++) {
                out_sq[i * k + a] = top[a];
                out_ix[i * k + a] = r[best[a]];
            }
        }
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(sq);
    PyMem_Free(best);
    for (int a = 0; a < 9; a++)
        PyBuffer_Release(&b[a]);
    return PyLong_FromSsize_t(n_hit);
fail:
    for (int a = 0; a < got; a++)
        PyBuffer_Release(&b[a]);
    return NULL;
}

static PyMethodDef methods[] = {
    {"kept_knn", kept_knn, METH_VARARGS,
     "kept_knn(kept, rows, centres, radius, j, points, p, d, m, n, k, margin, min_radius, out_sq, out_ix, hit)"
     " -> hits\n\n"
     "The k nearest kept points of each query row and whether they are provably its k nearest\n"
     "(asmm.memory.neighbours)."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_kept", "The kept-neighbour search in C.", -1, methods};

PyMODINIT_FUNC
PyInit__kept(void)
{
    return PyModule_Create(&module);
}
