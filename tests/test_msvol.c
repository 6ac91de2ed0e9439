/* tests/test_msvol.c — the molecular-surface volume and area (core/msvol)
 * on shapes with analytic answers:
 *   - probe 0: MS = SA, bit for bit;
 *   - a vanishing void in a regular tetrahedron of four balls: the swept
 *     space holds a probe ball and lies in the ball of radius probe + the
 *     void's reach (V lies in the hull of its corners, the points where
 *     three spheres meet), so 4/3 π p³ <= MS <= 4/3 π (p + δ)³;
 *   - a hollow shell of 4000 large balls: the swept space is the ball of
 *     radius Rs − r up to the shell's bumps (0.2%), its area the sphere's;
 *   - the same set of cells through mm_msvol_cells and mm_voids_compute_probe;
 *   - bad probes.
 */
#include <math.h>
#include <stdlib.h>

#include "core/msvol.h"
#include "core/voids.h"

#include "tests/check.h"

#define PI 3.14159265358979323846
#define NBIG 4000

static double P[3 * NBIG], R[NBIG];

/* Voids of n spheres at probe p (radii already include it). */
static int voids_of(size_t n, double p, mm_alpha **a, mm_topology **t, mm_voids **v)
{
    mm_err err;
    int rc = mm_alpha_create(n, P, R, a, &err);
    rc = rc ? rc : mm_topology_compute(*a, t, &err);
    rc = rc ? rc : mm_voids_compute_probe(*a, *t, p, v, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc ? err.msg : "");
    return rc;
}

static void free_all(mm_alpha *a, mm_topology *t, mm_voids *v)
{
    mm_voids_free(v);
    mm_topology_free(t);
    mm_alpha_free(a);
}

/* Corners of a regular tetrahedron at distance L from the origin, balls of
 * SA radius Rsa. */
static void tetrahedron(double L, double Rsa)
{
    static const double c[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    for (int i = 0; i < 4; i++) {
        for (int k = 0; k < 3; k++)
            P[3 * i + k] = L * c[i][k] / sqrt(3.0);
        R[i] = Rsa;
    }
}

static void test_vanishing_void(void)
{
    const double L = 3.2, p = 1.4, Rsa = 3.199;
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    tetrahedron(L, Rsa);
    CHECK_INT((int)(voids_of(4, p, &a, &t, &v) == MM_OK ? v->n : 0), 1);
    if (v && v->n == 1) {
        /* the corners: over each face centre (L/3 from the origin), at the
         * height h of the triple point above the face */
        double edge = L * sqrt(8.0 / 3.0), h = sqrt(Rsa * Rsa - edge * edge / 3);
        double delta = L / 3 - h, lo = 4 * PI * p * p * p / 3;
        double hi = 4 * PI * pow(p + delta, 3) / 3;
        const mm_void *w = &v->voids[0];
        fprintf(stderr, "vanishing void: SA %.3g, MS %.6f in [%.6f, %.6f], MS area %.4f "
                "(probe sphere %.4f)\n", w->volume, w->ms_volume, lo, hi, w->ms_area,
                4 * PI * p * p);
        CHECK_MSG(w->ms_volume >= lo * (1 - 1e-9) && w->ms_volume <= hi,
                  "MS %g outside [%g, %g]", w->ms_volume, lo, hi);
        CHECK_MSG(w->ms_area >= 4 * PI * p * p * (1 - 1e-9) &&
                  w->ms_area <= 4 * PI * (p + delta) * (p + delta) * 1.01,
                  "MS area %g", w->ms_area);
        CHECK(w->ms_singular <= 4); /* the four wedges reach through their faces */
    }
    free_all(a, t, v);
}

/* Fibonacci points on a sphere of radius rs. */
static void shell(size_t n, double rs, double r)
{
    for (size_t i = 0; i < n; i++) {
        double k = (double)i + 0.5, phi = acos(1 - 2 * k / (double)n);
        double th = PI * (1 + sqrt(5.0)) * k;
        P[3 * i] = rs * cos(th) * sin(phi);
        P[3 * i + 1] = rs * sin(th) * sin(phi);
        P[3 * i + 2] = rs * cos(phi);
        R[i] = r;
    }
}

static void test_shell(void)
{
    const double rs = 25, r = 18, p = 1.4;
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    mm_err err;
    shell(NBIG, rs, r + p);
    CHECK_INT((int)(voids_of(NBIG, p, &a, &t, &v) == MM_OK ? v->n : 0), 1);
    if (v && v->n == 1) {
        const mm_void *w = &v->voids[0];
        double ball = 4 * PI * pow(rs - r, 3) / 3, sph = 4 * PI * (rs - r) * (rs - r);
        fprintf(stderr, "shell: MS %.4f (ball %.4f), MS area %.4f (sphere %.4f)\n",
                w->ms_volume, ball, w->ms_area, sph);
        CHECK_MSG(fabs(w->ms_volume / ball - 1) < 0.002, "MS %g vs %g", w->ms_volume, ball);
        CHECK_MSG(fabs(w->ms_area / sph - 1) < 0.002, "MS area %g vs %g", w->ms_area, sph);
        CHECK(w->ms_volume > w->volume);
        double vol, area;
        size_t ns;
        const size_t *cells = t->void_cells + t->void_start[0];
        size_t nc = t->void_start[1] - t->void_start[0];
        CHECK_INT(mm_msvol_cells(a, cells, nc, p, &vol, &area, &ns, &err), MM_OK);
        CHECK(vol == w->ms_volume && area == w->ms_area && ns == w->ms_singular);
        CHECK_INT(mm_msvol_cells(a, cells, nc, -1, &vol, &area, NULL, &err), MM_EINVAL);
        CHECK_INT(mm_msvol_cells(a, cells, nc, NAN, &vol, &area, NULL, &err), MM_EINVAL);
        CHECK_INT(mm_msvol_cells(a, cells, nc, r + p + 1, &vol, &area, NULL, &err), MM_EINVAL);
    }
    free_all(a, t, v);
}

static void test_probe_zero(void)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    shell(400, 6, 1.7);
    if (voids_of(400, 0, &a, &t, &v) == MM_OK) {
        CHECK(v->n >= 1);
        for (size_t k = 0; k < v->n; k++)
            CHECK(v->voids[k].ms_volume == v->voids[k].volume &&
                  v->voids[k].ms_area == v->voids[k].area);
    }
    free_all(a, t, v);
}

int main(void)
{
    RUN(test_vanishing_void);
    RUN(test_shell);
    RUN(test_probe_zero);
    return check_report();
}
