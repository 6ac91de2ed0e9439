/* core/ballgrid.c — see core/ballgrid.h. */
#include "core/ballgrid.h"

#include <math.h>
#include <stdlib.h>

#include "core/alloc.h"

struct mm_ballgrid {
    const double *xyz, *r;
    double lo[3], cell, rmax;
    size_t dim[3];
    size_t *start;  /* dim[0] * dim[1] * dim[2] + 1 offsets into idx */
    size_t *idx;    /* ball indices grouped by grid cell, ascending */
};

/* At most about this many grid cells per ball, so sparse inputs spread
 * over a large box do not allocate a huge grid. */
#define GRID_CELLS_PER_BALL 8

static void grid_shape(mm_ballgrid *g, size_t n, const double *hi)
{
    double ext[3], cells;
    g->cell = g->rmax > 0.5 ? g->rmax : 1.0;
    for (;;) {
        cells = 1;
        for (int k = 0; k < 3; k++) {
            ext[k] = hi[k] - g->lo[k];
            g->dim[k] = (size_t)(ext[k] / g->cell) + 1;
            cells *= (double)g->dim[k];
        }
        if (cells <= (double)(GRID_CELLS_PER_BALL * n + 64))
            break;
        g->cell *= 1.5;
    }
}

static size_t cell_of(const mm_ballgrid *g, const double *p)
{
    size_t c[3];
    for (int k = 0; k < 3; k++) {
        double u = (p[k] - g->lo[k]) / g->cell;
        c[k] = u <= 0 ? 0 : (size_t)u;
        if (c[k] >= g->dim[k])
            c[k] = g->dim[k] - 1;
    }
    return (c[2] * g->dim[1] + c[1]) * g->dim[0] + c[0];
}

static int fill_grid(mm_ballgrid *g, size_t n, const unsigned char *skip)
{
    size_t ncell = g->dim[0] * g->dim[1] * g->dim[2];
    g->start = mm_calloc_array(ncell + 1, sizeof *g->start);
    g->idx = mm_alloc_array(n, sizeof *g->idx);
    if (!g->start || !g->idx)
        return -1;
    for (size_t i = 0; i < n; i++)
        if (!skip || !skip[i])
            g->start[cell_of(g, g->xyz + 3 * i) + 1]++;
    for (size_t c = 0; c < ncell; c++)
        g->start[c + 1] += g->start[c];
    size_t *fill = mm_alloc_array(ncell, sizeof *fill);
    if (!fill)
        return -1;
    for (size_t c = 0; c < ncell; c++)
        fill[c] = g->start[c];
    for (size_t i = 0; i < n; i++)
        if (!skip || !skip[i])
            g->idx[fill[cell_of(g, g->xyz + 3 * i)]++] = i;
    free(fill);
    return 0;
}

int mm_ballgrid_create(size_t n, const double *xyz, const double *r,
                       const unsigned char *skip, mm_ballgrid **out,
                       mm_err *err)
{
    mm_ballgrid *g = calloc(1, sizeof *g);
    double hi[3] = {0, 0, 0};
    if (!g)
        return mm_err_set(err, MM_ENOMEM, "ball grid: out of memory");
    g->xyz = xyz;
    g->r = r;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            double x = xyz[3 * i + k];
            if (i == 0 || x < g->lo[k])
                g->lo[k] = x;
            if (i == 0 || x > hi[k])
                hi[k] = x;
        }
        if (r[i] > g->rmax)
            g->rmax = r[i];
    }
    grid_shape(g, n, hi);
    if (fill_grid(g, n, skip) != 0) {
        mm_ballgrid_free(g);
        return mm_err_set(err, MM_ENOMEM, "ball grid: out of memory");
    }
    *out = g;
    return MM_OK;
}

/* The index range of grid cells along axis k within [p - d, p + d]. */
static int axis_range(const mm_ballgrid *g, int k, double p, double d,
                      size_t *a, size_t *b)
{
    double u0 = (p - d - g->lo[k]) / g->cell;
    double u1 = (p + d - g->lo[k]) / g->cell;
    if (u1 < 0 || u0 >= (double)g->dim[k])
        return 0;
    *a = u0 <= 0 ? 0 : (size_t)u0;
    *b = u1 >= (double)(g->dim[k] - 1) ? g->dim[k] - 1 : (size_t)u1;
    return 1;
}

/* Whether sqrt(d2) - r < reach, the test as written, but with the square
 * root taken only when d2 is within a few rounding errors of (reach + r)²:
 * most balls of the scanned grid cells are clearly out (or in), and the
 * answer is the same for every ball. */
static int reaches(double d2, double r, double reach)
{
    double s = reach + r;
    if (reach >= 0 && s > 0 && s < HUGE_VAL) {
        double s2 = s * s;
        if (d2 > s2 * (1 + 1e-12))
            return 0;
        if (d2 < s2 * (1 - 1e-12))
            return 1;
    }
    return sqrt(d2) - r < reach;
}

size_t mm_ballgrid_near(const mm_ballgrid *g, const double p[3],
                        double reach, size_t *out)
{
    size_t lo[3], hi[3], m = 0;
    double d = reach + g->rmax;
    for (int k = 0; k < 3; k++)
        if (!axis_range(g, k, p[k], d, &lo[k], &hi[k]))
            return 0;
    for (size_t z = lo[2]; z <= hi[2]; z++)
        for (size_t y = lo[1]; y <= hi[1]; y++)
            for (size_t x = lo[0]; x <= hi[0]; x++) {
                size_t c = (z * g->dim[1] + y) * g->dim[0] + x;
                for (size_t s = g->start[c]; s < g->start[c + 1]; s++) {
                    size_t i = g->idx[s];
                    const double *q = g->xyz + 3 * i;
                    double dx = q[0] - p[0], dy = q[1] - p[1],
                           dz = q[2] - p[2];
                    if (reaches(dx * dx + dy * dy + dz * dz, g->r[i], reach))
                        out[m++] = i;
                }
            }
    return m;
}

double mm_ballgrid_distance(const mm_ballgrid *g, const double p[3],
                            size_t *work)
{
    size_t total = g->start[g->dim[0] * g->dim[1] * g->dim[2]];
    double span = g->cell * (double)(g->dim[0] + g->dim[1] + g->dim[2]);
    /* Starting small scans fewer grid cells; the answer is the same for
     * any reach that finds a ball (no ball left out is nearer). */
    double reach = 0.25 * g->cell;
    if (total == 0)
        return HUGE_VAL;
    for (;;) {
        size_t m = mm_ballgrid_near(g, p, reach, work);
        if (m > 0) {
            double best = HUGE_VAL;
            for (size_t s = 0; s < m; s++) {
                const double *q = g->xyz + 3 * work[s];
                double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
                double d = sqrt(dx * dx + dy * dy + dz * dz) - g->r[work[s]];
                if (d < best)
                    best = d;
            }
            return best;
        }
        reach *= 2;
        if (reach > 4 * span + fabs(p[0]) + fabs(p[1]) + fabs(p[2]))
            reach = HUGE_VAL;
    }
}

void mm_ballgrid_free(mm_ballgrid *g)
{
    if (!g)
        return;
    free(g->start);
    free(g->idx);
    free(g);
}
