/* tests/test_voids.c — void volume, area, centre and clearance (core/voids)
 * against references computed here by other means:
 *   - a semi-analytic one: the void's boundary is made of ball-surface
 *     patches; on each ball, latitude by latitude, the uncovered arc facing
 *     the cavity is found exactly (circle-ball intersections), which gives
 *     the area and, by the divergence theorem, the volume;
 *   - a brute-force grid: points inside the shell's sphere and outside
 *     every ball.
 * Shapes: a closed shell of balls (its cavity is "inside the sphere through
 * the ball centres, outside all balls", because that sphere is covered),
 * the same with a free core ball, two shells.
 */
#include "core/voids.h"

#include <omp.h>

#include "tests/check.h"
#include "tests/topology_shapes.h"

#define NSHELL 200
#define RSHELL 6.0

static double P[3 * 1000], R[1000];
static const double C1[3] = {0.3, -0.2, 0.1};

/* ---- reference 1: exact arcs on each ball, integrated over latitude ---- */

typedef struct {
    double a, b;
} span;

static int cmp_span(const void *x, const void *y)
{
    double p = ((const span *)x)->a, q = ((const span *)y)->a;
    return p < q ? -1 : p > q;
}

/* The arc of a latitude circle where sinθ ρ cos(φ − ψ) < k, as a start
 * angle and a length (length 0: none, 2π: all). */
static void arc_below(double srho, double psi, double k, double *start,
                      double *len)
{
    if (srho < 1e-14) {
        *start = 0;
        *len = k > 0 ? 2 * SHAPES_PI : 0;
        return;
    }
    double c = k / srho;
    if (c >= 1) {
        *start = 0;
        *len = 2 * SHAPES_PI;
    } else if (c <= -1) {
        *start = 0;
        *len = 0;
    } else {
        double h = acos(c);
        *start = psi + h;
        *len = 2 * SHAPES_PI - 2 * h;
    }
}

/* Length of [0, len) minus the union of the spans (already relative). */
static double uncovered(span *s, int n, double len)
{
    double covered = 0, end = 0;
    qsort(s, (size_t)n, sizeof *s, cmp_span);
    for (int i = 0; i < n; i++) {
        double a = s[i].a > end ? s[i].a : end;
        double b = s[i].b < len ? s[i].b : len;
        if (b > a)
            covered += b - a;
        if (s[i].b > end)
            end = s[i].b;
    }
    return len - covered;
}

/* Adds arc (start, l) relative to the base angle as up to two spans. */
static int add_rel(span *s, int n, double start, double l, double base)
{
    double a = fmod(start - base, 2 * SHAPES_PI);
    if (a < 0)
        a += 2 * SHAPES_PI;
    s[n].a = a;
    s[n].b = a + l;
    n++;
    if (a + l > 2 * SHAPES_PI) {
        s[n].a = 0;
        s[n].b = a + l - 2 * SHAPES_PI;
        n++;
    }
    return n;
}

typedef struct {
    double e[3][3];  /* local frame, e[2] pointing away from the centre */
    double w[64][3]; /* c_i − c_j of the overlapping balls, local frame */
    double k0[64];   /* (r_j² − |w|² − r²) / 2r */
    int nj;
} ball_frame;

static void make_frame(size_t n, const double *xyz, const double *r,
                       size_t i, const double *cen, ball_frame *f)
{
    const double *ci = xyz + 3 * i;
    double d = 0, z[3], t[3] = {1, 0, 0};
    for (int k = 0; k < 3; k++)
        d += (ci[k] - cen[k]) * (ci[k] - cen[k]);
    for (int k = 0; k < 3; k++)
        z[k] = (ci[k] - cen[k]) / sqrt(d);
    if (fabs(z[0]) > 0.9)
        t[0] = 0, t[1] = 1;
    double dot = t[0] * z[0] + t[1] * z[1] + t[2] * z[2], x[3], nx = 0;
    for (int k = 0; k < 3; k++)
        x[k] = t[k] - dot * z[k], nx += x[k] * x[k];
    for (int k = 0; k < 3; k++) {
        f->e[0][k] = x[k] / sqrt(nx);
        f->e[2][k] = z[k];
    }
    f->e[1][0] = z[1] * f->e[0][2] - z[2] * f->e[0][1];
    f->e[1][1] = z[2] * f->e[0][0] - z[0] * f->e[0][2];
    f->e[1][2] = z[0] * f->e[0][1] - z[1] * f->e[0][0];
    f->nj = 0;
    for (size_t j = 0; j < n && f->nj < 64; j++) {
        double w[3], w2 = 0;
        for (int k = 0; k < 3; k++)
            w[k] = ci[k] - xyz[3 * j + k], w2 += w[k] * w[k];
        if (j == i || sqrt(w2) >= r[i] + r[j])
            continue;
        for (int a = 0; a < 3; a++)
            f->w[f->nj][a] = w[0] * f->e[a][0] + w[1] * f->e[a][1] +
                             w[2] * f->e[a][2];
        f->k0[f->nj++] = (r[j] * r[j] - w2 - r[i] * r[i]) / (2 * r[i]);
    }
}

/* The uncovered length, at latitude θ of ball i, of the part inside the
 * sphere (cen, rin). */
static double facing_length(const ball_frame *f, double ri, double di,
                            double rin, double th)
{
    span s[160];
    int n = 0;
    double st = sin(th), ct = cos(th), base, len;
    /* inside (cen, rin): the same test with w = c_i − cen = (0, 0, di) */
    arc_below(0, 0, (rin * rin - di * di - ri * ri) / (2 * ri) - ct * di,
              &base, &len);
    if (len == 0)
        return 0;
    for (int j = 0; j < f->nj; j++) {
        double rho = sqrt(f->w[j][0] * f->w[j][0] + f->w[j][1] * f->w[j][1]);
        double psi = atan2(f->w[j][1], f->w[j][0]), a, l;
        arc_below(st * rho, psi, f->k0[j] - ct * f->w[j][2], &a, &l);
        if (l > 0)
            n = add_rel(s, n, a, l, base);
    }
    return uncovered(s, n, len);
}

/* Area and volume of the cavity of balls 0..n−1 inside the sphere
 * (cen, rin); balls lying wholly inside count all their free surface. */
static void arc_reference(size_t n, const double *xyz, const double *r,
                          const double *cen, double rin, double *area,
                          double *volume)
{
    enum { NTH = 4000 };
    static ball_frame f;
    *area = *volume = 0;
    for (size_t i = 0; i < n; i++) {
        double di = 0;
        for (int k = 0; k < 3; k++)
            di += (xyz[3 * i + k] - cen[k]) * (xyz[3 * i + k] - cen[k]);
        di = sqrt(di);
        make_frame(n, xyz, r, i, cen, &f);
        for (int t = 0; t < NTH; t++) {
            double th = SHAPES_PI * (t + 0.5) / NTH, dth = SHAPES_PI / NTH;
            double l = facing_length(&f, r[i], di, rin, th);
            double da = r[i] * r[i] * sin(th) * dth * l;
            *area += da;
            *volume += -(di * cos(th) + r[i]) * da / 3;
        }
    }
}

/* ---- reference 2: a brute-force grid ---- */

static double grid_reference(size_t n, const double *xyz, const double *r,
                             const double *cen, double rin, double h)
{
    long m = (long)(rin / h) + 1, count = 0;
    for (long i = -m; i < m; i++)
        for (long j = -m; j < m; j++)
            for (long k = -m; k < m; k++) {
                double x[3] = {cen[0] + (i + 0.5) * h, cen[1] + (j + 0.5) * h,
                               cen[2] + (k + 0.5) * h};
                double d2 = 0;
                for (int a = 0; a < 3; a++)
                    d2 += (x[a] - cen[a]) * (x[a] - cen[a]);
                if (d2 >= rin * rin)
                    continue;
                size_t b = 0;
                for (; b < n; b++) {
                    double e2 = 0;
                    for (int a = 0; a < 3; a++)
                        e2 += (x[a] - xyz[3 * b + a]) * (x[a] - xyz[3 * b + a]);
                    if (e2 < r[b] * r[b])
                        break;
                }
                count += b == n;
            }
    return (double)count * h * h * h;
}

/* ---- the library under test ---- */

/* The voids of n balls, from the adapter's full mode (lean: its lean
 * mode). */
static mm_voids *voids_mode(size_t n, const double *xyz, const double *r,
                            int lean)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    mm_err err;
    int rc = mm_alpha_create_flags(n, xyz, r, lean ? MM_ALPHA_LEAN : 0, &a,
                                   &err);
    if (rc == MM_OK)
        rc = mm_topology_compute(a, &t, &err);
    if (rc == MM_OK)
        rc = mm_voids_compute(a, t, &v, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc == MM_OK ? "" : err.msg);
    mm_topology_free(t);
    mm_alpha_free(a);
    return v;
}

static mm_voids *voids_of(size_t n, const double *xyz, const double *r)
{
    return voids_mode(n, xyz, r, 0);
}

static double rel(double got, double want)
{
    return fabs(got - want) / want;
}

static void test_shell(void)
{
    double br = shapes_shell(NSHELL, RSHELL, C1, P, R), area, vol;
    arc_reference(NSHELL, P, R, C1, RSHELL, &area, &vol);
    double grid = grid_reference(NSHELL, P, R, C1, RSHELL, 0.08);
    CHECK_MSG(rel(grid, vol) < 0.005, "references disagree: %g vs %g", grid,
              vol);
    mm_voids *v = voids_of(NSHELL, P, R);
    if (!v)
        return;
    CHECK_INT(v->n, 1);
    if (v->n == 1) {
        const mm_void *w = &v->voids[0];
        fprintf(stderr, "shell: volume %.4f (arcs %.4f, grid %.4f), area "
                "%.4f (arcs %.4f), clearance %.4f (%.4f)\n", w->volume, vol,
                grid, w->area, area, w->clearance, RSHELL - br);
        CHECK_MSG(rel(w->volume, vol) < 0.01, "volume %g vs %g", w->volume,
                  vol);
        CHECK_MSG(rel(w->volume, grid) < 0.01, "volume %g vs grid %g",
                  w->volume, grid);
        CHECK_MSG(rel(w->area, area) < 0.01, "area %g vs %g", w->area, area);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(w->centre[k], C1[k], 0.02);
        CHECK_NEAR(w->clearance, RSHELL - br, 0.01);
        CHECK(mm_void_probe_fits(w, RSHELL - br - 0.05));
        CHECK(!mm_void_probe_fits(w, RSHELL - br + 0.05));
        CHECK_INT(w->n_lining, NSHELL);
        CHECK_INT(w->lining[0], 0);
        CHECK_INT(w->lining[w->n_lining - 1], NSHELL - 1);
    }
    mm_voids_free(v);
}

/* A free ball inside the cavity: the void is a spherical layer, its volume
 * that of the cavity less the ball's, its area more by the ball's. */
static void test_shell_with_core(void)
{
    double area, vol, core = 2.0;
    shapes_shell(NSHELL, RSHELL, C1, P, R);
    arc_reference(NSHELL, P, R, C1, RSHELL, &area, &vol);
    memcpy(P + 3 * NSHELL, C1, sizeof C1);
    R[NSHELL] = core;
    vol -= 4.0 / 3.0 * SHAPES_PI * core * core * core;
    area += 4 * SHAPES_PI * core * core;
    mm_voids *v = voids_of(NSHELL + 1, P, R);
    if (!v)
        return;
    CHECK_INT(v->n, 1);
    if (v->n == 1) {
        CHECK_MSG(rel(v->voids[0].volume, vol) < 0.01, "volume %g vs %g",
                  v->voids[0].volume, vol);
        CHECK_MSG(rel(v->voids[0].area, area) < 0.01, "area %g vs %g",
                  v->voids[0].area, area);
        CHECK_INT(v->voids[0].n_lining, NSHELL + 1);
        /* the widest free ball sits midway between core and wall */
        CHECK(v->voids[0].clearance > 0.4 * (RSHELL - R[0] - core));
    }
    mm_voids_free(v);
}

static void test_two_shells(void)
{
    double c2[3] = {40, 1, 2}, a1, v1, a2, v2;
    shapes_shell(NSHELL, RSHELL, C1, P, R);
    shapes_shell(150, 4.5, c2, P + 3 * NSHELL, R + NSHELL);
    arc_reference(NSHELL, P, R, C1, RSHELL, &a1, &v1);
    arc_reference(150, P + 3 * NSHELL, R + NSHELL, c2, 4.5, &a2, &v2);
    mm_voids *v = voids_of(NSHELL + 150, P, R);
    if (!v)
        return;
    CHECK_INT(v->n, 2);
    if (v->n == 2) { /* void 0 is lined by the lower sphere indices */
        CHECK_MSG(rel(v->voids[0].volume, v1) < 0.01, "%g vs %g",
                  v->voids[0].volume, v1);
        CHECK_MSG(rel(v->voids[1].volume, v2) < 0.01, "%g vs %g",
                  v->voids[1].volume, v2);
        CHECK_INT(v->voids[1].lining[0], NSHELL);
        CHECK_NEAR(v->voids[1].centre[0], c2[0], 0.02);
    }
    mm_voids_free(v);
}

/* Whether p is in the tetrahedron q (12 doubles), by orientations. */
static int in_tet(const double *q, const double *p)
{
    double pt[12];
    double o = shapes_orient(q, q + 3, q + 6, q + 9);
    for (int m = 0; m < 4; m++) {
        memcpy(pt, q, sizeof pt);
        memcpy(pt + 3 * m, p, 3 * sizeof *p);
        if (o * shapes_orient(pt, pt + 3, pt + 6, pt + 9) < 0)
            return 0;
    }
    return 1;
}

/* The empty volume of void k, by brute force: lattice points of step h in
 * its cells and outside every ball. */
static double lattice_volume(const mm_alpha_view *av, const mm_topology *t,
                             size_t k, double h)
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL,
                                                            -HUGE_VAL,
                                                            -HUGE_VAL};
    size_t c0 = t->void_start[k], c1 = t->void_start[k + 1], count = 0;
    for (size_t i = c0; i < c1; i++)
        for (int m = 0; m < 4; m++)
            for (int a = 0; a < 3; a++) {
                double x = av->xyz[3 * av->cells[4 * t->void_cells[i] + m] + a];
                lo[a] = fmin(lo[a], x);
                hi[a] = fmax(hi[a], x);
            }
    for (double x = lo[0] + h / 2; x < hi[0]; x += h)
        for (double y = lo[1] + h / 2; y < hi[1]; y += h)
            for (double z = lo[2] + h / 2; z < hi[2]; z += h) {
                double p[3] = {x, y, z}, q[12];
                size_t b = 0;
                while (b < av->n_spheres &&
                       shapes_dist2(p, av->xyz + 3 * b) >= av->r[b] * av->r[b])
                    b++;
                if (b < av->n_spheres)
                    continue;
                for (size_t i = c0; i < c1; i++) {
                    for (int m = 0; m < 4; m++)
                        memcpy(q + 3 * m,
                               av->xyz + 3 * av->cells[4 * t->void_cells[i] + m],
                               3 * sizeof *q);
                    if (in_tet(q, p)) {
                        count++;
                        break;
                    }
                }
            }
    return (double)count * h * h * h;
}

/* An irregular cluster: a jittered lattice ball of unequal spheres (like
 * atoms) with a hole cut in the middle and three vacancies.  Each void the
 * lattice can afford (the big hole) against a brute-force lattice, and the
 * lean and full modes of the adapter give the same voids bit for bit. */
static size_t irregular_cluster(void)
{
    static const double holes[4][4] = {{2.9, 0, 0, 0.8}, {-2.9, 1.45, 0, 0.8},
                                       {0, -2.9, 1.45, 0.8}, {0, 0, 0, 2.3}};
    size_t n0 = shapes_blob(6.5, 1.45, 0.2, C1, 1000, P, R), n = 0;
    for (size_t i = 0; i < n0; i++) {
        int drop = 0;
        for (int h = 0; h < 4; h++) {
            double q[3] = {C1[0] + holes[h][0], C1[1] + holes[h][1],
                           C1[2] + holes[h][2]};
            drop |= shapes_dist2(P + 3 * i, q) < holes[h][3] * holes[h][3];
        }
        if (drop)
            continue;
        memmove(P + 3 * n, P + 3 * i, 3 * sizeof *P);
        R[n++] = 1.45 * (0.9 + 0.05 * (double)(i % 7) / 6);
    }
    return n;
}

static void compare_irregular(const mm_alpha *a, const mm_topology *t,
                              const mm_voids *v, const mm_voids *lean)
{
    mm_alpha_view av;
    mm_alpha_get_view(a, &av);
    size_t checked = 0;
    CHECK(v->n >= 4);
    CHECK_INT(lean->n, v->n);
    for (size_t k = 0; k < v->n && k < lean->n; k++) {
        const mm_void *w = &v->voids[k];
        CHECK(!memcmp(&w->volume, &lean->voids[k].volume, sizeof w->volume));
        CHECK(!memcmp(&w->area, &lean->voids[k].area, sizeof w->area));
        CHECK(!memcmp(w->centre, lean->voids[k].centre, sizeof w->centre));
        if (w->volume < 1)
            continue; /* a fine enough lattice would take too long */
        double h = cbrt(w->volume / 20000), ref = lattice_volume(&av, t, k, h);
        fprintf(stderr, "irregular void %zu: volume %.5f, lattice %.5f (h %.4f)\n",
                k, w->volume, ref, h);
        CHECK_MSG(rel(w->volume, ref) < 0.01, "void %zu: %g vs lattice %g", k,
                  w->volume, ref);
        checked++;
    }
    CHECK(checked >= 1);
}

static void test_irregular(void)
{
    size_t n = irregular_cluster();
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL, *lean = voids_mode(n, P, R, 1);
    mm_err err;
    int rc = mm_alpha_create(n, P, R, &a, &err);
    rc = rc ? rc : mm_topology_compute(a, &t, &err);
    rc = rc ? rc : mm_voids_compute(a, t, &v, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc ? err.msg : "");
    if (rc == MM_OK && lean)
        compare_irregular(a, t, v, lean);
    mm_voids_free(v);
    mm_voids_free(lean);
    mm_topology_free(t);
    mm_alpha_free(a);
}

/* The exact lattice (no jitter: every cell has cospherical neighbours,
 * the triangulation's degenerate case) with equal balls and a hole cut in
 * the middle: one void, its volume against a brute-force count of the
 * empty points near the centre, the same from both adapter modes. */
static void test_degenerate_lattice(void)
{
    size_t n0 = shapes_blob(6.5, 1.45, 0.0, C1, 1000, P, R), n = 0;
    for (size_t i = 0; i < n0; i++) {
        if (shapes_dist2(P + 3 * i, C1) < 2.3 * 2.3)
            continue;
        memmove(P + 3 * n, P + 3 * i, 3 * sizeof *P);
        R[n++] = 1.45 * 0.9;
    }
    mm_voids *v = voids_of(n, P, R), *lean = voids_mode(n, P, R, 1);
    double h = 0.04, count = 0;
    for (double x = -3 + h / 2; x < 3; x += h)
        for (double y = -3 + h / 2; y < 3; y += h)
            for (double z = -3 + h / 2; z < 3; z += h) {
                double p[3] = {C1[0] + x, C1[1] + y, C1[2] + z};
                size_t b = 0;
                while (b < n && shapes_dist2(p, P + 3 * b) >= R[b] * R[b])
                    b++;
                count += b == n && x * x + y * y + z * z < 9;
            }
    double ref = count * h * h * h;
    CHECK(v && lean && v->n == 1 && lean->n == 1);
    if (v && lean && v->n == 1 && lean->n == 1) {
        fprintf(stderr, "lattice hole: volume %.4f, brute force %.4f\n", v->voids[0].volume, ref);
        CHECK_MSG(rel(v->voids[0].volume, ref) < 0.01, "%g vs %g", v->voids[0].volume, ref);
        CHECK(!memcmp(&v->voids[0].volume, &lean->voids[0].volume, sizeof(double)));
    }
    mm_voids_free(v);
    mm_voids_free(lean);
}

static void test_no_void(void)
{
    size_t n = shapes_blob(3, 1, 0.01, C1, 1000, P, R);
    mm_voids *v = voids_of(n, P, R);
    CHECK(v != NULL);
    if (v)
        CHECK_INT(v->n, 0);
    mm_voids_free(v);
    v = voids_of(0, P, R);
    CHECK(v && v->n == 0);
    mm_voids_free(v);
}

static void test_deterministic(void)
{
    shapes_shell(NSHELL, RSHELL, C1, P, R);
    memcpy(P + 3 * NSHELL, C1, sizeof C1);
    R[NSHELL] = 2;
    mm_voids *v1 = voids_of(NSHELL + 1, P, R);
    mm_voids *v2 = voids_of(NSHELL + 1, P, R);
    if (v1 && v2 && v1->n == v2->n && v1->n > 0) {
        const mm_void *a = &v1->voids[0], *b = &v2->voids[0];
        CHECK(!memcmp(&a->volume, &b->volume, sizeof a->volume));
        CHECK(!memcmp(&a->area, &b->area, sizeof a->area));
        CHECK(!memcmp(a->centre, b->centre, sizeof a->centre));
        CHECK(!memcmp(&a->clearance, &b->clearance, sizeof a->clearance));
        CHECK_INT(a->n_lining, b->n_lining);
    }
    CHECK(v1 && v2 && v1->n == 1);
    mm_voids_free(v1);
    mm_voids_free(v2);
}

/* Four shells' voids (with the MS measures of a 0.5 Å probe), measured on
 * one thread and on two (core/voids.c spreads the voids over OpenMP's
 * threads from 256 void cells): the same bytes, void by void. */
static mm_voids *voids_threads(size_t n, int threads)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    mm_err err;
    omp_set_num_threads(threads);
    int rc = mm_alpha_create(n, P, R, &a, &err);
    if (rc == MM_OK)
        rc = mm_topology_compute(a, &t, &err);
    if (rc == MM_OK)
        rc = mm_voids_compute_probe(a, t, 0.5, &v, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc == MM_OK ? "" : err.msg);
    mm_topology_free(t);
    mm_alpha_free(a);
    return v;
}

static void test_threads(void)
{
    for (int k = 0; k < 4; k++) {
        double c[3] = {40.0 * k, 3.0 * k, -2.0 * k};
        shapes_shell(NSHELL, RSHELL - 0.5 * k, c, P + 3 * NSHELL * k, R + NSHELL * k);
    }
    mm_voids *one = voids_threads(4 * NSHELL, 1), *two = voids_threads(4 * NSHELL, 2);
    omp_set_num_threads(1);
    CHECK(one && two && one->n == 4 && two->n == 4);
    size_t cells = 0;
    for (size_t k = 0; one && two && k < one->n && k < two->n; k++) {
        const mm_void *a = &one->voids[k], *b = &two->voids[k];
        cells += a->n_cells;
        CHECK(!memcmp(&a->volume, &b->volume, sizeof a->volume));
        CHECK(!memcmp(&a->area, &b->area, sizeof a->area));
        CHECK(!memcmp(&a->ms_volume, &b->ms_volume, sizeof a->ms_volume));
        CHECK(!memcmp(&a->ms_area, &b->ms_area, sizeof a->ms_area));
        CHECK(!memcmp(a->centre, b->centre, sizeof a->centre));
        CHECK(!memcmp(&a->clearance, &b->clearance, sizeof a->clearance));
        CHECK_INT(a->n_lining, b->n_lining);
        CHECK(a->n_lining == b->n_lining &&
              !memcmp(a->lining, b->lining, a->n_lining * sizeof *a->lining));
    }
    CHECK_MSG(cells >= 256, "only %zu void cells: the voids stay on one thread", cells);
    mm_voids_free(one);
    mm_voids_free(two);
}

static void test_errors(void)
{
    double p[3] = {0, 0, 0}, r = 1;
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_alpha *shell = NULL;
    mm_voids *v = NULL;
    mm_err err;
    shapes_shell(NSHELL, RSHELL, C1, P, R);
    /* a topology with a void, handed over with a shape that has no cells */
    if (mm_alpha_create(1, p, &r, &a, &err) == MM_OK &&
        mm_alpha_create(NSHELL, P, R, &shell, &err) == MM_OK &&
        mm_topology_compute(shell, &t, &err) == MM_OK) {
        CHECK_INT(mm_voids_compute(a, t, &v, &err), MM_EINVAL);
        CHECK(v == NULL);
    }
    mm_topology_free(t);
    mm_alpha_free(a);
    mm_alpha_free(shell);
    mm_voids_free(NULL);
}

int main(void)
{
    RUN(test_shell);
    RUN(test_shell_with_core);
    RUN(test_two_shells);
    RUN(test_irregular);
    RUN(test_degenerate_lattice);
    RUN(test_no_void);
    RUN(test_deterministic);
    RUN(test_errors);
    RUN(test_threads);
    return check_report();
}
