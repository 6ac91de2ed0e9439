/* core/align.c — Horn's quaternion fit, rotation utilities, robust fit.
 *
 * Trimmed ICP lives at the end of this file; it reuses the plain fit on the
 * kept pairs.  The 4×4 eigenproblem is solved by cyclic Jacobi rotations,
 * which are unconditionally convergent and accurate for symmetric matrices,
 * and whose result is deterministic (no random starts, no library calls).
 */
#include "core/align.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

static const double PI = 3.14159265358979323846;

void mm_xform_identity(mm_xform *xf)
{
    memset(xf, 0, sizeof *xf);
    xf->R[0] = xf->R[4] = xf->R[8] = 1.0;
    xf->scale = 1.0;
}

static void mat_vec(const double R[9], const double p[3], double out[3])
{
    double x = p[0], y = p[1], z = p[2];
    out[0] = R[0] * x + R[1] * y + R[2] * z;
    out[1] = R[3] * x + R[4] * y + R[5] * z;
    out[2] = R[6] * x + R[7] * y + R[8] * z;
}

/* out = A B (3×3); out may alias A or B. */
static void mat_mul(const double A[9], const double B[9], double out[9])
{
    double m[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] +
                           A[3 * i + 2] * B[6 + j];
    memcpy(out, m, sizeof m);
}

void mm_xform_apply(const mm_xform *xf, const double p[3], double out[3])
{
    double r[3];
    mat_vec(xf->R, p, r);
    for (int k = 0; k < 3; k++)
        out[k] = xf->scale * r[k] + xf->t[k];
}

void mm_xform_apply_n(const mm_xform *xf, size_t n, const double *in,
                      double *out)
{
    for (size_t i = 0; i < n; i++)
        mm_xform_apply(xf, in + 3 * i, out + 3 * i);
}

void mm_xform_compose(const mm_xform *second, const mm_xform *first,
                      mm_xform *out)
{
    mm_xform r;
    mat_mul(second->R, first->R, r.R);
    r.scale = second->scale * first->scale;
    mm_xform_apply(second, first->t, r.t);
    *out = r;
}

double mm_align_rmsd(size_t n, const double *a, const double *b,
                     const double *w, const mm_xform *xf)
{
    double sum = 0.0, wsum = 0.0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0, p[3];
        if (wi <= 0.0)
            continue;
        mm_xform_apply(xf, a + 3 * i, p);
        double dx = p[0] - b[3 * i], dy = p[1] - b[3 * i + 1],
               dz = p[2] - b[3 * i + 2];
        sum += wi * (dx * dx + dy * dy + dz * dz);
        wsum += wi;
    }
    return wsum > 0.0 ? sqrt(sum / wsum) : 0.0;
}

/* ---- rotations and quaternions ---- */

void mm_align_quat_to_rotation(const double q[4], double R[9])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 0.0)) {
        mm_xform id;
        mm_xform_identity(&id);
        memcpy(R, id.R, sizeof id.R);
        return;
    }
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

void mm_align_rotation_to_quat(const double R[9], double q[4])
{
    double tr = R[0] + R[4] + R[8], s;
    if (tr > 0.0) {
        s = 2.0 * sqrt(1.0 + tr);
        q[0] = s / 4; q[1] = (R[7] - R[5]) / s;
        q[2] = (R[2] - R[6]) / s; q[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        s = 2.0 * sqrt(fmax(1e-300, 1.0 + R[0] - R[4] - R[8]));
        q[0] = (R[7] - R[5]) / s; q[1] = s / 4;
        q[2] = (R[1] + R[3]) / s; q[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        s = 2.0 * sqrt(fmax(1e-300, 1.0 + R[4] - R[0] - R[8]));
        q[0] = (R[2] - R[6]) / s; q[1] = (R[1] + R[3]) / s;
        q[2] = s / 4; q[3] = (R[5] + R[7]) / s;
    } else {
        s = 2.0 * sqrt(fmax(1e-300, 1.0 + R[8] - R[0] - R[4]));
        q[0] = (R[3] - R[1]) / s; q[1] = (R[2] + R[6]) / s;
        q[2] = (R[5] + R[7]) / s; q[3] = s / 4;
    }
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double sg = q[0] < 0.0 ? -1.0 : 1.0;
    for (int k = 0; k < 4; k++)
        q[k] = sg * q[k] / n;
}

void mm_align_rotation_lerp(const double R[9], double t, double out[9])
{
    double q[4], r[4];
    mm_align_rotation_to_quat(R, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double half = atan2(vn, q[0]);  /* half the rotation angle, [0, π/2] */
    if (vn < 1e-300) {
        mm_align_quat_to_rotation(q, out);
        return;
    }
    r[0] = cos(t * half);
    double sn = sin(t * half) / vn;
    for (int k = 1; k < 4; k++)
        r[k] = q[k] * sn;
    mm_align_quat_to_rotation(r, out);
}

double mm_align_rotation_angle(const double R1[9], const double R2[9])
{
    double T[9], D[9], q[4];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * i + j] = R1[3 * j + i];
    mat_mul(T, R2, D);
    mm_align_rotation_to_quat(D, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    return 2.0 * atan2(vn, fabs(q[0])) * 180.0 / PI;
}

void mm_align_xform_lerp(const mm_xform *xf, const double pivot[3], double t,
                         mm_xform *out)
{
    mm_xform r;
    double end[3], rp[3];
    mm_align_rotation_lerp(xf->R, t, r.R);
    r.scale = 1.0 + t * (xf->scale - 1.0);
    mm_xform_apply(xf, pivot, end);
    mat_vec(r.R, pivot, rp);
    for (int k = 0; k < 3; k++)
        r.t[k] = pivot[k] + t * (end[k] - pivot[k]) - r.scale * rp[k];
    *out = r;
}

/* ---- the 4×4 symmetric eigenproblem ---- */

static void jacobi_rotate(double A[4][4], double V[4][4], int p, int q)
{
    double theta = (A[q][q] - A[p][p]) / (2.0 * A[p][q]);
    double t = 1.0 / (fabs(theta) + sqrt(theta * theta + 1.0));
    if (theta < 0.0)
        t = -t;
    double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
    for (int k = 0; k < 4; k++) {
        double akp = A[k][p], akq = A[k][q];
        A[k][p] = c * akp - s * akq;
        A[k][q] = s * akp + c * akq;
    }
    for (int k = 0; k < 4; k++) {
        double apk = A[p][k], aqk = A[q][k];
        A[p][k] = c * apk - s * aqk;
        A[q][k] = s * apk + c * aqk;
    }
    A[p][q] = A[q][p] = 0.0;
    for (int k = 0; k < 4; k++) {
        double vkp = V[k][p], vkq = V[k][q];
        V[k][p] = c * vkp - s * vkq;
        V[k][q] = s * vkp + c * vkq;
    }
}

/* Eigenvalues d[] and eigenvectors (columns of V) of symmetric A, which is
 * destroyed. */
static void jacobi4(double A[4][4], double d[4], double V[4][4])
{
    double total = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            V[i][j] = i == j;
            total += A[i][j] * A[i][j];
        }
    for (int sweep = 0; sweep < 100; sweep++) {
        double off = 0.0;
        for (int p = 0; p < 4; p++)
            for (int q = p + 1; q < 4; q++)
                off += A[p][q] * A[p][q];
        if (off <= 1e-34 * total || off == 0.0)
            break;
        for (int p = 0; p < 4; p++)
            for (int q = p + 1; q < 4; q++)
                if (A[p][q] != 0.0)
                    jacobi_rotate(A, V, p, q);
    }
    for (int i = 0; i < 4; i++)
        d[i] = A[i][i];
}

/* The optimal quaternion from Horn's matrix N: within the eigenspace of the
 * largest eigenvalue (numerically: within a relative 1e-9 of it), the unit
 * vector nearest to the identity quaternion, i.e. the smallest rotation
 * among the equally good ones.  Non-degenerate cases reduce to the top
 * eigenvector. */
static void best_quaternion(double N[4][4], double q[4])
{
    double d[4], V[4][4];
    jacobi4(N, d, V);
    int top = 0;
    double norm = 0.0;
    for (int i = 0; i < 4; i++) {
        if (d[i] > d[top])
            top = i;
        if (fabs(d[i]) > norm)
            norm = fabs(d[i]);
    }
    double tol = 1e-9 * norm, p[4] = {0, 0, 0, 0};
    for (int i = 0; i < 4; i++) {
        if (d[i] < d[top] - tol)
            continue;
        for (int k = 0; k < 4; k++)
            p[k] += V[0][i] * V[k][i];  /* projection of (1,0,0,0) */
    }
    double pn = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    for (int k = 0; k < 4; k++)
        q[k] = pn > 1e-12 ? p[k] / pn : V[k][top];
}

/* ---- the weighted fit ---- */

static int check_inputs(size_t n, const double *a, const double *b,
                        const double *w, double *wsum, mm_err *err)
{
    if (n == 0)
        return mm_err_set(err, MM_EEMPTY, "align: no point pairs");
    if (!a || !b)
        return mm_err_set(err, MM_EINVAL, "align: NULL point array");
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0;
        if (!isfinite(wi) || wi < 0.0)
            return mm_err_set(err, MM_EINVAL,
                              "align: weight %zu is negative or not finite", i);
        for (int k = 0; k < 3; k++)
            if (!isfinite(a[3 * i + k]) || !isfinite(b[3 * i + k]))
                return mm_err_set(err, MM_EINVAL,
                                  "align: pair %zu has a non-finite coordinate",
                                  i);
        s += wi;
    }
    if (!(s > 0.0))
        return mm_err_set(err, MM_EINVAL, "align: all weights are zero");
    *wsum = s;
    return MM_OK;
}

static void centroid(size_t n, const double *p, const double *w, double wsum,
                     double c[3])
{
    c[0] = c[1] = c[2] = 0.0;
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0;
        for (int k = 0; k < 3; k++)
            c[k] += wi * p[3 * i + k];
    }
    for (int k = 0; k < 3; k++)
        c[k] /= wsum;
}

/* Cross-covariance S[x][y] = Σ w (a-ca)_x (b-cb)_y and Σ w |a-ca|². */
static double covariance(size_t n, const double *a, const double *b,
                         const double *w, const double ca[3],
                         const double cb[3], double S[3][3])
{
    double sa = 0.0;
    memset(S, 0, 9 * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0, x[3], y[3];
        if (wi == 0.0)
            continue;
        for (int k = 0; k < 3; k++) {
            x[k] = a[3 * i + k] - ca[k];
            y[k] = b[3 * i + k] - cb[k];
        }
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                S[r][c] += wi * x[r] * y[c];
        sa += wi * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    }
    return sa;
}

static void horn_matrix(double S[3][3], double N[4][4])
{
    double xx = S[0][0], xy = S[0][1], xz = S[0][2], yx = S[1][0],
           yy = S[1][1], yz = S[1][2], zx = S[2][0], zy = S[2][1],
           zz = S[2][2];
    double m[4][4] = {
        {xx + yy + zz, yz - zy, zx - xz, xy - yx},
        {yz - zy, xx - yy - zz, xy + yx, zx + xz},
        {zx - xz, xy + yx, -xx + yy - zz, yz + zy},
        {xy - yx, zx + xz, yz + zy, -xx - yy + zz},
    };
    memcpy(N, m, sizeof m);
}

/* The fit proper, on validated input with total weight wsum. */
static void fit_core(size_t n, const double *a, const double *b,
                     const double *w, double wsum, unsigned flags,
                     mm_xform *xf)
{
    double ca[3], cb[3], S[3][3], N[4][4], q[4];
    centroid(n, a, w, wsum, ca);
    centroid(n, b, w, wsum, cb);
    double sa = covariance(n, a, b, w, ca, cb, S);
    horn_matrix(S, N);
    best_quaternion(N, q);
    mm_align_quat_to_rotation(q, xf->R);
    xf->scale = 1.0;
    if ((flags & MM_ALIGN_SCALE) && sa > 0.0) {
        /* Optimal scale: Σ w (b-cb)·R(a-ca) / Σ w |a-ca|² = tr(R S)/sa. */
        double tr = 0.0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                tr += xf->R[3 * r + c] * S[c][r];
        xf->scale = tr / sa;
    }
    double rc[3];
    mat_vec(xf->R, ca, rc);
    for (int k = 0; k < 3; k++)
        xf->t[k] = cb[k] - xf->scale * rc[k];
}

int mm_align_fit(size_t n, const double *a, const double *b, const double *w,
                 unsigned flags, mm_align_result *out, mm_err *err)
{
    double wsum;
    if (!out)
        return mm_err_set(err, MM_EINVAL, "align: NULL result");
    int rc = check_inputs(n, a, b, w, &wsum, err);
    if (rc != MM_OK)
        return rc;
    mm_align_result r;
    mm_xform id;
    mm_xform_identity(&id);
    fit_core(n, a, b, w, wsum, flags, &r.xf);
    r.rmsd_before = mm_align_rmsd(n, a, b, w, &id);
    r.rmsd_after = mm_align_rmsd(n, a, b, w, &r.xf);
    r.weight = wsum;
    *out = r;
    return MM_OK;
}

/* ---- robust paired fit ---- */

void mm_robust_opts_default(mm_robust_opts *o)
{
    o->cutoff = 2.0;
    o->k_median = 0.0;
    o->drop_fraction = 0.1;
    o->min_fraction = 0.1;
    o->max_iter = 100;
    o->flags = 0;
}

typedef struct rank_item {
    double key;
    size_t id;
} rank_item;

/* Ascending key, ties by ascending index. */
static int rank_cmp(const void *x, const void *y)
{
    const rank_item *a = x, *b = y;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return a->id < b->id ? -1 : (a->id > b->id);
}

typedef struct robust_work {
    size_t n;
    const double *a, *b, *w;
    unsigned flags;
    unsigned char *in;
    double *wm, *res;
    rank_item *rank;
    mm_xform xf;
    int fits;
} robust_work;

static size_t count_in(const robust_work *r)
{
    size_t c = 0;
    for (size_t i = 0; i < r->n; i++)
        c += r->in[i];
    return c;
}

/* Fits on the current inliers and recomputes every residual. */
static void robust_refit(robust_work *r)
{
    double wsum = 0.0;
    for (size_t i = 0; i < r->n; i++) {
        r->wm[i] = r->in[i] ? (r->w ? r->w[i] : 1.0) : 0.0;
        wsum += r->wm[i];
    }
    fit_core(r->n, r->a, r->b, r->wm, wsum, r->flags, &r->xf);
    r->fits++;
    for (size_t i = 0; i < r->n; i++) {
        double p[3];
        mm_xform_apply(&r->xf, r->a + 3 * i, p);
        double dx = p[0] - r->b[3 * i], dy = p[1] - r->b[3 * i + 1],
               dz = p[2] - r->b[3 * i + 2];
        r->res[i] = sqrt(dx * dx + dy * dy + dz * dz);
    }
}

/* The inlier threshold under the current fit: the cutoff and/or k times the
 * median residual of the current inliers, whichever is smaller. */
static double robust_threshold(robust_work *r, const mm_robust_opts *o)
{
    double thr = o->cutoff > 0.0 ? o->cutoff : INFINITY;
    if (o->k_median > 0.0) {
        size_t m = 0;
        for (size_t i = 0; i < r->n; i++)
            if (r->in[i])
                r->rank[m++] = (rank_item){r->res[i], i};
        qsort(r->rank, m, sizeof *r->rank, rank_cmp);
        double med = m == 0 ? 0.0
                     : (m % 2) ? r->rank[m / 2].key
                               : 0.5 * (r->rank[m / 2 - 1].key +
                                        r->rank[m / 2].key);
        thr = fmin(thr, o->k_median * med);
    }
    return thr;
}

/* Trimming: drop the worst inliers above the threshold a share at a time.
 * Returns 1 when every inlier ended within the threshold. */
static int robust_trim(robust_work *r, const mm_robust_opts *o,
                       size_t min_keep)
{
    for (;;) {
        robust_refit(r);
        double thr = robust_threshold(r, o);
        size_t nin = count_in(r), above = 0;
        for (size_t i = 0; i < r->n; i++)
            if (r->in[i] && r->res[i] > thr)
                r->rank[above++] = (rank_item){-r->res[i], i};
        if (above == 0)
            return 1;
        if (nin <= min_keep)
            return 0;
        size_t drop = (size_t)floor(o->drop_fraction * (double)nin);
        if (drop < 1)
            drop = 1;
        if (drop > above)
            drop = above;
        if (drop > nin - min_keep)
            drop = nin - min_keep;
        qsort(r->rank, above, sizeof *r->rank, rank_cmp);
        for (size_t k = 0; k < drop; k++)
            r->in[r->rank[k].id] = 0;
    }
}

/* Growing: re-admit every pair within the threshold until stable.  Returns
 * 1 when the set became stable within max_iter fits. */
static int robust_grow(robust_work *r, const mm_robust_opts *o,
                       size_t min_keep, unsigned char *next)
{
    for (int it = 0; it < o->max_iter; it++) {
        double thr = robust_threshold(r, o);
        size_t c = 0;
        int same = 1;
        for (size_t i = 0; i < r->n; i++) {
            int wi_pos = (r->w ? r->w[i] : 1.0) > 0.0;
            next[i] = (unsigned char)(wi_pos && r->res[i] <= thr);
            c += next[i];
            same &= next[i] == r->in[i];
        }
        if (same)
            return 1;
        if (c < min_keep)
            return 0;
        memcpy(r->in, next, r->n);
        robust_refit(r);
    }
    return 0;
}

static int robust_check_opts(const mm_robust_opts *o, mm_err *err)
{
    if (!(o->cutoff > 0.0) && !(o->k_median > 0.0))
        return mm_err_set(err, MM_EINVAL,
                          "align: robust fit needs a cutoff or k_median > 0");
    if (!(o->drop_fraction > 0.0 && o->drop_fraction <= 1.0) ||
        !(o->min_fraction >= 0.0 && o->min_fraction <= 1.0) ||
        o->max_iter < 0)
        return mm_err_set(err, MM_EINVAL,
                          "align: robust fit options out of range");
    return MM_OK;
}

int mm_align_robust(size_t n, const double *a, const double *b,
                    const double *w, const mm_robust_opts *opts,
                    mm_robust_result *out, unsigned char *inlier, mm_err *err)
{
    mm_robust_opts o;
    double wsum;
    if (opts) o = *opts; else mm_robust_opts_default(&o);
    if (!out)
        return mm_err_set(err, MM_EINVAL, "align: NULL result");
    int rc = check_inputs(n, a, b, w, &wsum, err);
    if (rc == MM_OK)
        rc = robust_check_opts(&o, err);
    if (rc != MM_OK)
        return rc;
    robust_work r = {.n = n, .a = a, .b = b, .w = w, .flags = o.flags};
    r.in = mm_alloc_array(n, 1);
    unsigned char *next = mm_alloc_array(n, 1);
    r.wm = mm_alloc_array(n, sizeof *r.wm);
    r.res = mm_alloc_array(n, sizeof *r.res);
    r.rank = mm_alloc_array(n, sizeof *r.rank);
    if (!r.in || !next || !r.wm || !r.res || !r.rank) {
        rc = mm_err_set(err, MM_ENOMEM, "align: out of memory");
        goto fail;
    }
    size_t npos = 0;
    for (size_t i = 0; i < n; i++) {
        r.in[i] = (unsigned char)((w ? w[i] : 1.0) > 0.0);
        npos += r.in[i];
    }
    size_t min_keep = (size_t)ceil(o.min_fraction * (double)npos);
    if (min_keep < 3) min_keep = npos < 3 ? npos : 3;
    int ok = robust_trim(&r, &o, min_keep);
    ok = robust_grow(&r, &o, min_keep, next) && ok;
    mm_robust_result res;
    memcpy(next, r.in, n);
    res.n_inliers = count_in(&r);
    res.iterations = r.fits;
    res.converged = ok;
    for (size_t i = 0; i < n; i++)
        r.wm[i] = r.in[i] ? (w ? w[i] : 1.0) : 0.0;
    rc = mm_align_fit(n, a, b, r.wm, o.flags, &res.fit, err);
    if (rc != MM_OK)
        goto fail;
    res.rmsd_all = mm_align_rmsd(n, a, b, w, &res.fit.xf);
    *out = res;
    if (inlier)
        memcpy(inlier, next, n);
fail:
    free(r.in); free(next); free(r.wm); free(r.res); free(r.rank);
    return rc;
}

/* ---- trimmed ICP ---- */

void mm_icp_opts_default(mm_icp_opts *o)
{
    o->keep_fraction = 0.6;
    o->max_iter = 100;
    o->tol = 1e-7;
}

typedef struct icp_work {
    size_t na, m;
    const double *a, *b;
    const mm_kdtree *tree;
    size_t *nn;
    rank_item *rank;
    double *pa, *pb;
} icp_work;

/* Pairs xf(a_i) with its nearest b, ranks the pairs by distance (ties by
 * index) and returns the trimmed RMSD of the closest m. */
static double icp_pair(icp_work *w, const mm_xform *xf)
{
    for (size_t i = 0; i < w->na; i++) {
        double p[3], d2 = 0.0;
        mm_xform_apply(xf, w->a + 3 * i, p);
        long j = mm_kdtree_nearest(w->tree, p, &d2);
        w->nn[i] = (size_t)j;
        w->rank[i] = (rank_item){d2, i};
    }
    qsort(w->rank, w->na, sizeof *w->rank, rank_cmp);
    double s = 0.0;
    for (size_t k = 0; k < w->m; k++)
        s += w->rank[k].key;
    return sqrt(s / (double)w->m);
}

/* Least-squares rotation and translation of the kept pairs, keeping the
 * scale of xf: fit scale·a onto b. */
static void icp_refit(icp_work *w, double scale, mm_xform *out)
{
    for (size_t k = 0; k < w->m; k++) {
        size_t i = w->rank[k].id;
        for (int c = 0; c < 3; c++) {
            w->pa[3 * k + c] = scale * w->a[3 * i + c];
            w->pb[3 * k + c] = w->b[3 * w->nn[i] + c];
        }
    }
    fit_core(w->m, w->pa, w->pb, NULL, (double)w->m, 0, out);
    out->scale = scale;
}

static int icp_check(size_t na, const double *a, size_t nb, const double *b,
                     const mm_kdtree *tree_b, const mm_icp_opts *o,
                     mm_err *err)
{
    if (na == 0 || nb == 0)
        return mm_err_set(err, MM_EEMPTY, "icp: a point set is empty");
    if (!a || !b)
        return mm_err_set(err, MM_EINVAL, "icp: NULL point array");
    if (tree_b && mm_kdtree_size(tree_b) != nb)
        return mm_err_set(err, MM_EINVAL, "icp: tree size %zu != nb %zu",
                          mm_kdtree_size(tree_b), nb);
    if (!(o->keep_fraction > 0.0 && o->keep_fraction <= 1.0) ||
        o->max_iter < 0 || !(o->tol >= 0.0))
        return mm_err_set(err, MM_EINVAL, "icp: options out of range");
    for (size_t i = 0; i < 3 * na; i++)
        if (!isfinite(a[i]))
            return mm_err_set(err, MM_EINVAL,
                              "icp: point %zu of A is not finite", i / 3);
    return MM_OK;
}

static void icp_iterate(icp_work *w, const mm_icp_opts *o, mm_icp_result *r)
{
    double e = icp_pair(w, &r->xf);
    r->iterations = 0;
    r->converged = 0;
    while (r->iterations < o->max_iter) {
        mm_xform next;
        icp_refit(w, r->xf.scale, &next);
        r->iterations++;
        double e_next = icp_pair(w, &next);
        /* The trimmed error cannot grow in exact arithmetic; a rounding
         * increase means we are at the fixed point. */
        if (!(e_next <= e)) {
            r->converged = 1;
            break;
        }
        double gain = e - e_next;
        r->xf = next;
        e = e_next;
        if (gain <= o->tol) {
            r->converged = 1;
            break;
        }
    }
    r->rmsd = e;
    r->n_kept = w->m;
}

int mm_align_icp(size_t na, const double *a, size_t nb, const double *b,
                 const mm_kdtree *tree_b, const mm_xform *start,
                 const mm_icp_opts *opts, mm_icp_result *out, mm_err *err)
{
    mm_icp_opts o;
    if (opts) o = *opts; else mm_icp_opts_default(&o);
    if (!out)
        return mm_err_set(err, MM_EINVAL, "icp: NULL result");
    int rc = icp_check(na, a, nb, b, tree_b, &o, err);
    if (rc != MM_OK)
        return rc;
    mm_kdtree *own = NULL;
    if (!tree_b) {
        rc = mm_kdtree_create(nb, b, &own, err);
        if (rc != MM_OK)
            return rc;
    }
    icp_work w = {.na = na, .a = a, .b = b, .tree = tree_b ? tree_b : own};
    w.m = (size_t)ceil(o.keep_fraction * (double)na);
    if (w.m < 3) w.m = na < 3 ? na : 3;
    if (w.m > na) w.m = na;
    w.nn = mm_alloc_array(na, sizeof *w.nn);
    w.rank = mm_alloc_array(na, sizeof *w.rank);
    w.pa = mm_alloc_array(w.m, 3 * sizeof *w.pa);
    w.pb = mm_alloc_array(w.m, 3 * sizeof *w.pb);
    if (!w.nn || !w.rank || !w.pa || !w.pb) {
        rc = mm_err_set(err, MM_ENOMEM, "icp: out of memory");
        goto fail;
    }
    mm_icp_result r;
    if (start) r.xf = *start; else mm_xform_identity(&r.xf);
    icp_iterate(&w, &o, &r);
    *out = r;
fail:
    free(w.nn); free(w.rank); free(w.pa); free(w.pb);
    mm_kdtree_free(own);
    return rc;
}
