/* Compiled kernels of the per-tick sensor pipeline (docs/benchmarks.md, "Compiled kernels").

Each function is one stage's arithmetic in a single pass, the same numbers as the numpy code it
stands in for (sim3d/kernels.py names both, and the tests compare them bit for bit):

  interp_poses      the pulses' poses from the tick's flight-model samples (np.interp)
  pose_rays         the body-frame fan posed at each pulse (Rangefinders.rays)
  ray_segments_enu  the rays' start and end points in ENU for rayTestBatch (World.cast_rays)
  hits_from_results rayTestBatch's tuples to distances and kinds (World.cast_rays)
  returns           the return rule, noise, clipping and quantisation (Rangefinders.measure)

Why it matters: the numpy code is 10-30 calls a stage on arrays of 2-100 numbers, each call
about a microsecond whatever its size. Floating point is kept exactly: no contraction of a * b
+ c into one rounding (setup.py compiles with -ffp-contract=off), and where numpy's
matrix product fuses (OpenBLAS's kernels), the same fused multiply-adds in the same order,
written out with fma(), so the result is the same on a machine whose CPU has no FMA unit.

Arrays arrive through the buffer protocol (C-contiguous, the format checked), so the module
needs no numpy headers to build; outputs are written into arrays the caller allocated.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* -- buffers ----------------------------------------------------------------------------------- */

/* Get a C-contiguous buffer of `fmt` items (one of "d", "q", "b", "?") with at least `n` items. */
static int
get_buf(PyObject *obj, Py_buffer *view, char fmt, Py_ssize_t n, int writable, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s: expected a C-contiguous%s array", name,
                     writable ? " writable" : "");
        return -1;
    }
    const char *f = view->format;
    if (f[0] == '<' || f[0] == '=' || f[0] == '@') {
        f++;
    }
    char got = f[0];
    if (got == 'l' && view->itemsize == 8) {
        got = 'q';  /* int64 may be reported as a C long */
    }
    if (got != fmt || f[1] != '\0') {
        PyErr_Format(PyExc_TypeError, "%s: expected item format '%c', got '%s'", name, fmt,
                     view->format);
        PyBuffer_Release(view);
        return -1;
    }
    Py_ssize_t items = view->len / view->itemsize;
    if (items < n) {
        PyErr_Format(PyExc_ValueError, "%s: expected at least %zd items, got %zd", name, n, items);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static Py_ssize_t
buf_items(const Py_buffer *view)
{
    return view->len / view->itemsize;
}

#define RELEASE(...)                                                                           \
    do {                                                                                       \
        Py_buffer *bufs_[] = {__VA_ARGS__};                                                    \
        for (size_t i_ = 0; i_ < sizeof(bufs_) / sizeof(bufs_[0]); i_++) {                     \
            if (bufs_[i_]->obj != NULL) {                                                      \
                PyBuffer_Release(bufs_[i_]);                                                   \
            }                                                                                  \
        }                                                                                      \
    } while (0)

static int
check_nargs(Py_ssize_t nargs, Py_ssize_t expected, const char *name)
{
    if (nargs != expected) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)", name, expected,
                     nargs);
        return -1;
    }
    return 0;
}

/* -- interp_poses ------------------------------------------------------------------------------ */

/* np.interp(x, xp, fp) at one x, xp strictly increasing (numpy's compiled_base.c: the slope form,
   and its fallback where that form gives NaN). */
static double
interp_one(double x, const double *xp, const double *fp, Py_ssize_t stride, Py_ssize_t m,
           Py_ssize_t guess)
{
#define XP(i) xp[(i) * stride]
    if (x > XP(m - 1)) {
        return fp[(m - 1) * stride];
    }
    if (x < XP(0)) {
        return fp[0];
    }
    /* The interval with XP(j) <= x < XP(j + 1), searched up from the previous pulse's. */
    Py_ssize_t j = (guess > 0 && guess < m && XP(guess) <= x) ? guess : 0;
    while (j + 1 < m && XP(j + 1) <= x) {
        j++;
    }
    if (j == m - 1 || XP(j) == x) {
        return fp[j * stride];
    }
    double y0 = fp[j * stride], y1 = fp[(j + 1) * stride];
    double slope = (y1 - y0) / (XP(j + 1) - XP(j));
    double r = slope * (x - XP(j)) + y0;
#undef XP
    if (isnan(r)) {
        r = slope * (x - xp[(j + 1) * stride]) + y1;
        if (isnan(r) && y0 == y1) {
            r = y0;
        }
    }
    return r;
}

/* interp_poses(x (K,), poses (M, 7), out (K, 6)): columns 1-6 of `poses` (north, east, down,
   roll, pitch, yaw) interpolated at x against column 0 (time). */
static PyObject *
interp_poses(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer x = {0}, poses = {0}, out = {0};
    if (check_nargs(nargs, 3, "interp_poses") < 0 || get_buf(args[0], &x, 'd', 0, 0, "x") < 0) {
        return NULL;
    }
    Py_ssize_t k = buf_items(&x);
    if (get_buf(args[1], &poses, 'd', 7, 0, "poses") < 0 ||
        get_buf(args[2], &out, 'd', 6 * k, 1, "out") < 0) {
        RELEASE(&x, &poses, &out);
        return NULL;
    }
    Py_ssize_t m = buf_items(&poses) / 7;
    const double *px = x.buf, *pp = poses.buf;
    double *po = out.buf;
    Py_ssize_t guess = 0;
    for (Py_ssize_t i = 0; i < k; i++) {
        while (guess + 1 < m && pp[7 * (guess + 1)] <= px[i]) {
            guess++;
        }
        for (int c = 0; c < 6; c++) {
            po[6 * i + c] = interp_one(px[i], pp, pp + 1 + c, 7, m, guess);
        }
    }
    RELEASE(&x, &poses, &out);
    Py_RETURN_NONE;
}

/* -- pose_rays --------------------------------------------------------------------------------- */

/* numpy's stacked matrix product, as OpenBLAS's dgemm kernel fuses it: fma(a2, b2, fma(a1, b1,
   a0 * b0)). */
static inline double
dot3_fused(double a0, double a1, double a2, double b0, double b1, double b2)
{
    return fma(a2, b2, fma(a1, b1, a0 * b0));
}

/* pose_rays(pose (K, 6), pan (K,) or None, fan (F, 3), mount (3,), origins (K*F, 3),
   directions (K*F, 3)): `sim3d.frames.body_to_ned_matrix` at each pulse's roll, pitch and yaw
   (R = Rz Ry Rx), turned about body z by the pan angle if given, applied to every body-frame
   ray of the fan; every ray of a pulse starts at the mount, R @ mount + position. */
static PyObject *
pose_rays(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer pose = {0}, pan = {0}, fan = {0}, mount = {0}, origins = {0}, dirs = {0};
    if (check_nargs(nargs, 6, "pose_rays") < 0 ||
        get_buf(args[0], &pose, 'd', 0, 0, "pose") < 0) {
        return NULL;
    }
    Py_ssize_t k = buf_items(&pose) / 6;
    int has_pan = args[1] != Py_None;
    if ((has_pan && get_buf(args[1], &pan, 'd', k, 0, "pan") < 0) ||
        get_buf(args[2], &fan, 'd', 3, 0, "fan") < 0) {
        RELEASE(&pose, &pan, &fan);
        return NULL;
    }
    Py_ssize_t f = buf_items(&fan) / 3;
    if (get_buf(args[3], &mount, 'd', 3, 0, "mount") < 0 ||
        get_buf(args[4], &origins, 'd', 3 * k * f, 1, "origins") < 0 ||
        get_buf(args[5], &dirs, 'd', 3 * k * f, 1, "directions") < 0) {
        RELEASE(&pose, &pan, &fan, &mount, &origins, &dirs);
        return NULL;
    }
    const double *pp = pose.buf, *pf = fan.buf, *pm = mount.buf;
    const double *pa = has_pan ? pan.buf : NULL;
    double *po = origins.buf, *pd = dirs.buf;
    for (Py_ssize_t i = 0; i < k; i++) {
        const double *q = pp + 6 * i;
        double cr = cos(q[3]), sr = sin(q[3]), cp = cos(q[4]), sp = sin(q[4]);
        double cy = cos(q[5]), sy = sin(q[5]);
        /* The expressions of frames._body_to_ned_scalar, evaluated left to right. */
        double r[3][3] = {
            {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
            {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
            {-sp, cp * sr, cp * cr},
        };
        /* The mount: numpy's (3, 3) @ (3,) goes through OpenBLAS's dgemv kernel, which sums the
           middle term first: fma(a2, m2, fma(a0, m0, a1 * m1)). */
        double mount_ned[3];
        for (int row = 0; row < 3; row++) {
            mount_ned[row] = fma(r[row][2], pm[2], fma(r[row][0], pm[0], r[row][1] * pm[1])) + q[row];
        }
        double b[3][3];
        if (pa != NULL) {
            /* beam_fan.pan_matrices: [[c, -s, 0], [s, c, 0], [0, 0, 1]], then R @ P. */
            double c = cos(pa[i]), s = sin(pa[i]);
            double p[3][3] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};
            for (int row = 0; row < 3; row++) {
                for (int col = 0; col < 3; col++) {
                    b[row][col] = dot3_fused(r[row][0], r[row][1], r[row][2], p[0][col], p[1][col],
                                             p[2][col]);
                }
            }
        } else {
            memcpy(b, r, sizeof(b));
        }
        for (Py_ssize_t j = 0; j < f; j++) {
            const double *v = pf + 3 * j;
            double *o = po + 3 * (i * f + j), *d = pd + 3 * (i * f + j);
            for (int row = 0; row < 3; row++) {
                d[row] = dot3_fused(b[row][0], b[row][1], b[row][2], v[0], v[1], v[2]);
                o[row] = mount_ned[row];
            }
        }
    }
    RELEASE(&pose, &pan, &fan, &mount, &origins, &dirs);
    Py_RETURN_NONE;
}

/* -- ray_segments_enu -------------------------------------------------------------------------- */

/* ray_segments_enu(origins (N, 3) NED, directions (N, 3) NED, max_range_m, start (N, 3),
   end (N, 3)): each ray's start and its end max_range_m along it, in ENU (swap north and east,
   negate down). False, with nothing written, when a direction is not a unit vector (|d|^2
   further than 2e-6 from 1). */
static PyObject *
ray_segments_enu(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer o = {0}, d = {0}, start = {0}, end = {0};
    if (check_nargs(nargs, 5, "ray_segments_enu") < 0 ||
        get_buf(args[0], &o, 'd', 0, 0, "origins") < 0) {
        return NULL;
    }
    Py_ssize_t n = buf_items(&o) / 3;
    double range = PyFloat_AsDouble(args[2]);
    if ((range == -1.0 && PyErr_Occurred()) ||
        get_buf(args[1], &d, 'd', 3 * n, 0, "directions") < 0 ||
        get_buf(args[3], &start, 'd', 3 * n, 1, "start") < 0 ||
        get_buf(args[4], &end, 'd', 3 * n, 1, "end") < 0) {
        RELEASE(&o, &d, &start, &end);
        return NULL;
    }
    const double *po = o.buf, *pd = d.buf;
    double *ps = start.buf, *pe = end.buf;
    for (Py_ssize_t i = 0; i < n; i++) {
        const double *v = pd + 3 * i;
        if (fabs(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - 1.0) > 2e-6) {
            RELEASE(&o, &d, &start, &end);
            Py_RETURN_FALSE;
        }
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        const double *p = po + 3 * i, *v = pd + 3 * i;
        double *s = ps + 3 * i, *e = pe + 3 * i;
        s[0] = p[1];
        s[1] = p[0];
        s[2] = -p[2];
        e[0] = p[1] + v[1] * range;
        e[1] = p[0] + v[0] * range;
        e[2] = -(p[2] + v[2] * range);
    }
    RELEASE(&o, &d, &start, &end);
    Py_RETURN_TRUE;
}

/* -- hits_from_results ------------------------------------------------------------------------- */

/* hits_from_results(results, max_range_m, kind_of_body int8 (B + 1,), distance (N,),
   kind int8 (N,)): pybullet.rayTestBatch's tuples (body id, link, hit fraction, position,
   normal) to the distance along each ray (NaN on a miss) and the kind of body hit
   (kind_of_body[body + 1]: slot 0 is no body). */
static PyObject *
hits_from_results(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer lut = {0}, dist = {0}, kind = {0};
    if (check_nargs(nargs, 5, "hits_from_results") < 0) {
        return NULL;
    }
    PyObject *seq = PySequence_Fast(args[0], "hits_from_results: expected a sequence of hits");
    if (seq == NULL) {
        return NULL;
    }
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    double range = PyFloat_AsDouble(args[1]);
    if ((range == -1.0 && PyErr_Occurred()) || get_buf(args[2], &lut, 'b', 1, 0, "kind_of_body") < 0 ||
        get_buf(args[3], &dist, 'd', n, 1, "distance") < 0 ||
        get_buf(args[4], &kind, 'b', n, 1, "kind") < 0) {
        RELEASE(&lut, &dist, &kind);
        Py_DECREF(seq);
        return NULL;
    }
    Py_ssize_t n_lut = buf_items(&lut);
    const signed char *pl = lut.buf;
    double *pd = dist.buf;
    signed char *pk = kind.buf;
    PyObject **items = PySequence_Fast_ITEMS(seq);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *hit = items[i];
        if (!PyTuple_Check(hit) || PyTuple_GET_SIZE(hit) < 3) {
            PyErr_SetString(PyExc_TypeError, "hits_from_results: expected rayTestBatch's tuples");
            goto fail;
        }
        long body = PyLong_AsLong(PyTuple_GET_ITEM(hit, 0));
        double fraction = PyFloat_AsDouble(PyTuple_GET_ITEM(hit, 2));
        if (PyErr_Occurred()) {
            goto fail;
        }
        if (body + 1 < 0 || body + 1 >= n_lut) {
            PyErr_Format(PyExc_ValueError, "hits_from_results: body id %ld not in the world", body);
            goto fail;
        }
        pd[i] = body >= 0 ? fraction * range : NAN;
        pk[i] = pl[body + 1];
    }
    RELEASE(&lut, &dist, &kind);
    Py_DECREF(seq);
    Py_RETURN_NONE;
fail:
    RELEASE(&lut, &dist, &kind);
    Py_DECREF(seq);
    return NULL;
}

/* -- returns ----------------------------------------------------------------------------------- */

/* returns(distance (n*R,), kind int8 (n*R,), inside bool (n*R,), R, noise (n,), dropped bool
   (n,), (min_range_m, max_range_m, noise_std_m, 1 / resolution_m, resolution_m, none_kind),
   reading (n,), truth_range (n,), truth_kind int8 (n,), return_kind int8 (n,)):
   Rangefinders.measure's return rule with one return ray (min_return_rays = 1) for n rows of R
   rays (ray 0 the axis). A ray's hit is usable within [min, max] and not started inside; the
   row's return is its nearest usable hit (the first of equals); the reading is the return plus
   noise * std, clipped to [min, max], rounded half to even to the resolution; NaN, with kind
   none, where there is no return or the pulse was dropped. */
static PyObject *
returns(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer dist = {0}, kind = {0}, inside = {0}, noise = {0}, dropped = {0};
    Py_buffer reading = {0}, truth = {0}, truth_kind = {0}, ret_kind = {0};
    double lo, hi, std, inv_res, res;
    int none_kind;
    if (check_nargs(nargs, 11, "returns") < 0) {
        return NULL;
    }
    Py_ssize_t r = PyLong_AsSsize_t(args[3]);
    if (r < 1) {
        if (!PyErr_Occurred()) {
            PyErr_SetString(PyExc_ValueError, "returns: expected R >= 1");
        }
        return NULL;
    }
    if (!PyArg_ParseTuple(args[6], "dddddi", &lo, &hi, &std, &inv_res, &res, &none_kind) ||
        get_buf(args[4], &noise, 'd', 0, 0, "noise") < 0) {
        return NULL;
    }
    Py_ssize_t n = buf_items(&noise);
    if (get_buf(args[0], &dist, 'd', n * r, 0, "distance") < 0 ||
        get_buf(args[1], &kind, 'b', n * r, 0, "kind") < 0 ||
        get_buf(args[2], &inside, '?', n * r, 0, "inside") < 0 ||
        get_buf(args[5], &dropped, '?', n, 0, "dropped") < 0 ||
        get_buf(args[7], &reading, 'd', n, 1, "reading") < 0 ||
        get_buf(args[8], &truth, 'd', n, 1, "truth_range") < 0 ||
        get_buf(args[9], &truth_kind, 'b', n, 1, "truth_kind") < 0 ||
        get_buf(args[10], &ret_kind, 'b', n, 1, "return_kind") < 0) {
        RELEASE(&dist, &kind, &inside, &noise, &dropped, &reading, &truth, &truth_kind, &ret_kind);
        return NULL;
    }
    const double *pd = dist.buf, *pn = noise.buf;
    const signed char *pk = kind.buf;
    const unsigned char *pi = inside.buf, *pdrop = dropped.buf;
    double *pr = reading.buf, *pt = truth.buf;
    signed char *ptk = truth_kind.buf, *prk = ret_kind.buf;
    for (Py_ssize_t row = 0; row < n; row++) {
        const double *d = pd + row * r;
        const unsigned char *in = pi + row * r;
        pt[row] = d[0];
        ptk[row] = (isnan(d[0]) && !in[0]) ? (signed char)none_kind : pk[row * r];
        double best = INFINITY;
        Py_ssize_t best_ray = 0;
        for (Py_ssize_t j = 0; j < r; j++) {
            double v = (d[j] >= lo && d[j] <= hi && !in[j]) ? d[j] : INFINITY;
            if (v < best) {
                best = v;
                best_ray = j;
            }
        }
        int valid = best <= hi && !pdrop[row];
        double x = pn[row] * std;
        x += best;
        x = x < lo ? lo : x;  /* np.maximum / np.minimum: no NaN can occur here */
        x = x > hi ? hi : x;
        x *= inv_res;
        x = rint(x);
        x *= res;
        pr[row] = valid ? x : NAN;
        prk[row] = valid ? pk[row * r + best_ray] : (signed char)none_kind;
    }
    RELEASE(&dist, &kind, &inside, &noise, &dropped, &reading, &truth, &truth_kind, &ret_kind);
    Py_RETURN_NONE;
}

/* -- module ------------------------------------------------------------------------------------ */

static PyMethodDef methods[] = {
    {"interp_poses", (PyCFunction)(void (*)(void))interp_poses, METH_FASTCALL,
     "interp_poses(x, poses, out): np.interp of the poses' six columns at x."},
    {"pose_rays", (PyCFunction)(void (*)(void))pose_rays, METH_FASTCALL,
     "pose_rays(pose, pan, fan, mount, origins, directions): the fan posed at each pulse."},
    {"ray_segments_enu", (PyCFunction)(void (*)(void))ray_segments_enu, METH_FASTCALL,
     "ray_segments_enu(origins, directions, max_range_m, start, end): ENU segments; False if a "
     "direction is not unit."},
    {"hits_from_results", (PyCFunction)(void (*)(void))hits_from_results, METH_FASTCALL,
     "hits_from_results(results, max_range_m, kind_of_body, distance, kind)."},
    {"returns", (PyCFunction)(void (*)(void))returns, METH_FASTCALL,
     "returns(distance, kind, inside, R, noise, dropped, figures, reading, truth_range, "
     "truth_kind, return_kind): the return rule with one return ray."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_kernels",
    "Compiled kernels of the per-tick sensor pipeline (see sim3d/kernels.py).", -1, methods,
};

PyMODINIT_FUNC
PyInit__kernels(void)
{
    return PyModule_Create(&module);
}
