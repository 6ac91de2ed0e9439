/* core/voids.c — volume, area, centre and clearance of each void (see
 * core/voids.h for the method). */
#include "core/voids.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/ballgrid.h"
#include "core/ballvol.h"
#include "core/msvol.h"

/* Steps of the clearance search stop below this length (Å). */
#define CLEARANCE_TOL 1e-4
/* Steps of the walk that checks a jump stays in the void. */
#define CLEAR_STEPS 64
/* First step of the clearance search (Å). */
#define CLEARANCE_STEP 0.2
/* Barycentric subdivision of a cell when no Apollonius point of the void
 * is usable and the search needs an empty starting point. */
#define SEED_LEVELS 3
/* Void cells from which the voids are measured on OpenMP's threads: below
 * it, starting the threads costs more than the measures. */
#define PARALLEL_CELLS 256

/* A face plane of a void cell: n·x <= d inside. */
typedef struct {
    double n[3], d;
} plane;

typedef struct {
    plane face[4];
} cell_planes;

/* The balls (grid of the spheres that are not hidden), the current void's
 * cell planes and scratch for grid queries. */
typedef struct {
    const double *xyz, *r;
    mm_ballgrid *grid;
    cell_planes *planes;
    size_t *work;
} finder;

static double dist3(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Whether p lies in one of the current void's nc cells. */
static int point_in_cells(const finder *in, const double *p, size_t nc)
{
    for (size_t s = 0; s < nc; s++) {
        const plane *f = in->planes[s].face;
        int k = 0;
        while (k < 4 && f[k].n[0] * p[0] + f[k].n[1] * p[1] +
                                f[k].n[2] * p[2] <= f[k].d)
            k++;
        if (k == 4)
            return 1;
    }
    return 0;
}

/* The signed distance at p to the union of the listed balls. */
static double list_distance(const double *xyz, const double *r,
                            const size_t *list, size_t m, const double *p)
{
    double best = HUGE_VAL;
    for (size_t s = 0; s < m; s++) {
        double d = dist3(xyz + 3 * list[s], p) - r[list[s]];
        if (d < best)
            best = d;
    }
    return best;
}

/* Climbs the distance to the union from the deepest sample by a pattern
 * search over 26 directions.  A step never exceeds half the current
 * clearance, so the path stays inside empty space, hence inside the void.
 * Each round needs only the balls within clearance + 2 steps of x (the
 * distance is 1-Lipschitz).  x is moved to the best point; returns the
 * clearance there. */
static double climb_clearance(const finder *in, double *x, double step,
                              size_t *work)
{
    double best = mm_ballgrid_distance(in->grid, x, work);
    while (step > CLEARANCE_TOL && best > 0) {
        double bx[3] = {x[0], x[1], x[2]}, bd = best;
        if (step > 0.5 * best)
            step = 0.5 * best;
        size_t m = mm_ballgrid_near(in->grid, x, best + 2 * step, work);
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    double len = sqrt((double)(dx * dx + dy * dy + dz * dz));
                    double p[3];
                    if (len == 0)
                        continue;
                    p[0] = x[0] + step * dx / len;
                    p[1] = x[1] + step * dy / len;
                    p[2] = x[2] + step * dz / len;
                    double d = list_distance(in->xyz, in->r, work, m, p);
                    if (d > bd) {
                        bd = d;
                        memcpy(bx, p, sizeof bx);
                    }
                }
        if (bd > best) {
            best = bd;
            memcpy(x, bx, 3 * sizeof *x);
        } else {
            step *= 0.5;
        }
    }
    return best > 0 ? best : 0;
}

/* The points at equal distance t from the surfaces of balls b[0..3]
 * (|x − c_i| = r_i + t, Apollonius' problem), written at x[0..1], t[0..1].
 * Subtracting the first equation from the others leaves x linear in t,
 * x = p + q t, and the first one a quadratic in t.  Returns how many. */
static int apollonius(const double *xyz, const double *r, const size_t *b,
                      double x[2][3], double *t)
{
    const double *c0 = xyz + 3 * b[0];
    double m[3][3], rhs[3], lin[3], det, p[3], q[3];
    for (int i = 0; i < 3; i++) {
        const double *ci = xyz + 3 * b[i + 1];
        double n2 = 0;
        for (int k = 0; k < 3; k++) {
            m[i][k] = 2 * (ci[k] - c0[k]);
            n2 += (ci[k] - c0[k]) * (ci[k] - c0[k]);
        }
        rhs[i] = n2 - r[b[i + 1]] * r[b[i + 1]] + r[b[0]] * r[b[0]];
        lin[i] = -2 * (r[b[i + 1]] - r[b[0]]);
    }
    det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (fabs(det) < 1e-12)
        return 0;
    for (int k = 0; k < 3; k++) { /* Cramer's rule, column k replaced */
        double a[3][3], e[3][3];
        memcpy(a, m, sizeof a);
        memcpy(e, m, sizeof e);
        for (int i = 0; i < 3; i++) {
            a[i][k] = rhs[i];
            e[i][k] = lin[i];
        }
        p[k] = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])) / det;
        q[k] = (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])) / det;
    }
    double r0 = r[b[0]], qa = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - 1;
    double qb = 2 * (p[0] * q[0] + p[1] * q[1] + p[2] * q[2] - r0);
    double qc = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - r0 * r0;
    double disc = qb * qb - 4 * qa * qc;
    if (disc < 0 || fabs(qa) < 1e-14)
        return 0;
    t[0] = (-qb + sqrt(disc)) / (2 * qa);
    t[1] = (-qb - sqrt(disc)) / (2 * qa);
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 3; k++)
            x[s][k] = c0[k] + p[k] + q[k] * t[s];
    return 2;
}

/* Whether y, equidistant t from four balls, is really that far from every
 * ball (no other ball nearer) and beats *best. */
static int better_vertex(const finder *in, const double *y, double t,
                         double best, size_t *work)
{
    if (!(t > best + 1e-9))
        return 0;
    double check = mm_ballgrid_distance(in->grid, y, work);
    return fabs(check - t) <= 1e-9 * (1 + t);
}

#define NEAREST 6

/* The (up to) NEAREST balls whose surfaces are nearest to x, nearest
 * first, written at b; returns their number. */
static int nearest_balls(const finder *in, const double *x, double reach,
                         size_t *work, size_t *b)
{
    size_t m = mm_ballgrid_near(in->grid, x, reach, work);
    double d[NEAREST];
    int nb = 0;
    for (size_t s = 0; s < m; s++) {
        double e = dist3(in->xyz + 3 * work[s], x) - in->r[work[s]];
        int k = nb < NEAREST ? nb++ : NEAREST;
        while (k > 0 && e < d[k - 1]) { /* insertion, ascending */
            if (k < NEAREST) {
                d[k] = d[k - 1];
                b[k] = b[k - 1];
            }
            k--;
        }
        if (k < NEAREST) {
            d[k] = e;
            b[k] = work[s];
        }
    }
    return nb;
}

/* Whether the segment x-y runs through empty space (so y is in x's void):
 * walked in steps that stay inside the free ball around each point.  A
 * path that needs more than CLEAR_STEPS steps (it grazes a ball, as from
 * the tight spot of a sliver void) counts as not clear: the jump is then
 * not taken and the clearance stays a lower bound. */
static int clear_path(const finder *in, const double *x, const double *y,
                      size_t *work)
{
    double p[3] = {x[0], x[1], x[2]}, left = dist3(x, y);
    for (int step = 0; step < CLEAR_STEPS; step++) {
        double d = mm_ballgrid_distance(in->grid, p, work);
        if (d <= 0)
            return 0;
        if (d >= left)
            return 1;
        for (int k = 0; k < 3; k++)
            p[k] += 0.9 * d * (y[k] - p[k]) / left;
        left -= 0.9 * d;
    }
    return 0;
}

/* The best Apollonius point (equidistant from four of the balls nearest
 * to x) that is truly that far from every ball, farther than best, and
 * reachable from x through empty space.  Returns 1 and sets x, *best. */
/* Whether one of the m balls b is nearer to y than t: a cheap rejection
 * before better_vertex asks the grid. */
static int nearer_listed(const finder *in, const size_t *b, int m,
                         const double *y, double t)
{
    for (int i = 0; i < m; i++)
        if (dist3(in->xyz + 3 * b[i], y) - in->r[b[i]] < t - 1e-9 * (1 + t))
            return 1;
    return 0;
}

static int best_vertex(const finder *in, double *x, double *best,
                       size_t *work)
{
    size_t b[NEAREST], q[4];
    double top = *best, at[3];
    int n = nearest_balls(in, x, *best + 1.0, work, b), found = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            for (int k = j + 1; k < n; k++)
                for (int l = k + 1; l < n; l++) {
                    double y[2][3], t[2];
                    q[0] = b[i], q[1] = b[j], q[2] = b[k], q[3] = b[l];
                    int nr = apollonius(in->xyz, in->r, q, y, t);
                    for (int s = 0; s < nr; s++) {
                        /* only places near x: far solutions of the
                         * four balls' equations are outside the void */
                        if (!(t[s] > top + 1e-9) ||
                            dist3(x, y[s]) > *best + 1.0 ||
                            nearer_listed(in, b, n, y[s], t[s]) ||
                            !better_vertex(in, y[s], t[s], top, work) ||
                            !clear_path(in, x, y[s], work))
                            continue;
                        top = t[s];
                        memcpy(at, y[s], sizeof at);
                        found = 1;
                    }
                }
    if (found) {
        memcpy(x, at, sizeof at);
        *best = top;
    }
    return found;
}

/* The face planes of a cell (sphere indices cv), oriented so that the cell
 * is inside. */
static void cell_to_planes(const double *xyz, const size_t *cv,
                           cell_planes *out)
{
    for (int k = 0; k < 4; k++) {
        const double *a = xyz + 3 * cv[(k + 1) % 4];
        const double *b = xyz + 3 * cv[(k + 2) % 4];
        const double *c = xyz + 3 * cv[(k + 3) % 4];
        const double *o = xyz + 3 * cv[k];
        plane *f = &out->face[k];
        double u[3], w[3];
        for (int i = 0; i < 3; i++) {
            u[i] = b[i] - a[i];
            w[i] = c[i] - a[i];
        }
        f->n[0] = u[1] * w[2] - u[2] * w[1];
        f->n[1] = u[2] * w[0] - u[0] * w[2];
        f->n[2] = u[0] * w[1] - u[1] * w[0];
        f->d = f->n[0] * a[0] + f->n[1] * a[1] + f->n[2] * a[2];
        if (f->n[0] * o[0] + f->n[1] * o[1] + f->n[2] * o[2] > f->d) {
            for (int i = 0; i < 3; i++)
                f->n[i] = -f->n[i];
            f->d = -f->d;
        }
    }
}

/* Each void cell's four balls define Apollonius points; those inside the
 * void's cells and truly that far from every ball are in the void, and are
 * where its widest spot usually is. */
static double cell_vertices(const finder *in, const mm_alpha_view *av,
                            const size_t *cells, size_t nc, double *x)
{
    double best = 0;
    for (size_t i = 0; i < nc; i++) {
        double y[2][3], t[2];
        int nr = apollonius(in->xyz, in->r, av->cells + 4 * cells[i], y, t);
        for (int s = 0; s < nr; s++)
            if (better_vertex(in, y[s], t[s], best, in->work) &&
                point_in_cells(in, y[s], nc)) {
                best = t[s];
                memcpy(x, y[s], sizeof y[s]);
            }
    }
    return best;
}

/* No usable Apollonius point (a sliver of a void): the emptiest point of a
 * barycentric lattice over each cell, for the search to start from. */
static double lattice_seed(const finder *in, const mm_alpha_view *av,
                           const size_t *cells, size_t nc, double *x)
{
    double best = 0;
    const int L = SEED_LEVELS;
    for (size_t i = 0; i < nc; i++) {
        const size_t *cv = av->cells + 4 * cells[i];
        for (int a = 0; a <= L; a++)
            for (int b = 0; a + b <= L; b++)
                for (int c = 0; a + b + c <= L; c++) {
                    double w[4] = {a, b, c, L - a - b - c}, p[3] = {0, 0, 0};
                    for (int q = 0; q < 4; q++)
                        for (int k = 0; k < 3; k++)
                            p[k] += w[q] / L * in->xyz[3 * cv[q] + (size_t)k];
                    double d = mm_ballgrid_distance(in->grid, p, in->work);
                    if (d > best) {
                        best = d;
                        memcpy(x, p, sizeof p);
                    }
                }
    }
    return best;
}

/* The clearance and its point: the best Apollonius point of the void's
 * cells (or, when none is usable, the emptiest lattice point climbed by
 * the pattern search), then jumps to better Apollonius points among the
 * nearest balls (a local maximum of the distance touches four balls, not
 * always a cell's), each polished by the search. */
static double clearance(const finder *in, const mm_alpha_view *av,
                        const size_t *cells, size_t nc, double *x)
{
    const size_t *c0 = av->cells + 4 * cells[0];
    for (int k = 0; k < 3; k++)
        x[k] = 0.25 * (in->xyz[3 * c0[0] + (size_t)k] + in->xyz[3 * c0[1] + (size_t)k] +
                       in->xyz[3 * c0[2] + (size_t)k] + in->xyz[3 * c0[3] + (size_t)k]);
    double best = cell_vertices(in, av, cells, nc, x);
    if (best <= 0 && lattice_seed(in, av, cells, nc, x) > 0)
        best = climb_clearance(in, x, CLEARANCE_STEP, in->work);
    for (int round = 0; round < 4 && best > 0; round++) {
        if (!best_vertex(in, x, &best, in->work))
            break;
        best = climb_clearance(in, x, CLEARANCE_STEP, in->work);
    }
    return best;
}

/* Volume and area of one void, exactly: the sum of its cells' shares
 * (core/ballvol.h). */
static void measure(const mm_alpha_view *av, const size_t *cells, size_t nc,
                    mm_void *v)
{
    double vol = 0, area = 0;
    for (size_t i = 0; i < nc; i++) {
        const size_t *cv = av->cells + 4 * cells[i];
        double p[12], r[4], e, s;
        unsigned in_v = 0, in_f = 0;
        for (int m = 0; m < 4; m++) {
            memcpy(p + 3 * m, av->xyz + 3 * cv[m], 3 * sizeof *p);
            r[m] = av->r[cv[m]];
            if (av->status[cv[m]] == MM_ALPHA_VERTEX)
                in_v |= 1u << m;
            if (av->facet_in_shape[4 * cells[i] + (size_t)m])
                in_f |= 1u << m;
        }
        mm_ballvol_cell(p, r, in_v, av->cell_edge_in[cells[i]], in_f, &e, &s);
        vol += e;
        area += s;
    }
    /* the shares cancel to the last few ulps of the balls' volumes */
    v->volume = vol > 0 ? vol : 0;
    v->area = area > 0 ? area : 0;
}

static int check_args(const mm_alpha_view *av, const mm_topology *t,
                      mm_err *err)
{
    if (t->n_voids > 0 && av->n_cells == 0)
        return mm_err_set(err, MM_EINVAL, "voids: the topology has voids "
                                          "but the shape has no cells");
    for (size_t i = 0; i < t->void_start[t->n_voids]; i++)
        if (t->void_cells[i] >= av->n_cells)
            return mm_err_set(err, MM_EINVAL, "voids: cell %zu is not a cell "
                              "of this shape", t->void_cells[i]);
    return MM_OK;
}

static void finder_free(finder *in)
{
    mm_ballgrid_free(in->grid);
    free(in->planes);
    free(in->work);
}

/* The grid of the balls (hidden spheres left out: they lie inside the
 * others) and room for the largest void's cells. */
static int finder_init(finder *in, const mm_alpha_view *av,
                       const mm_topology *t, mm_err *err)
{
    size_t n = av->n_spheres, most = 1;
    unsigned char *skip = mm_alloc_array(n, 1);
    int rc = MM_ENOMEM;
    memset(in, 0, sizeof *in);
    in->xyz = av->xyz;
    in->r = av->r;
    for (size_t k = 0; k < t->n_voids; k++)
        if (t->void_start[k + 1] - t->void_start[k] > most)
            most = t->void_start[k + 1] - t->void_start[k];
    in->planes = mm_alloc_array(most, sizeof *in->planes);
    in->work = mm_alloc_array(n, sizeof *in->work);
    if (skip && in->planes && in->work) {
        for (size_t i = 0; i < av->n_spheres; i++)
            skip[i] = av->status[i] == MM_ALPHA_HIDDEN;
        rc = mm_ballgrid_create(av->n_spheres, av->xyz, av->r, skip,
                                &in->grid, err);
    }
    free(skip);
    if (rc == MM_OK)
        return MM_OK;
    finder_free(in);
    return mm_err_set(err, MM_ENOMEM, "voids: out of memory");
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* The sorted distinct vertices of the void's cells, written at out;
 * returns their number. */
static size_t lining_of(const mm_alpha_view *av, const size_t *cells,
                        size_t nc, size_t *out)
{
    size_t m = 0;
    for (size_t i = 0; i < nc; i++)
        for (int k = 0; k < 4; k++)
            out[m++] = av->cells[4 * cells[i] + (size_t)k];
    qsort(out, m, sizeof *out, cmp_size);
    size_t u = 0;
    for (size_t i = 0; i < m; i++)
        if (u == 0 || out[u - 1] != out[i])
            out[u++] = out[i];
    return u;
}

static int alloc_result(const mm_topology *t, mm_voids **out, mm_err *err)
{
    size_t ncells = t->void_start[t->n_voids];
    mm_voids *vs = calloc(1, sizeof *vs);
    if (vs) {
        vs->voids = mm_calloc_array(t->n_voids, sizeof *vs->voids);
        vs->lining_all = mm_alloc_array(ncells, 4 * sizeof(size_t));
    }
    if (!vs || !vs->voids || !vs->lining_all) {
        mm_voids_free(vs);
        return mm_err_set(err, MM_ENOMEM, "voids: out of memory");
    }
    *out = vs;
    return MM_OK;
}

int mm_voids_compute(const mm_alpha *a, const mm_topology *t,
                     mm_voids **out, mm_err *err)
{
    return mm_voids_compute_probe(a, t, 0, out, err);
}

/* The MS volume and area of void v (cells of the void); at probe 0 the SA
 * ones, bit for bit. */
static int measure_ms(const mm_alpha *a, const size_t *cells, size_t nc,
                      double probe, mm_void *v, mm_err *err)
{
    if (probe == 0) {
        v->ms_volume = v->volume;
        v->ms_area = v->area;
        v->ms_singular = 0;
        return MM_OK;
    }
    return mm_msvol_cells(a, cells, nc, probe, &v->ms_volume, &v->ms_area,
                          &v->ms_singular, err);
}

/* Void v's measures but its lining: volume, area, MS measures, clearance
 * and centre.  It reads the shared grid and writes only v and the scratch
 * of in (planes, work), so the voids come out the same in any order. */
static int measure_void(const mm_alpha *a, const mm_alpha_view *av, finder *in,
                        const size_t *cells, size_t nc, double probe, mm_void *v,
                        mm_err *err)
{
    measure(av, cells, nc, v);
    int rc = measure_ms(a, cells, nc, probe, v, err);
    if (rc != MM_OK)
        return rc;
    for (size_t i = 0; i < nc; i++)
        cell_to_planes(av->xyz, av->cells + 4 * cells[i], &in->planes[i]);
    v->clearance = clearance(in, av, cells, nc, v->deepest);
    memcpy(v->centre, v->deepest, sizeof v->centre);
    return MM_OK;
}

/* Every void on OpenMP's threads (one inside a parallel region, e.g. the
 * frames of track): thread 0 uses the finder's scratch, the others their
 * own beside the shared grid.  A failure reports the first failing void's
 * error, as a loop in order would. */
static int measure_voids(const mm_alpha *a, const mm_alpha_view *av, const mm_topology *t,
                         const finder *shared, double probe, mm_voids *vs, mm_err *err)
{
    size_t nv = t->n_voids, failed = nv, most = 1;
    int frc = MM_OK;
    for (size_t k = 0; k < nv; k++)
        if (t->void_start[k + 1] - t->void_start[k] > most)
            most = t->void_start[k + 1] - t->void_start[k];
#pragma omp parallel if (nv > 1 && t->void_start[nv] >= PARALLEL_CELLS)
    {
        finder in = *shared;
        int own = omp_get_thread_num() != 0;
        if (own) {
            in.planes = mm_alloc_array(most, sizeof *in.planes);
            in.work = mm_alloc_array(av->n_spheres, sizeof *in.work);
        }
        mm_err e;
#pragma omp for schedule(dynamic, 1)
        for (size_t k = 0; k < nv; k++) {
            const size_t *cells = t->void_cells + t->void_start[k];
            size_t nc = t->void_start[k + 1] - t->void_start[k];
            int rc = in.planes && in.work
                         ? measure_void(a, av, &in, cells, nc, probe, &vs->voids[k], &e)
                         : mm_err_set(&e, MM_ENOMEM, "voids: out of memory");
            if (rc != MM_OK) {
#pragma omp critical(mm_voids_failed)
                if (k < failed) {
                    failed = k;
                    frc = rc;
                    if (err)
                        *err = e;
                }
            }
        }
        if (own) {
            free(in.planes);
            free(in.work);
        }
    }
    return frc;
}

int mm_voids_compute_probe(const mm_alpha *a, const mm_topology *t,
                           double probe, mm_voids **out, mm_err *err)
{
    mm_alpha_view av;
    mm_voids *vs = NULL;
    finder in;
    size_t used = 0;
    mm_alpha_get_view(a, &av);
    int rc = check_args(&av, t, err);
    if (rc == MM_OK && (!(probe >= 0) || !isfinite(probe)))
        rc = mm_err_set(err, MM_EINVAL, "voids: probe %g is not a radius", probe);
    if (rc == MM_OK && t->n_voids == 0)
        return alloc_result(t, out, err);
    if (rc == MM_OK)
        rc = alloc_result(t, &vs, err);
    if (rc != MM_OK)
        return rc;
    rc = finder_init(&in, &av, t, err);
    if (rc != MM_OK) {
        mm_voids_free(vs);
        return rc;
    }
    for (size_t k = 0; k < t->n_voids; k++) {
        const size_t *cells = t->void_cells + t->void_start[k];
        size_t nc = t->void_start[k + 1] - t->void_start[k];
        mm_void *v = &vs->voids[k];
        v->n_cells = nc;
        v->lining = vs->lining_all + used;
        v->n_lining = lining_of(&av, cells, nc, vs->lining_all + used);
        used += v->n_lining;
    }
    rc = measure_voids(a, &av, t, &in, probe, vs, err);
    vs->n = t->n_voids;
    finder_free(&in);
    if (rc != MM_OK) {
        mm_voids_free(vs);
        return rc;
    }
    *out = vs;
    return MM_OK;
}

int mm_void_probe_fits(const mm_void *v, double probe)
{
    return v->clearance >= probe;
}

void mm_voids_free(mm_voids *v)
{
    if (!v)
        return;
    free(v->voids);
    free(v->lining_all);
    free(v);
}
