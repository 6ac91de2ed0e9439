/* molmorph/python/_core.c — the CPython extension `molmorph._core` over
 * libmolmorph (CPython C API and numpy's C API; HACKING.md says why).
 *
 * The Python package (molmorph/python/molmorph/) builds its API on these
 * few functions; this file only converts: Python objects to the library's
 * arrays and back, library statuses to exceptions carrying the library's
 * message (OSError for I/O, ValueError for parse and argument errors,
 * MemoryError, RuntimeError for internal errors).  It never prints.
 *
 * Ownership: a Structure object owns its molecule, selection and spheres;
 * the numpy arrays it hands out (xyz, radii) are views of the spheres'
 * memory with the Structure as their base, so no coordinate is copied.
 * Coordinates coming in are used in place when they are C-contiguous
 * float64 n×3 (numpy copies only when the layout differs).  Morph frames
 * leave as one array that owns the library's buffer.  The GIL is released
 * around every call that reads files or computes.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <stdlib.h>
#include <string.h>

#include "core/molmorph.h"

/* numpy's C API, imported by the first call that makes or reads an array:
 * import_array at module init would import numpy (0.1-0.2 s of CPU) for
 * every `import molmorph`, also when only a report is asked for (track of
 * a file).  Called with the GIL held; returns -1 with the error set. */
static int numpy_ready;
static int need_numpy(void)
{
    if (!numpy_ready) {
        if (_import_array() < 0)
            return -1;
        numpy_ready = 1;
    }
    return 0;
}

/* Raises the exception that matches the library's status, with its
 * message; returns NULL for `return fail(...)`. */
static PyObject *fail(const mm_err *err)
{
    PyObject *type = PyExc_RuntimeError;
    switch (err->code) {
    case MM_EIO: type = PyExc_OSError; break;
    case MM_EPARSE: case MM_EINVAL: case MM_EEMPTY: case MM_EUNSUP: type = PyExc_ValueError; break;
    case MM_ENOMEM: type = PyExc_MemoryError; break;
    default: break;
    }
    PyErr_SetString(type, err->msg[0] ? err->msg : mm_err_name(err->code));
    return NULL;
}

/* Raises ValueError "what, not VALUE" (PyErr_Format has no %g). */
static PyObject *bad_value(const char *what, double v)
{
    char msg[160];
    snprintf(msg, sizeof msg, "%s, not %g", what, v);
    PyErr_SetString(PyExc_ValueError, msg);
    return NULL;
}

/* ------------------------------------------------------------------ Structure */

typedef struct {
    PyObject_HEAD
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;     /* the selected atoms' spheres, probe 0 */
    char missing[256];   /* elements without a Bondi radius */
} Structure;

static void structure_dealloc(Structure *s)
{
    mm_spheres_free(s->sph);
    mm_selection_free(s->sel);
    mm_mol_free(s->mol);
    Py_TYPE(s)->tp_free((PyObject *)s);
}

/* A 1-D or n×3 float64 view of data with s as its base. */
static PyObject *view(Structure *s, double *data, int nd, npy_intp *dims)
{
    if (need_numpy() < 0)
        return NULL;
    PyObject *a = PyArray_SimpleNewFromData(nd, dims, NPY_DOUBLE, data);
    if (!a)
        return NULL;
    Py_INCREF(s);
    if (PyArray_SetBaseObject((PyArrayObject *)a, (PyObject *)s) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

static PyObject *structure_xyz(Structure *s, void *closure)
{
    (void)closure;
    npy_intp dims[2] = {(npy_intp)s->sph->n, 3};
    return view(s, s->sph->xyz, 2, dims);
}

static PyObject *structure_radii(Structure *s, void *closure)
{
    (void)closure;
    npy_intp dims[1] = {(npy_intp)s->sph->n};
    return view(s, s->sph->r, 1, dims);
}

static PyObject *structure_source(Structure *s, void *closure)
{
    (void)closure;
    return PyUnicode_DecodeFSDefault(s->mol->source ? s->mol->source : "");
}

static PyObject *structure_missing(Structure *s, void *closure)
{
    (void)closure;
    return PyUnicode_FromString(s->missing);
}

/* A str of at most n bytes of a fixed field, undecodable bytes escaped. */
static PyObject *text(const char *s, size_t n)
{
    return PyUnicode_DecodeUTF8(s, (Py_ssize_t)strnlen(s, n), "surrogateescape");
}

/* The atom table of n records (atoms[idx[i]], or atoms[i] when idx is
 * NULL) as a dict of lists and int64 arrays. */
static PyObject *atom_table(const mm_atom *atoms, const size_t *idx, size_t n)
{
    if (need_numpy() < 0)
        return NULL;
    static const char *const keys[] = {"names", "resnames", "chains", "icodes", "elements",
                                       "segids", "resseq", "serial", "index"};
    PyObject *cols[9] = {NULL}, *d = NULL;
    npy_intp dims[1] = {(npy_intp)n};
    for (int c = 0; c < 6; c++)
        if (!(cols[c] = PyList_New((Py_ssize_t)n)))
            goto done;
    for (int c = 6; c < 9; c++)
        if (!(cols[c] = PyArray_SimpleNew(1, dims, NPY_INT64)))
            goto done;
    for (size_t i = 0; i < n; i++) {
        size_t k = idx ? idx[i] : i;
        const mm_atom *a = &atoms[k];
        char ic[2] = {a->icode == ' ' ? 0 : a->icode, 0};
        PyObject *v[6] = {text(a->name, sizeof a->name), text(a->resname, sizeof a->resname),
                          text(a->chain, sizeof a->chain), text(ic, 2),
                          text(a->element, sizeof a->element), text(a->segid, sizeof a->segid)};
        for (int c = 0; c < 6; c++) {
            if (!v[c]) {
                for (int j = 0; j < 6; j++)
                    Py_XDECREF(v[j]);
                goto done;
            }
            PyList_SET_ITEM(cols[c], (Py_ssize_t)i, v[c]);
        }
        ((npy_int64 *)PyArray_DATA((PyArrayObject *)cols[6]))[i] = a->resseq;
        ((npy_int64 *)PyArray_DATA((PyArrayObject *)cols[7]))[i] = a->serial;
        ((npy_int64 *)PyArray_DATA((PyArrayObject *)cols[8]))[i] = (npy_int64)k;
    }
    if (!(d = PyDict_New()))
        goto done;
    for (int c = 0; c < 9; c++)
        if (PyDict_SetItemString(d, keys[c], cols[c]) < 0) {
            Py_CLEAR(d);
            break;
        }
done:
    for (int c = 0; c < 9; c++)
        Py_XDECREF(cols[c]);
    return d;
}

static PyObject *structure_atoms(Structure *s, PyObject *noargs)
{
    (void)noargs;
    return atom_table(s->mol->atoms, s->sel->atom, s->sel->n);
}

static PyGetSetDef structure_getset[] = {
    {"xyz", (getter)structure_xyz, NULL, "n×3 float64 coordinates (Å), a view", NULL},
    {"radii", (getter)structure_radii, NULL, "n van der Waals radii (Å), a view", NULL},
    {"source", (getter)structure_source, NULL, "the file it was read from", NULL},
    {"missing_radii", (getter)structure_missing, NULL,
     "elements without a Bondi radius (given 1.80 Å)", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef structure_methods[] = {
    {"atoms", (PyCFunction)structure_atoms, METH_NOARGS, "the atom table as a dict"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject StructureType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "molmorph._core.Structure",
    .tp_basicsize = sizeof(Structure),
    .tp_dealloc = (destructor)structure_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A molecule, the atoms the policy kept and their spheres (libmolmorph).",
    .tp_getset = structure_getset,
    .tp_methods = structure_methods,
};

/* The policy of the keyword arguments; *sel (caller frees) is the compiled
 * selection or NULL. */
static int make_policy(mm_policy *p, int model, const char *select, const char *chains,
                       int water, int hydrogens, mm_atomsel **sel, mm_err *err)
{
    mm_policy_default(p);
    *sel = NULL;
    if (model < 1)
        return mm_err_set(err, MM_EINVAL, "model needs a model number from 1, not %d", model);
    p->model = model;
    p->chains = chains;
    p->keep_water = water;
    p->keep_hydrogens = hydrogens;
    p->probe = 0;
    if (select && mm_atomsel_compile(select, sel, err))
        return err->code;
    p->select = *sel;
    return MM_OK;
}

/* Applies the policy to s->mol and makes its spheres (probe 0). */
static int structure_finish(Structure *s, const mm_policy *p, mm_err *err)
{
    int rc = mm_select(s->mol, p, &s->sel, err);
    if (!rc)
        rc = mm_select_spheres(s->mol, s->sel, 0.0, &s->sph, s->missing, sizeof s->missing, err);
    return rc;
}

static PyObject *py_read(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", "format", "model", "select", "chains", "keep_water",
                             "keep_hydrogens", NULL};
    PyObject *pathobj;
    const char *format = NULL, *select = NULL, *chains = NULL;
    int model = 1, water = 0, hydrogens = 0;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|zizzpp", kwlist, PyUnicode_FSConverter,
                                     &pathobj, &format, &model, &select, &chains, &water,
                                     &hydrogens))
        return NULL;
    Structure *s = PyObject_New(Structure, &StructureType);
    if (!s) {
        Py_DECREF(pathobj);
        return NULL;
    }
    s->mol = NULL, s->sel = NULL, s->sph = NULL, s->missing[0] = 0;
    mm_err err;
    mm_policy pol;
    mm_atomsel *as = NULL;
    int rc = make_policy(&pol, model, select, chains, water, hydrogens, &as, &err);
    const char *path = PyBytes_AS_STRING(pathobj);
    Py_BEGIN_ALLOW_THREADS
    if (!rc)
        rc = mm_read(path, format, &s->mol, &err);
    if (!rc)
        rc = structure_finish(s, &pol, &err);
    Py_END_ALLOW_THREADS
    mm_atomsel_free(as);
    Py_DECREF(pathobj);
    if (rc) {
        Py_DECREF(s);
        return fail(&err);
    }
    return (PyObject *)s;
}

/* A C-contiguous float64 array of shape (n, 3) (n = -1: any) from obj, a
 * new reference without copying when obj already is one. */
static PyArrayObject *coords(PyObject *obj, npy_intp n, const char *what)
{
    if (need_numpy() < 0)
        return NULL;
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(obj, NPY_DOUBLE, 2, 2,
                                                        NPY_ARRAY_IN_ARRAY);
    if (!a)
        return NULL;
    if (PyArray_DIM(a, 1) != 3 || (n >= 0 && PyArray_DIM(a, 0) != n)) {
        PyErr_Format(PyExc_ValueError, "%s: coordinates of shape (%zd, 3) needed, not (%zd, %zd)",
                     what, (Py_ssize_t)(n >= 0 ? n : PyArray_DIM(a, 0)),
                     (Py_ssize_t)PyArray_DIM(a, 0), (Py_ssize_t)PyArray_DIM(a, 1));
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* Copies Python string item i of seq into a fixed field of size n (the
 * empty string for None); -1 with an exception when it does not fit. */
static int field(PyObject *seq, Py_ssize_t i, char *out, size_t n, const char *what)
{
    out[0] = 0;
    if (!seq || seq == Py_None)
        return 0;
    PyObject *item = PySequence_GetItem(seq, i);
    if (!item)
        return -1;
    PyObject *b = NULL;
    if (PyBytes_Check(item))
        b = (Py_INCREF(item), item);
    else if (item != Py_None) {
        PyObject *str = PyObject_Str(item);     /* numpy strings, numbers: their text */
        b = str ? PyUnicode_AsUTF8String(str) : NULL;
        Py_XDECREF(str);
    }
    Py_DECREF(item);
    if (item != Py_None && !b)
        return -1;
    if (b && (size_t)PyBytes_GET_SIZE(b) >= n) {
        PyErr_Format(PyExc_ValueError, "atom %zd: %s '%s' is longer than %zu characters", i, what,
                     PyBytes_AS_STRING(b), n - 1);
        Py_DECREF(b);
        return -1;
    }
    if (b) {
        memcpy(out, PyBytes_AS_STRING(b), (size_t)PyBytes_GET_SIZE(b) + 1);
        Py_DECREF(b);
    }
    return 0;
}

/* Atom i of the table given by from_atoms' sequences into *a; -1 with an
 * exception on a bad value. */
static int table_atom(PyObject *const *col, const double *xyz, const double *radii, Py_ssize_t i,
                      mm_atom *a)
{
    char ic[3];
    memset(a, 0, sizeof *a);
    if (field(col[0], i, a->name, sizeof a->name, "name") < 0
        || field(col[1], i, a->resname, sizeof a->resname, "resname") < 0
        || field(col[2], i, a->chain, sizeof a->chain, "chain") < 0
        || field(col[3], i, ic, 2, "icode") < 0
        || field(col[4], i, a->element, sizeof a->element, "element") < 0
        || field(col[5], i, a->segid, sizeof a->segid, "segid") < 0)
        return -1;
    long resseq = 0;
    if (col[6] && col[6] != Py_None) {
        PyObject *r = PySequence_GetItem(col[6], i);
        resseq = r ? PyLong_AsLong(r) : -1;
        Py_XDECREF(r);
        if (PyErr_Occurred())
            return -1;
    }
    a->resseq = (int)resseq;
    a->serial = (int)i + 1;
    a->icode = ic[0] ? ic[0] : ' ';
    a->altloc = ' ';
    a->occupancy = 1;
    a->radius = radii ? radii[i] : 0;
    memcpy(a->xyz, xyz + 3 * i, sizeof a->xyz);
    snprintf(a->name_raw, sizeof a->name_raw, strlen(a->name) < 4 ? " %-3s" : "%s", a->name);
    if (!a->element[0]) {
        mm_pdb_infer_element(a->name_raw, a->resname, a->element);
        a->element_inferred = 1;
    } else if (a->element[1])
        a->element[1] = (char)(a->element[1] | 0x20);   /* "FE" -> "Fe" */
    return 0;
}

static PyObject *py_from_atoms(PyObject *self, PyObject *args, PyObject *kw)
{
    if (need_numpy() < 0)
        return NULL;
    static char *kwlist[] = {"xyz", "names", "resnames", "chains", "icodes", "elements", "segids",
                             "resseq", "radii", "source", "select", "keep_water",
                             "keep_hydrogens", NULL};
    PyObject *xyzobj, *col[7] = {NULL}, *radobj = Py_None;
    const char *source = "atoms", *select = NULL;
    int water = 0, hydrogens = 0;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OOOOOOOOszpp", kwlist, &xyzobj, &col[0],
                                     &col[1], &col[2], &col[3], &col[4], &col[5], &col[6],
                                     &radobj, &source, &select, &water, &hydrogens))
        return NULL;
    PyArrayObject *xa = coords(xyzobj, -1, source), *ra = NULL;
    if (!xa)
        return NULL;
    npy_intp n = PyArray_DIM(xa, 0);
    if (radobj != Py_None) {
        ra = (PyArrayObject *)PyArray_FROMANY(radobj, NPY_DOUBLE, 1, 1, NPY_ARRAY_IN_ARRAY);
        if (!ra || PyArray_DIM(ra, 0) != n) {
            if (ra)
                PyErr_Format(PyExc_ValueError, "%s: %zd radii for %zd atoms", source,
                             (Py_ssize_t)PyArray_DIM(ra, 0), (Py_ssize_t)n);
            Py_XDECREF(ra);
            Py_DECREF(xa);
            return NULL;
        }
    }
    Structure *s = PyObject_New(Structure, &StructureType);
    mm_err err;
    mm_policy pol;
    mm_atomsel *as = NULL;
    int rc = MM_OK, bad = !s;
    if (s) {
        s->mol = NULL, s->sel = NULL, s->sph = NULL, s->missing[0] = 0;
        rc = mm_mol_create(source, "atoms", &s->mol, &err);
    }
    const double *xyz = PyArray_DATA(xa), *radii = ra ? PyArray_DATA(ra) : NULL;
    for (npy_intp i = 0; !bad && !rc && i < n; i++) {
        mm_atom a;
        if (table_atom(col, xyz, radii, i, &a) < 0)
            bad = 1;
        else
            rc = mm_mol_add_atom(s->mol, &a, &err);
    }
    if (!bad && !rc)
        rc = make_policy(&pol, 1, select, NULL, water, hydrogens, &as, &err);
    if (!bad && !rc)
        rc = structure_finish(s, &pol, &err);
    mm_atomsel_free(as);
    Py_DECREF(xa);
    Py_XDECREF(ra);
    if (bad || rc) {
        Py_XDECREF(s);
        return bad ? NULL : fail(&err);
    }
    return (PyObject *)s;
}

/* ------------------------------------------------------------------ voids */

/* The frame's spheres: s's radii plus probe at coordinates xyz (s's own
 * when NULL), into *out (whose r the caller frees). */
static int probe_spheres(const Structure *s, const double *xyz, double probe, mm_spheres *out,
                         mm_err *err)
{
    out->n = s->sph->n;
    out->xyz = (double *)(xyz ? xyz : s->sph->xyz);
    out->atom = s->sph->atom;
    out->r = mm_alloc_array(out->n, sizeof *out->r);
    if (!out->r)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < out->n; i++)
        out->r[i] = s->sph->r[i] + probe;
    return MM_OK;
}

/* A json_t as compact text, with the CLI's 8 significant digits
 * (formats/report.c mm_report_dump) and its key order, so that the dict
 * Python parses equals the one parsed from the CLI's --json output. */
static PyObject *json_text(json_t *o)
{
    if (!o)
        return PyErr_NoMemory();
    char *t = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8));
    json_decref(o);
    if (!t)
        return PyErr_NoMemory();
    PyObject *r = PyUnicode_DecodeUTF8(t, (Py_ssize_t)strlen(t), "replace");
    free(t);
    return r;
}

/* The frame's voids as a list of (volume, area, ms_volume, ms_area,
 * clearance, (x, y, z), lining sphere indices as int64 array). */
static PyObject *void_list(const mm_frame_topo *t)
{
    if (need_numpy() < 0)
        return NULL;
    PyObject *l = PyList_New((Py_ssize_t)t->n_voids);
    for (size_t v = 0; l && v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        npy_intp dims[1] = {(npy_intp)s->n_lining};
        PyObject *lin = PyArray_SimpleNew(1, dims, NPY_INT64);
        if (!lin) {
            Py_CLEAR(l);
            break;
        }
        for (size_t k = 0; k < s->n_lining; k++)
            ((npy_int64 *)PyArray_DATA((PyArrayObject *)lin))[k] = (npy_int64)s->lining[k];
        PyObject *item = Py_BuildValue("ddddd(ddd)N", s->volume, s->area, s->ms_volume,
                                       s->ms_area, s->clearance, s->centre[0], s->centre[1],
                                       s->centre[2], lin);
        if (!item) {
            Py_CLEAR(l);
            break;
        }
        PyList_SET_ITEM(l, (Py_ssize_t)v, item);
    }
    return l;
}

/* The voids of one structure with both volume models, as `molmorph voids`
 * computes them (molmorph/cmd_voids.c): MS at the probe of the spheres. */
static int analyze_probe(const mm_spheres *sph, const Structure *s, const char *label,
                         double probe, mm_tracking_frame *tf, mm_err *err)
{
    uint64_t *keys = NULL;
    int rc = mm_tracking_keys(s->mol, s->sel, &keys, err);
    if (!rc)
        rc = mm_track_analyze_probe(sph, keys, probe, &tf->topo, err);
    if (!rc)
        rc = mm_tracking_frame_keep(tf, s->mol, s->sel, label, err);
    free(keys);
    return rc;
}

static PyObject *py_voids(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"structure", "probe", "xyz", "label", NULL};
    Structure *s;
    double probe = MM_DEFAULT_PROBE;
    PyObject *xyzobj = Py_None;
    const char *label = NULL;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!|dOz", kwlist, &StructureType, &s, &probe,
                                     &xyzobj, &label))
        return NULL;
    if (!(probe >= 0 && probe <= 10))
        return bad_value("probe needs a radius in Å from 0 to 10", probe);
    PyArrayObject *xa = NULL;
    if (xyzobj != Py_None && !(xa = coords(xyzobj, (npy_intp)s->sph->n, "voids")))
        return NULL;
    if (!label)
        label = s->mol->source;
    mm_spheres sph;
    mm_tracking_frame tf;
    mm_err err;
    memset(&tf, 0, sizeof tf);
    int rc = probe_spheres(s, xa ? PyArray_DATA(xa) : NULL, probe, &sph, &err);
    Py_BEGIN_ALLOW_THREADS
    if (!rc)
        rc = analyze_probe(&sph, s, label, probe, &tf, &err);
    Py_END_ALLOW_THREADS
    free(sph.r);
    Py_XDECREF(xa);
    PyObject *r = NULL;
    if (rc)
        fail(&err);
    else {
        const long *b = tf.topo->betti;
        r = Py_BuildValue("(lll)NN", b[0], b[1], b[2], void_list(tf.topo),
                          json_text(mm_report_voids_json(label, &tf, probe)));
    }
    mm_tracking_frame_free(&tf);
    return r;
}

/* ------------------------------------------------------------ tunnels, persistence */

/* The tunnels of s at probe as the text `molmorph tunnels --json` writes
 * (formats/report_tunnels.c): ring_tol < 0 keeps the library's default. */
static PyObject *py_tunnels(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"structure", "probe", "ring_tol", "label", NULL};
    Structure *s;
    mm_tunnels_opts to;
    mm_tunnels_opts_default(&to);
    double probe = to.probe, ring_tol = -1;
    const char *label = NULL;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!|ddz", kwlist, &StructureType, &s, &probe,
                                     &ring_tol, &label))
        return NULL;
    if (!(probe >= 0 && probe <= 10))
        return bad_value("probe needs a radius in Å from 0 to 10", probe);
    if (ring_tol > 10)
        return bad_value("ring_tol needs a distance in Å from 0 to 10", ring_tol);
    to.probe = probe;
    if (ring_tol >= 0)
        to.ring_tol = ring_tol;
    mm_spheres sph;
    mm_tunnels *t = NULL;
    mm_err err;
    int rc = probe_spheres(s, NULL, probe, &sph, &err);
    Py_BEGIN_ALLOW_THREADS
    if (!rc)
        rc = mm_tunnels_find_inflated(&sph, &to, &t, &err);
    Py_END_ALLOW_THREADS
    free(sph.r);
    PyObject *r = rc ? fail(&err)
        : json_text(mm_report_tunnels_json(label ? label : s->mol->source, t, s->mol->atoms,
                                           s->sph->atom));
    mm_tunnels_free(t);
    return r;
}

/* The persistence diagram of the weighted alpha filtration of s's spheres
 * inflated by probe (core/persist.h) as arrays: per finite pair its
 * dimension, birth and death α (Å²), the probe radii (Å) at which it is born
 * and dies, their conversion spread, and the pair's simplices' spheres;
 * plus the essential classes per dimension. */
static PyObject *persist_arrays(const mm_persist *p, const mm_alpha *a, double probe)
{
    if (need_numpy() < 0)
        return NULL;
    npy_intp n = (npy_intp)p->n_pairs, d2[2] = {n, 2};
    PyObject *dim = PyArray_SimpleNew(1, &n, NPY_INT64);
    PyObject *alpha = PyArray_SimpleNew(2, d2, NPY_DOUBLE);
    PyObject *prb = PyArray_SimpleNew(2, d2, NPY_DOUBLE);
    PyObject *spr = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    PyObject *ids = PyArray_SimpleNew(2, d2, NPY_INT64), *r = NULL;
    if (dim && alpha && prb && spr && ids) {
        npy_int64 *dm = PyArray_DATA((PyArrayObject *)dim), *id = PyArray_DATA((PyArrayObject *)ids);
        double *al = PyArray_DATA((PyArrayObject *)alpha), *pb = PyArray_DATA((PyArrayObject *)prb);
        double *sp = PyArray_DATA((PyArrayObject *)spr);
        for (npy_intp k = 0; k < n; k++) {
            const mm_persist_pair *pr = &p->pairs[k];
            double sb, sd;
            mm_persist_probe(p, a, pr->birth_simplex, pr->birth, probe, &pb[2 * k], &sb);
            mm_persist_probe(p, a, pr->death_simplex, pr->death, probe, &pb[2 * k + 1], &sd);
            dm[k] = pr->dim;
            al[2 * k] = pr->birth;
            al[2 * k + 1] = pr->death;
            sp[k] = sb > sd ? sb : sd;
            id[2 * k] = (npy_int64)pr->birth_simplex;
            id[2 * k + 1] = (npy_int64)pr->death_simplex;
        }
        r = Py_BuildValue("{s:O,s:O,s:O,s:O,s:O,s:(lll)}", "dim", dim, "alpha", alpha, "probe",
                          prb, "spread", spr, "simplices", ids, "essential", p->n_essential[0],
                          p->n_essential[1], p->n_essential[2]);
    }
    Py_XDECREF(dim);
    Py_XDECREF(alpha);
    Py_XDECREF(prb);
    Py_XDECREF(spr);
    Py_XDECREF(ids);
    return r;
}

static PyObject *py_persistence(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"structure", "probe", NULL};
    Structure *s;
    double probe = 1.4;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!|d", kwlist, &StructureType, &s, &probe))
        return NULL;
    if (!(probe >= 0 && probe <= 10))
        return bad_value("probe needs a radius in Å from 0 to 10", probe);
    mm_spheres sph;
    mm_alpha *a = NULL;
    mm_persist *p = NULL;
    mm_err err;
    int rc = probe_spheres(s, NULL, probe, &sph, &err);
    Py_BEGIN_ALLOW_THREADS
    if (!rc)
        rc = mm_alpha_create(sph.n, sph.xyz, sph.r, &a, &err);
    if (!rc)
        rc = mm_persist_compute(a, &p, &err);
    Py_END_ALLOW_THREADS
    free(sph.r);
    PyObject *r = rc ? fail(&err) : persist_arrays(p, a, probe);
    mm_persist_free(p);
    mm_alpha_free(a);
    return r;
}

/* ------------------------------------------------------------------ track */

/* The tracking report as the text `molmorph track --json` writes (frames,
 * tracks, families, ranking), written to memory; frees res. */
static PyObject *tracking_out(int rc, mm_tracking_result *res, const mm_err *err)
{
    if (rc)
        return fail(err);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    int bad = !f || mm_report_tracking_write_json(res, f);
    bad |= f && fclose(f) != 0;
    mm_tracking_result_free(res);
    PyObject *r = bad ? PyErr_NoMemory() : PyUnicode_DecodeUTF8(buf, (Py_ssize_t)len, "replace");
    free(buf);
    return r;
}

/* The frames of seq as arrays of s's shape (new references in arr[]). */
static int frame_arrays(const Structure *s, PyObject *seq, PyArrayObject **arr, mm_spheres *sph,
                        mm_spheres **ptr, const double *r)
{
    Py_ssize_t nf = PySequence_Fast_GET_SIZE(seq);
    for (Py_ssize_t k = 0; k < nf; k++) {
        char what[64];
        snprintf(what, sizeof what, "frame %zd", k + 1);
        if (!(arr[k] = coords(PySequence_Fast_GET_ITEM(seq, k), (npy_intp)s->sph->n, what)))
            return -1;
        sph[k].n = s->sph->n;
        sph[k].xyz = PyArray_DATA(arr[k]);
        sph[k].r = (double *)r;
        sph[k].atom = s->sph->atom;
        ptr[k] = &sph[k];
    }
    return 0;
}

static PyObject *py_track(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"structure", "frames", "probe", "overlap", "source", NULL};
    Structure *s;
    PyObject *frames;
    double probe = MM_DEFAULT_PROBE, overlap = 0.5;
    const char *source = "frames";
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!O|dds", kwlist, &StructureType, &s, &frames,
                                     &probe, &overlap, &source))
        return NULL;
    if (!(overlap > 0 && overlap <= 1))
        return bad_value("overlap needs a fraction in (0, 1]", overlap);
    if (!(probe >= 0 && probe <= 10))
        return bad_value("probe needs a radius in Å from 0 to 10", probe);
    PyObject *seq = PySequence_Fast(frames, "frames must be an iterable of n×3 arrays");
    if (!seq)
        return NULL;
    Py_ssize_t nf = PySequence_Fast_GET_SIZE(seq);
    PyArrayObject **arr = calloc((size_t)nf + 1, sizeof *arr);
    mm_spheres *sph = calloc((size_t)nf + 1, sizeof *sph), **ptr = calloc((size_t)nf + 1, sizeof *ptr);
    mm_spheres rs;
    uint64_t *keys = NULL;
    mm_tracking_result *res = NULL;
    mm_track_opts to;
    mm_err err;
    int rc = arr && sph && ptr ? MM_OK : mm_err_set(&err, MM_ENOMEM, "out of memory");
    rs.r = NULL;
    if (!rc && nf == 0)
        rc = mm_err_set(&err, MM_EEMPTY, "%s: no frames", source);
    rc = rc ? rc : probe_spheres(s, NULL, probe, &rs, &err);
    PyObject *out = NULL;
    if (!rc && frame_arrays(s, seq, arr, sph, ptr, rs.r) < 0)
        goto done;
    mm_track_opts_default(&to);
    to.overlap = overlap;
    rc = rc ? rc : mm_tracking_keys(s->mol, s->sel, &keys, &err);
    Py_BEGIN_ALLOW_THREADS
    if (!rc)
        rc = mm_tracking_spheres(ptr, (size_t)nf, keys, s->mol, s->sel, source, probe, &to, &res,
                                 &err);
    Py_END_ALLOW_THREADS
    out = tracking_out(rc, res, &err);
done:
    for (Py_ssize_t k = 0; arr && k < nf; k++)
        Py_XDECREF(arr[k]);
    free(arr);
    free(sph);
    free(ptr);
    free(rs.r);
    free(keys);
    Py_DECREF(seq);
    return out;
}

/* The incremental tracker's sink: each linked frame goes to the report. */
static int stream_sink(void *ctx, const mm_tracking_result *r, const mm_tracking_frame *f,
                       size_t k, mm_err *err)
{
    (void)r;
    return mm_report_track_frame(ctx, f, k, err);
}

/* One frame of the stream: analysed, kept and linked without the GIL. */
static int stream_frame(mm_tracking_stream *st, const Structure *s, const mm_spheres *sph,
                        const uint64_t *keys, double probe, size_t k, mm_tracking_frame *tf,
                        mm_err *err)
{
    char label[32];
    snprintf(label, sizeof label, "frame %zu", k + 1);
    memset(tf, 0, sizeof *tf);
    int rc = mm_track_analyze_probe(sph, keys, probe, &tf->topo, err);
    if (!rc)
        rc = mm_tracking_frame_keep(tf, s->mol, s->sel, label, err);
    return rc ? rc : mm_tracking_stream_add(st, tf, err);
}

/* The frames of the iterator it, one at a time: each n×3 array is released
 * as soon as its frame is linked (the tracker keeps O(atoms + tracks); the
 * report is written as the frames come, formats/report.h).  Returns the
 * status; a Python error is left set with MM_EINVAL and err->msg empty. */
static int stream_frames(const Structure *s, PyObject *it, const double *r, const uint64_t *keys,
                         double probe, mm_tracking_stream *st, mm_tracking_result **res,
                         mm_err *err)
{
    mm_tracking_frame tf[2];
    memset(tf, 0, sizeof tf);
    int rc = MM_OK;
    PyObject *item;
    size_t k = 0;
    while (!rc && (item = PyIter_Next(it))) {
        char what[64];
        snprintf(what, sizeof what, "frame %zu", k + 1);
        PyArrayObject *xa = coords(item, (npy_intp)s->sph->n, what);
        Py_DECREF(item);
        if (!xa)
            break;
        mm_spheres sph = {s->sph->n, PyArray_DATA(xa), (double *)r, s->sph->atom};
        Py_BEGIN_ALLOW_THREADS
        rc = stream_frame(st, s, &sph, keys, probe, k, &tf[k % 2], err);
        /* the tracker borrows a frame until the next add */
        mm_tracking_frame_free(&tf[(k + 1) % 2]);
        Py_END_ALLOW_THREADS
        Py_DECREF(xa);
        k++;
    }
    if (!rc && PyErr_Occurred())
        rc = mm_err_set(err, MM_EINVAL, "%s", "");
    if (!rc && k == 0)
        rc = mm_err_set(err, MM_EEMPTY, "frames: no frames");
    if (!rc)   /* the last frame is still borrowed */
        rc = mm_tracking_stream_finish(st, res, err);
    mm_tracking_frame_free(&tf[0]);
    mm_tracking_frame_free(&tf[1]);
    return rc;
}

/* track over any iterable of n×3 arrays, streamed: the report `molmorph
 * track --json` writes for those frames ("frames_count" is nframes, which
 * the caller gives when it knows it). */
static PyObject *py_track_stream(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"structure", "frames", "probe", "overlap", "source", "nframes",
                             NULL};
    Structure *s;
    PyObject *frames;
    double probe = MM_DEFAULT_PROBE, overlap = 0.5;
    const char *source = "frames";
    Py_ssize_t nframes = 0;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!O|ddsn", kwlist, &StructureType, &s, &frames,
                                     &probe, &overlap, &source, &nframes))
        return NULL;
    if (!(overlap > 0 && overlap <= 1))
        return bad_value("overlap needs a fraction in (0, 1]", overlap);
    if (!(probe >= 0 && probe <= 10))
        return bad_value("probe needs a radius in Å from 0 to 10", probe);
    PyObject *it = PyObject_GetIter(frames);
    if (!it)
        return NULL;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    mm_report_track_writer *w = NULL;
    mm_tracking_stream *st = NULL;
    mm_tracking_result *res = NULL;
    mm_spheres rs = {0, NULL, NULL, NULL};
    uint64_t *keys = NULL;
    mm_track_opts to;
    mm_err err;
    mm_track_opts_default(&to);
    to.overlap = overlap;
    int rc = f ? probe_spheres(s, NULL, probe, &rs, &err)
               : mm_err_set(&err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = mm_tracking_keys(s->mol, s->sel, &keys, &err);
    if (!rc)
        rc = mm_report_track_begin(f, 'j', NULL, 0, source, probe, overlap, (size_t)nframes, NULL,
                                   &w, &err);
    if (!rc)
        rc = mm_tracking_stream_create(source, probe, &to, stream_sink, w, &st, &err);
    if (!rc)
        rc = stream_frames(s, it, rs.r, keys, probe, st, &res, &err);
    if (!rc)
        rc = mm_report_track_end(w, res, NULL, &err);
    int bad = f && fclose(f) != 0;
    PyObject *out = NULL;
    if (PyErr_Occurred())
        ;
    else if (rc)
        fail(&err);
    else
        out = bad ? PyErr_NoMemory() : PyUnicode_DecodeUTF8(buf, (Py_ssize_t)len, "replace");
    mm_tracking_result_free(res);
    mm_tracking_stream_free(st);
    mm_report_track_free(w);
    free(buf);
    free(rs.r);
    free(keys);
    Py_DECREF(it);
    return out;
}

/* Tracks a trajectory file (or several structure files) as `molmorph track`
 * reads them: mm_source_open, the range, the policy, mm_source_track. */
static PyObject *py_track_source(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"paths", "top", "format", "select", "chains", "keep_water",
                             "keep_hydrogens", "probe", "overlap", "start", "stop", "step",
                             "unwrap", NULL};
    PyObject *paths;
    const char *top = NULL, *format = NULL, *select = NULL, *chains = NULL;
    int water = 0, hydrogens = 0, unwrap = 1;
    long start = 1, stop = 0, step = 1;
    double probe = MM_DEFAULT_PROBE, overlap = 0.5;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|zzzzppddlllp", kwlist, &paths, &top, &format,
                                     &select, &chains, &water, &hydrogens, &probe, &overlap,
                                     &start, &stop, &step, &unwrap))
        return NULL;
    if (!(overlap > 0 && overlap <= 1) || !(probe >= 0 && probe <= 10))
        return PyErr_Format(PyExc_ValueError, "probe must be in [0, 10] Å and overlap in (0, 1]");
    PyObject *seq = PySequence_Fast(paths, "paths must be a list of file names");
    if (!seq)
        return NULL;
    Py_ssize_t np = PySequence_Fast_GET_SIZE(seq);
    const char **pv = calloc((size_t)np + 1, sizeof *pv);
    if (!pv) {
        Py_DECREF(seq);
        return PyErr_NoMemory();
    }
    for (Py_ssize_t i = 0; i < np; i++)
        if (!(pv[i] = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(seq, i)))) {
            free(pv);
            Py_DECREF(seq);
            return NULL;
        }
    mm_err err;
    mm_policy pol;
    mm_atomsel *as = NULL;
    mm_source *src = NULL;
    mm_tracking_result *res = NULL;
    mm_track_opts to;
    mm_track_opts_default(&to);
    to.overlap = overlap;
    int rc = make_policy(&pol, 1, select, chains, water, hydrogens, &as, &err);
    pol.probe = probe;
    Py_BEGIN_ALLOW_THREADS
    rc = rc ? rc : mm_source_open(pv, (size_t)np, top, format, &src, &err);
    if (!rc && (start != 1 || stop || step != 1))
        rc = mm_source_set_range(src, start, stop, step, &err);
    if (!rc)
        mm_source_set_unwrap(src, unwrap);
    rc = rc ? rc : mm_source_track(src, pv[0], &pol, &to, NULL, NULL, &res, &err);
    Py_END_ALLOW_THREADS
    mm_source_free(src);
    mm_atomsel_free(as);
    free(pv);
    Py_DECREF(seq);
    return tracking_out(rc, res, &err);
}

/* ------------------------------------------------------------------ morph */

typedef struct morph_args {
    Structure *a, *b;
    const char *match, *method, *rate;
    int frames, domains, timing;
    double stagger;
} morph_args;

/* The options of args into the library's option structs. */
static int morph_opts(const morph_args *m, mm_match_opts *mo, mm_morph_opts *fo, mm_err *err)
{
    mm_match_opts_default(mo);
    mm_morph_opts_default(fo);
    if (m->frames < 2)
        return mm_err_set(err, MM_EINVAL, "frames needs a number from 2, not %d", m->frames);
    fo->frames = (size_t)m->frames;
    if (m->match && (mo->mode = mm_match_mode_parse(m->match)) < 0)
        return mm_err_set(err, MM_EINVAL, "match is auto, names, sequence or shape, not '%s'",
                          m->match);
    if (m->method && (fo->method = mm_interp_method_parse(m->method)) < 0)
        return mm_err_set(err, MM_EINVAL, "method is corkscrew, residue or linear, not '%s'",
                          m->method);
    if (m->rate && (fo->rate = mm_interp_rate_parse(m->rate)) < 0)
        return mm_err_set(err, MM_EINVAL, "rate is linear, ramp or sinusoidal, not '%s'", m->rate);
    if (m->stagger >= 0) {
        if (!(m->stagger < 1))
            return mm_err_set(err, MM_EINVAL, "stagger is a number in [0, 1), not %g", m->stagger);
        fo->stagger = m->stagger;
    }
    fo->domains = m->domains;
    return MM_OK;
}

/* The report as `molmorph morph --report` writes it: mm_report_morph plus
 * the interpolation and the domains (as molmorph/cmd_morph.c adds them). */
static json_t *morph_report(const morph_args *m, const mm_match_result *res,
                            const mm_morph_result *mr, const mm_particles *p,
                            const mm_morph_opts *fo, const mm_morph_times *t)
{
    json_t *o = mm_report_morph(m->a->mol->source, m->b->mol->source, res, mr, p, NULL,
                                m->timing ? t : NULL);
    if (!o)
        return NULL;
    json_object_set_new(o, "interpolation", json_pack("{s:s,s:s,s:f}", "method",
                        mm_interp_method_name(fo->method), "rate", mm_interp_rate_name(fo->rate),
                        "stagger", fo->method == MM_INTERP_CORKSCREW ? fo->stagger : 0.0));
    if (mr->domains)
        json_object_set_new(o, "domains", mm_report_domains_json(mr->domains, p->atoms));
    return o;
}

/* Match, particles (ligands carried), morph: what `molmorph morph A B`
 * computes, without the GIL. */
static int morph_compute(const morph_args *m, const mm_match_opts *mo, const mm_morph_opts *fo,
                         mm_match_result **res, mm_particles *p, mm_morph_result **mr,
                         mm_morph_times *t, mm_err *err)
{
    mm_match_input ia = {m->a->mol, m->a->sel, m->a->sph, NULL};
    mm_match_input ib = {m->b->mol, m->b->sel, m->b->sph, NULL};
    mm_morph_input in;
    double t0 = mm_clock_now();
    int rc = mm_match(&ia, &ib, mo, res, err);
    rc = rc ? rc : mm_particles_from_atoms(&ia, &ib, *res, p, err);
    rc = rc ? rc : mm_particles_carry(&ia, &ib, *res, 1, p, err);
    double t1 = mm_clock_now();
    if (!rc) {
        mm_particles_morph_input(p, *res, 1, &in);
        rc = mm_morph_run(&in, fo, mr, err);
    }
    t->frames = mm_clock_now() - t1;
    t->total = mm_clock_now() - t0;
    return rc;
}

static void free_buffer(PyObject *cap)
{
    free(PyCapsule_GetPointer(cap, "molmorph.buffer"));
}

/* The frames as a frames×n×3 array that owns the library's buffer (taken
 * from mr). */
static PyObject *frames_array(mm_morph_result *mr, size_t n)
{
    if (need_numpy() < 0)
        return NULL;
    npy_intp dims[3] = {(npy_intp)mr->frames, (npy_intp)n, 3};
    PyObject *a = PyArray_SimpleNewFromData(3, dims, NPY_DOUBLE, mr->xyz);
    if (!a)
        return NULL;
    PyObject *cap = PyCapsule_New(mr->xyz, "molmorph.buffer", free_buffer);
    if (!cap || PyArray_SetBaseObject((PyArrayObject *)a, cap) < 0) {
        Py_XDECREF(cap);
        Py_DECREF(a);
        return NULL;
    }
    mr->xyz = NULL;
    return a;
}

static PyObject *py_morph(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"a", "b", "frames", "match", "method", "rate", "stagger", "domains",
                             "timing", NULL};
    morph_args m = {NULL, NULL, NULL, NULL, NULL, 50, 0, 1, -1};
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!O!|izzzdpp", kwlist, &StructureType, &m.a,
                                     &StructureType, &m.b, &m.frames, &m.match, &m.method,
                                     &m.rate, &m.stagger, &m.domains, &m.timing))
        return NULL;
    mm_match_opts mo;
    mm_morph_opts fo;
    mm_match_result *res = NULL;
    mm_morph_result *mr = NULL;
    mm_particles p;
    mm_morph_times t = {0, 0, 0, 0};
    mm_err err;
    memset(&p, 0, sizeof p);
    int rc = morph_opts(&m, &mo, &fo, &err);
    Py_BEGIN_ALLOW_THREADS
    rc = rc ? rc : morph_compute(&m, &mo, &fo, &res, &p, &mr, &t, &err);
    Py_END_ALLOW_THREADS
    PyObject *out = NULL;
    if (rc)
        fail(&err);
    else
        out = Py_BuildValue("NNN", json_text(morph_report(&m, res, mr, &p, &fo, &t)),
                            atom_table(p.atoms, NULL, p.n), frames_array(mr, p.n));
    mm_morph_result_free(mr);
    mm_particles_free(&p);
    mm_match_result_free(res);
    return out;
}

/* ------------------------------------------------------------------ module */

static PyObject *py_defaults(PyObject *self, PyObject *noargs)
{
    mm_policy pol;
    mm_track_opts to;
    mm_morph_opts fo;
    (void)self, (void)noargs;
    mm_policy_default(&pol);
    mm_track_opts_default(&to);
    mm_morph_opts_default(&fo);
    (void)pol;
    return Py_BuildValue("{s:d,s:d,s:n,s:s,s:s,s:d,s:s}", "probe", MM_DEFAULT_PROBE, "overlap",
                         to.overlap, "frames", (Py_ssize_t)fo.frames, "method",
                         mm_interp_method_name(fo.method), "rate", mm_interp_rate_name(fo.rate),
                         "stagger", fo.stagger, "version", mm_version());
}

static PyMethodDef methods[] = {
    {"read", (PyCFunction)(void (*)(void))py_read, METH_VARARGS | METH_KEYWORDS,
     "read(path, format=None, model=1, select=None, chains=None, keep_water=False, "
     "keep_hydrogens=False) -> Structure"},
    {"from_atoms", (PyCFunction)(void (*)(void))py_from_atoms, METH_VARARGS | METH_KEYWORDS,
     "from_atoms(xyz, names, resnames, chains, icodes, elements, segids, resseq, radii, "
     "source, select, keep_water, keep_hydrogens) -> Structure"},
    {"voids", (PyCFunction)(void (*)(void))py_voids, METH_VARARGS | METH_KEYWORDS,
     "voids(structure, probe=1.4, xyz=None, label=None) -> (betti, voids, report JSON)"},
    {"track", (PyCFunction)(void (*)(void))py_track, METH_VARARGS | METH_KEYWORDS,
     "track(structure, frames, probe=1.4, overlap=0.5, source='frames') -> report JSON"},
    {"track_stream", (PyCFunction)(void (*)(void))py_track_stream, METH_VARARGS | METH_KEYWORDS,
     "track_stream(structure, frames, probe=1.4, overlap=0.5, source='frames', nframes=0) "
     "-> report JSON; frames: any iterable, consumed one at a time"},
    {"track_source", (PyCFunction)(void (*)(void))py_track_source, METH_VARARGS | METH_KEYWORDS,
     "track_source(paths, top=None, ...) -> report JSON"},
    {"morph", (PyCFunction)(void (*)(void))py_morph, METH_VARARGS | METH_KEYWORDS,
     "morph(a, b, frames=50, match=None, method=None, rate=None, stagger=-1, domains=False, "
     "timing=True) -> (report JSON, atom table, frames×n×3 array)"},
    {"tunnels", (PyCFunction)(void (*)(void))py_tunnels, METH_VARARGS | METH_KEYWORDS,
     "tunnels(structure, probe=1.4, ring_tol=-1, label=None) -> report JSON"},
    {"persistence", (PyCFunction)(void (*)(void))py_persistence, METH_VARARGS | METH_KEYWORDS,
     "persistence(structure, probe=1.4) -> dict of arrays (dim, alpha, probe, spread, "
     "simplices, essential)"},
    {"defaults", py_defaults, METH_NOARGS, "the library's defaults"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "molmorph._core", "libmolmorph's C extension (see molmorph).", -1,
    methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__core(void)
{
    if (PyType_Ready(&StructureType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m)
        return NULL;
    Py_INCREF(&StructureType);
    if (PyModule_AddObject(m, "Structure", (PyObject *)&StructureType) < 0) {
        Py_DECREF(&StructureType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
