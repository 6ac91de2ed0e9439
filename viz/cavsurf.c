/* viz/cavsurf.c — the implicit cavity surfaces of viz/cavsurf.h. */
#include "viz/cavsurf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

/* Clearances are capped here: only atoms this close to the box matter. */
static const double kCap = 2.0;
/* Grid cells beyond this many would mean a cavity the size of a protein. */
static const double kMaxCells = 16e6;

typedef struct grid {
    double o[3], h;
    int n[3];
    float *v;
} grid;

typedef struct ball {
    double c[3], r;
} ball;

static int grid_init(grid *g, const double lo[3], const double hi[3], double h, float fill,
                     mm_err *err)
{
    double cells = 1.0;
    g->h = h;
    for (int k = 0; k < 3; k++) {
        g->o[k] = lo[k];
        g->n[k] = (int)ceil((hi[k] - lo[k]) / h) + 1;
        g->n[k] = g->n[k] < 2 ? 2 : g->n[k];
        cells *= g->n[k];
    }
    if (!(cells <= kMaxCells))
        return mm_err_set(err, MM_EINVAL, "cavity surface: a grid of %.0f cells is too large", cells);
    size_t n = (size_t)cells;
    g->v = mm_alloc_array(n, sizeof *g->v);
    if (!g->v)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n; i++)
        g->v[i] = fill;
    return MM_OK;
}

static void grid_point(const grid *g, int i, int j, int k, double p[3])
{
    p[0] = g->o[0] + i * g->h;
    p[1] = g->o[1] + j * g->h;
    p[2] = g->o[2] + k * g->h;
}

static size_t grid_index(const grid *g, int i, int j, int k)
{
    return ((size_t)k * (size_t)g->n[1] + (size_t)j) * (size_t)g->n[0] + (size_t)i;
}

/* The index range [lo, hi] of grid points within reach of [a, b] on axis k. */
static int grid_range(const grid *g, int k, double a, double b, int *lo, int *hi)
{
    *lo = (int)floor((a - g->o[k]) / g->h);
    *hi = (int)ceil((b - g->o[k]) / g->h);
    *lo = *lo < 0 ? 0 : *lo;
    *hi = *hi >= g->n[k] ? g->n[k] - 1 : *hi;
    return *lo <= *hi;
}

/* value = max(value, R - |x - c|) within R + reach of c. */
static void splat(grid *g, const double c[3], double R, double reach)
{
    int lo[3], hi[3];
    double lim = R + reach, lim2 = lim * lim;
    for (int k = 0; k < 3; k++)
        if (!grid_range(g, k, c[k] - lim, c[k] + lim, &lo[k], &hi[k]))
            return;
    /* Only the voxels inside the ball of reach, row by row (half the box). */
    for (int k = lo[2]; k <= hi[2]; k++) {
        double dz = g->o[2] + k * g->h - c[2], dz2 = dz * dz;
        for (int j = lo[1]; j <= hi[1] && dz2 <= lim2; j++) {
            double dy = g->o[1] + j * g->h - c[1], dyz2 = dy * dy + dz2;
            if (dyz2 > lim2)
                continue;
            double w = sqrt(lim2 - dyz2);
            int i0 = (int)ceil((c[0] - w - g->o[0]) / g->h), i1 = (int)floor((c[0] + w - g->o[0]) / g->h);
            i0 = i0 < lo[0] ? lo[0] : i0;
            i1 = i1 > hi[0] ? hi[0] : i1;
            float *row = &g->v[grid_index(g, 0, j, k)];
            for (int i = i0; i <= i1; i++) {
                double dx = g->o[0] + i * g->h - c[0];
                double d = sqrt(dx * dx + dyz2);
                float f = (float)(R - d);
                if (f > row[i])
                    row[i] = f;
            }
        }
    }
}

static int cmp_ball(const void *a, const void *b)
{
    const ball *x = a, *y = b;
    return x->r > y->r ? -1 : x->r < y->r ? 1 : 0;
}

/* F = max over the balls, contoured at 0.  Largest balls first, so a ball
 * inside one already splatted (F(c) >= R) adds nothing and is skipped. */
static int contour_balls(ball *b, size_t nb, double h, mm_isosurf_mesh *out, mm_err *err)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < nb; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], b[i].c[k] - b[i].r - 2 * h);
            hi[k] = fmax(hi[k], b[i].c[k] + b[i].r + 2 * h);
        }
    qsort(b, nb, sizeof *b, cmp_ball);
    grid g = {{0}, 0, {0}, NULL};
    int rc = grid_init(&g, lo, hi, h, (float)(-2 * h), err);
    for (size_t i = 0; i < nb && !rc; i++) {
        int ijk[3];
        for (int k = 0; k < 3; k++)
            ijk[k] = (int)lround((b[i].c[k] - g.o[k]) / h);
        if (g.v[grid_index(&g, ijk[0], ijk[1], ijk[2])] >= b[i].r + h)
            continue;
        splat(&g, b[i].c, b[i].r, 2 * h);
    }
    if (!rc)
        rc = mm_isosurf_contour(g.n[0], g.n[1], g.n[2], g.o, h, g.v, 0.0, out, err);
    free(g.v);
    return rc;
}

static int in_tet(const double *t, const double p[3])
{
    double m[3][3], q[3];
    for (int k = 0; k < 3; k++) {
        m[0][k] = t[3 + k] - t[k];
        m[1][k] = t[6 + k] - t[k];
        m[2][k] = t[9 + k] - t[k];
        q[k] = p[k] - t[k];
    }
    double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                 m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                 m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (fabs(det) < 1e-12)
        return 0;
    /* Cramer's rule for q = a m0 + b m1 + c m2. */
    double a = (q[0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                q[1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                q[2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) / det;
    double b = (m[0][0] * (q[1] * m[2][2] - q[2] * m[2][1]) -
                m[0][1] * (q[0] * m[2][2] - q[2] * m[2][0]) +
                m[0][2] * (q[0] * m[2][1] - q[1] * m[2][0])) / det;
    double c = (m[0][0] * (m[1][1] * q[2] - m[1][2] * q[1]) -
                m[0][1] * (m[1][0] * q[2] - m[1][2] * q[0]) +
                m[0][2] * (m[1][0] * q[1] - m[1][1] * q[0])) / det;
    return a >= 0 && b >= 0 && c >= 0 && a + b + c <= 1;
}

/* The grid over the void's tetrahedra (0 = not yet seen) and the atoms
 * near enough to bound a clearance there (near[0..*nnear-1]). */
static int void_grid(grid *g, size_t n, const double *xyz, const double *r, size_t ntets,
                     const double *tets, double h, size_t *near, size_t *nnear, mm_err *err)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 4 * ntets; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], tets[3 * i + k]);
            hi[k] = fmax(hi[k], tets[3 * i + k]);
        }
    *nnear = 0;
    for (size_t a = 0; a < n; a++) {
        const double *c = xyz + 3 * a;
        int ok = 1;
        for (int k = 0; k < 3; k++)
            ok = ok && c[k] > lo[k] - r[a] - kCap && c[k] < hi[k] + r[a] + kCap;
        if (ok)
            near[(*nnear)++] = a;
    }
    return grid_init(g, lo, hi, h, 0.0f, err);
}

/* Clearance of p from the near atoms, capped at kCap (negative inside one). */
static double clearance_at(const double p[3], const double *xyz, const double *r,
                           const size_t *near, size_t nnear)
{
    double s = kCap;
    for (size_t q = 0; q < nnear && s > 0; q++) {
        const double *c = xyz + 3 * near[q];
        double d2 = (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
                    (p[2] - c[2]) * (p[2] - c[2]);
        double lim = r[near[q]] + s;
        if (d2 < lim * lim)
            s = sqrt(d2) - r[near[q]];
    }
    return s;
}

/* The probe-centre grid points of the void and their balls: the clearance
 * is computed only at grid points inside the void's tetrahedra. */
static size_t void_balls(grid *g, size_t ntets, const double *tets, const double *xyz,
                         const double *r, const size_t *near, size_t nnear, double probe,
                         ball *b)
{
    size_t nb = 0;
    for (size_t t = 0; t < ntets; t++) {
        const double *q = tets + 12 * t;
        int lo[3], hi[3], ok = 1;
        for (int k = 0; k < 3 && ok; k++) {
            double a = fmin(fmin(q[k], q[3 + k]), fmin(q[6 + k], q[9 + k]));
            double z = fmax(fmax(q[k], q[3 + k]), fmax(q[6 + k], q[9 + k]));
            ok = grid_range(g, k, a, z, &lo[k], &hi[k]);
        }
        for (int k = lo[2]; ok && k <= hi[2]; k++)
            for (int j = lo[1]; j <= hi[1]; j++)
                for (int i = lo[0]; i <= hi[0]; i++) {
                    float *v = &g->v[grid_index(g, i, j, k)];
                    double p[3];
                    grid_point(g, i, j, k, p);
                    if (*v != 0 || !in_tet(q, p))
                        continue;
                    *v = 1; /* seen: a point on a shared face counts once */
                    double s = clearance_at(p, xyz, r, near, nnear);
                    if (s > 0) {
                        memcpy(b[nb].c, p, sizeof p);
                        b[nb++].r = probe + s;
                    }
                }
    }
    return nb;
}

int mm_cavsurf_void(size_t n, const double *xyz, const double *r, size_t ntets,
                    const double *tets, const double centre[3], double clearance,
                    double probe, double spacing, mm_isosurf_mesh *out, mm_err *err)
{
    if (!out || !(spacing > 0) || !(probe >= 0) || (n && (!xyz || !r)) || (ntets && !tets))
        return mm_err_set(err, MM_EINVAL, "cavity surface: bad arguments");
    grid g = {{0}, 0, {0}, NULL};
    size_t nnear = 0, *near = mm_alloc_array(n + 1, sizeof *near);
    int rc = near ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc && ntets)
        rc = void_grid(&g, n, xyz, r, ntets, tets, spacing, near, &nnear, err);
    size_t cells = !rc && ntets ? (size_t)g.n[0] * g.n[1] * g.n[2] : 0;
    ball *b = rc ? NULL : mm_alloc_array(cells + 1, sizeof *b);
    if (!rc && !b)
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    size_t nb = rc || !ntets ? 0 : void_balls(&g, ntets, tets, xyz, r, near, nnear, probe, b);
    if (!rc && nb == 0) {
        memcpy(b[0].c, centre, 3 * sizeof *centre);
        b[0].r = probe + fmax(clearance, 0.0);
        nb = b[0].r > 0 ? 1 : 0;
    }
    if (!rc && nb)
        rc = contour_balls(b, nb, spacing, out, err);
    else if (!rc)
        memset(out, 0, sizeof *out);
    free(b);
    free(near);
    free(g.v);
    return rc;
}

int mm_cavsurf_tube(size_t n, const double *xyz, const double *r, double spacing,
                    mm_isosurf_mesh *out, mm_err *err)
{
    if (!out || !(spacing > 0) || (n && (!xyz || !r)))
        return mm_err_set(err, MM_EINVAL, "cavity surface: bad arguments");
    size_t nb = 0, cap = n + 1;
    ball *b = mm_alloc_array(cap, sizeof *b);
    int rc = b ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n && !rc; i++) {
        const double *p = xyz + 3 * i, *q = xyz + 3 * (i + 1 < n ? i + 1 : i);
        double d = sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                        (q[2] - p[2]) * (q[2] - p[2]));
        size_t steps = (size_t)ceil(d / (0.5 * spacing));
        steps = steps < 1 ? 1 : steps;
        if (nb + steps + 1 > cap) {
            cap = 2 * (nb + steps + 1);
            ball *nbp = mm_realloc_array(b, cap, sizeof *b);
            if (!nbp) {
                rc = mm_err_set(err, MM_ENOMEM, "out of memory");
                break;
            }
            b = nbp;
        }
        double rq = r[i + 1 < n ? i + 1 : i];
        for (size_t s = 0; s < steps; s++) {
            double t = (double)s / (double)steps;
            for (int k = 0; k < 3; k++)
                b[nb].c[k] = p[k] + t * (q[k] - p[k]);
            b[nb++].r = fmax(r[i] + t * (rq - r[i]), 0.5 * spacing);
        }
    }
    if (!rc && nb)
        rc = contour_balls(b, nb, spacing, out, err);
    else if (!rc)
        memset(out, 0, sizeof *out);
    free(b);
    return rc;
}
