/* tests/test_tunnels.c — tunnels (core/tunnels) on shapes with known
 * answers:
 *   - a bracelet: two rings of N equal balls (radius r) on circles of
 *     radius R at z = ±h.  Any loop through the hole crosses the plane
 *     z = h inside the upper ring, where no point is farther than R from
 *     every upper centre (the ring's centre is the farthest), and the axis
 *     reaches R at (0, 0, ±h): the bottleneck is exactly R − r, and the ball
 *     there touches exactly the N balls of one ring.  The ring is closed
 *     (a tunnel at all) only while 2 R sin(π/N) < 2 (r + p).
 *   - an open nanotube (core/build): one tunnel along its axis, openings
 *     at its two ends, length about the tube's.
 *   - a hollow shell: with one hole it has no tunnel (a pocket), with two
 *     opposite holes one, entering by one and leaving by the other.
 *   - unequal random balls and 1ATP: the number of tunnels equals β1 of
 *     the inflated union from mm_topology (Euler characteristic and
 *     components, an independent computation), every tunnel's bottleneck
 *     is at least the probe, and its centreline is at least that wide.
 *   - mm_tunnels_find_alpha (on a triangulation the caller has) against
 *     mm_tunnels_find_inflated, bit for bit.
 */
#include "core/alpha.h"
#include "core/build.h"
#include "core/mol.h"
#include "core/topology.h"
#include "core/tunnels.h"
#include "formats/read.h"

#include "tests/check.h"
#include "tests/topology_shapes.h"

#define NRING 24

static double P[3 * 4000], R[4000];

static size_t bracelet(double rr, double br, double h)
{
    for (int k = 0; k < 2 * NRING; k++) {
        double a = 2 * SHAPES_PI * (k % NRING) / NRING;
        P[3 * k] = rr * cos(a);
        P[3 * k + 1] = rr * sin(a);
        P[3 * k + 2] = k < NRING ? h : -h;
        R[k] = br;
    }
    return 2 * NRING;
}

static mm_tunnels *find(size_t n, double probe, double tol)
{
    mm_tunnels_opts o;
    mm_tunnels *t = NULL;
    mm_err err;
    mm_tunnels_opts_default(&o);
    o.probe = probe;
    o.ring_tol = tol;
    int rc = mm_tunnels_find(n, P, R, &o, &t, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc ? err.msg : "");
    return t;
}

/* Every tunnel at least as wide as the probe, along its whole centreline. */
static void check_widths(const mm_tunnels *t)
{
    for (size_t i = 0; i < t->n; i++) {
        const mm_tunnel *u = &t->t[i];
        double lo = INFINITY;
        CHECK(u->bottleneck >= t->probe - 1e-9);
        for (size_t k = 0; k < u->n_path; k++)
            lo = fmin(lo, u->path_radius[k]);
        CHECK_MSG(lo >= u->bottleneck - 1e-9, "path %.6f < bottleneck %.6f", lo,
                  u->bottleneck);
        if (i)
            CHECK(u->bottleneck <= t->t[i - 1].bottleneck);
    }
}

static void test_bracelet(void)
{
    const double rr = 6.0, br = 1.6, h = 1.0;
    size_t n = bracelet(rr, br, h);
    mm_tunnels *t = find(n, 1.4, 1e-6);
    if (!t)
        return;
    CHECK_INT(t->beta1, 1);
    CHECK_INT(t->n, 1);
    if (t->n == 1) {
        const mm_tunnel *u = &t->t[0];
        CHECK_NEAR(u->bottleneck, rr - br, 1e-6);
        CHECK_NEAR(fabs(u->bottleneck_xyz[2]), h, 1e-6);
        CHECK_NEAR(hypot(u->bottleneck_xyz[0], u->bottleneck_xyz[1]), 0, 1e-6);
        CHECK_INT(u->n_ring, NRING);
        int same = 1;
        for (size_t k = 0; k < u->n_ring; k++)
            same &= (u->ring[k] < NRING) == (u->ring[0] < NRING);
        CHECK(same);
        CHECK_INT(u->n_openings, 2);
        CHECK(u->opening_xyz[0][2] * u->opening_xyz[1][2] < 0);
        check_widths(t);
    }
    mm_tunnels_free(t);
    /* Just below and above the bottleneck. */
    t = find(n, rr - br - 1e-4, 1e-6);
    CHECK(t && t->n == 1 && t->beta1 == 1);
    mm_tunnels_free(t);
    t = find(n, rr - br + 1e-4, 1e-6);
    CHECK(t && t->n == 0 && t->beta1 == 0);
    mm_tunnels_free(t);
}

/* The ring opens between neighbours when 2 R sin(π/N) > 2 (r + p) (the
 * rings are close, so that the squares of four between them stay shut). */
static void test_bracelet_gaps(void)
{
    const double rr = 6.0, h = 0.2, gap = rr * sin(SHAPES_PI / NRING);
    size_t n = bracelet(rr, gap - 0.05, h);
    mm_tunnels *t = find(n, 0.0, 1e-6);
    CHECK(t && t->n == 0 && t->beta1 == 0);
    mm_tunnels_free(t);
    t = find(n, 0.1, 1e-6);
    CHECK_MSG(t && t->n == 1 && t->beta1 == 1, "%zu tunnels, beta1 %ld", t ? t->n : 0,
              t ? t->beta1 : -1);
    if (t && t->n == 1)
        CHECK_NEAR(t->t[0].bottleneck, rr - (gap - 0.05), 1e-6);
    mm_tunnels_free(t);
}

static void test_nanotube(void)
{
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_build_nanotube(6, 6, 15.0, &m, &err) == MM_OK);
    if (!m)
        return;
    double zlo = INFINITY, zhi = -INFINITY, rho = 0;
    for (size_t i = 0; i < m->natoms; i++) {
        memcpy(P + 3 * i, m->atoms[i].xyz, sizeof m->atoms[i].xyz);
        R[i] = 1.7;
        zlo = fmin(zlo, P[3 * i + 2]);
        zhi = fmax(zhi, P[3 * i + 2]);
        rho += hypot(P[3 * i], P[3 * i + 1]) / (double)m->natoms;
    }
    mm_tunnels *t = find(m->natoms, 1.4, 1.0);
    CHECK(t && t->n == 1 && t->beta1 == 1);
    if (t && t->n == 1) {
        const mm_tunnel *u = &t->t[0];
        fprintf(stderr, "    cnt66: bottleneck %.4f (tube radius %.4f - 1.7), length %.3f"
                " (tube %.3f), %zu path points, %zu lining\n",
                u->bottleneck, rho, u->length, zhi - zlo, u->n_path, u->n_lining);
        if (getenv("TUNNEL_DUMP"))
            for (size_t k = 0; k < u->n_path; k++)
                fprintf(stderr, "      %8.3f %8.3f %8.3f  %.3f\n", u->path_xyz[3 * k],
                        u->path_xyz[3 * k + 1], u->path_xyz[3 * k + 2], u->path_radius[k]);
        CHECK(u->bottleneck < rho - 1.7 + 1e-9 && u->bottleneck > rho - 1.7 - 0.5);
        CHECK(u->length > zhi - zlo - 0.5 && u->length < zhi - zlo + 2.0);
        CHECK_INT(u->n_openings, 2);
        double z0 = u->opening_xyz[0][2], z1 = u->opening_xyz[1][2];
        CHECK_NEAR(fmin(z0, z1), zlo, 0.5);
        CHECK_NEAR(fmax(z0, z1), zhi, 0.5);
        check_widths(t);
    }
    mm_tunnels_free(t);
    mm_mol_free(m);
}

/* A shell of nshell balls with caps removed (within angle cap of +z, and of
 * −z when two); returns the count kept. */
static size_t holed_shell(size_t nshell, double rad, double cap, int two)
{
    static double all[3 * 4000];
    const double c[3] = {0, 0, 0};
    size_t n = 0;
    shapes_fibonacci(nshell, rad, c, all);
    for (size_t i = 0; i < nshell; i++) {
        double z = all[3 * i + 2] / rad;
        if (z > cos(cap) || (two && z < -cos(cap)))
            continue;
        memcpy(P + 3 * n, all + 3 * i, 3 * sizeof *P);
        R[n++] = 1.6;
    }
    return n;
}

static void test_shell(void)
{
    size_t n = holed_shell(600, 12.0, 0.45, 0);
    mm_tunnels *t = find(n, 1.4, 1.0);
    CHECK(t && t->n == 0 && t->beta1 == 0);
    mm_tunnels_free(t);
    n = holed_shell(600, 12.0, 0.45, 1);
    t = find(n, 1.4, 1.0);
    CHECK(t && t->n == 1 && t->beta1 == 1);
    if (t && t->n == 1) {
        const mm_tunnel *u = &t->t[0];
        fprintf(stderr, "    shell: bottleneck %.4f, length %.3f, openings z %.3f %.3f\n",
                u->bottleneck, u->length, u->opening_xyz[0][2], u->opening_xyz[1][2]);
        CHECK(u->n_openings == 2 && u->opening_xyz[0][2] * u->opening_xyz[1][2] < 0);
        CHECK_NEAR(u->length, fabs(u->opening_xyz[0][2] - u->opening_xyz[1][2]), 0.5);
        CHECK(u->bottleneck > 1.4 && u->bottleneck < 12.0 * sin(0.6) - 1.6);
        check_widths(t);
    }
    mm_tunnels_free(t);
}

/* Unequal random balls: counts against mm_topology at several probes. */
static void test_random_counts(void)
{
    unsigned s = 12345u;
    size_t n = 1500;
    for (size_t i = 0; i < 3 * n; i++) {
        s = s * 1103515245u + 12345u;
        P[i] = 20.0 * (double)(s >> 8) / (double)(1u << 24);
    }
    for (size_t i = 0; i < n; i++) {
        s = s * 1103515245u + 12345u;
        R[i] = 0.8 + 1.0 * (double)(s >> 8) / (double)(1u << 24);
    }
    static const double probes[] = {0.0, 0.3, 0.6, 1.0};
    for (size_t k = 0; k < sizeof probes / sizeof *probes; k++) {
        mm_tunnels *t = find(n, probes[k], 1.0);
        if (!t)
            continue;
        CHECK_MSG((long)t->n == t->beta1, "probe %.1f: %zu tunnels, beta1 %ld", probes[k], t->n,
                  t->beta1);
        check_widths(t);
        mm_tunnels_free(t);
    }
}

static void test_1atp(void)
{
    const char *path = check_data("pdb/1ATP.pdb");
    mm_mol *m = NULL;
    mm_err err;
    if (mm_read(path, NULL, &m, &err) != MM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    size_t n = 0;
    for (size_t i = 0; i < m->natoms && n < 4000; i++) {
        const mm_atom *a = &m->atoms[i];
        if (mm_mol_is_water(a->resname) || !strcmp(a->element, "H"))
            continue;
        memcpy(P + 3 * n, a->xyz, sizeof a->xyz);
        R[n++] = 1.7;
    }
    /* At 1.0 some tunnels sit behind mouths narrower than their bottleneck
     * (they have no channel from the bulk; before the fallback to the loop
     * through their own cell, this failed with MM_EINTERNAL). */
    static const double probes[] = {1.0, 1.4};
    for (size_t k = 0; k < 2; k++) {
        mm_tunnels *t = find(n, probes[k], 1.0);
        CHECK(t != NULL);
        if (!t)
            continue;
        size_t inner = 0;
        CHECK_MSG((long)t->n == t->beta1, "%zu tunnels, beta1 %ld", t->n, t->beta1);
        check_widths(t);
        for (size_t i = 0; i < t->n; i++)
            inner += t->t[i].n_openings == 0;
        fprintf(stderr, "    1ATP (%zu atoms, r 1.7): %zu tunnels at %.1f, %zu without openings\n",
                n, t->n, probes[k], inner);
        mm_tunnels_free(t);
    }
    mm_mol_free(m);
}

/* Two results field by field, arrays bit for bit. */
static void check_same(const mm_tunnels *a, const mm_tunnels *b)
{
    CHECK_INT(a->n, b->n);
    CHECK(a->beta1 == b->beta1 && a->probe == b->probe);
    for (size_t i = 0; i < a->n && a->n == b->n; i++) {
        const mm_tunnel *u = &a->t[i], *w = &b->t[i];
        CHECK(u->bottleneck == w->bottleneck && u->length == w->length
              && u->n_openings == w->n_openings
              && !memcmp(u->bottleneck_xyz, w->bottleneck_xyz, sizeof u->bottleneck_xyz)
              && !memcmp(u->opening_xyz, w->opening_xyz, sizeof u->opening_xyz));
        CHECK(u->n_path == w->n_path && u->n_lining == w->n_lining && u->n_ring == w->n_ring);
        if (u->n_path == w->n_path && u->n_lining == w->n_lining && u->n_ring == w->n_ring)
            CHECK(!memcmp(u->path_xyz, w->path_xyz, 3 * u->n_path * sizeof(double))
                  && !memcmp(u->path_radius, w->path_radius, u->n_path * sizeof(double))
                  && !memcmp(u->lining, w->lining, u->n_lining * sizeof(size_t))
                  && !memcmp(u->ring, w->ring, u->n_ring * sizeof(size_t)));
    }
}

/* mm_tunnels_find_alpha on the caller's triangulation gives
 * mm_tunnels_find_inflated's result bit for bit, also at a probe where
 * some radii do not come back from (r - p) + p (its own triangulation
 * then); a lean shape or one of other arrays is refused. */
static void test_shared_alpha(void)
{
    static double Ri[1500];
    unsigned s = 777u;
    size_t n = 1500;
    for (size_t i = 0; i < 3 * n; i++) {
        s = s * 1103515245u + 12345u;
        P[i] = 20.0 * (double)(s >> 8) / (double)(1u << 24);
    }
    /* First radii as the atom policy makes them (atom + probe, which
     * round-trip), then radii of 0.8-1.0 at probe 0.3, some of which do
     * not (r - 0.3 is rounded, and adding 0.3 back may round away from r). */
    static const double probes[] = {0.6, 0.3};
    for (size_t k = 0; k < 2; k++) {
        size_t lossy = 0;
        for (size_t i = 0; i < n; i++) {
            s = s * 1103515245u + 12345u;
            Ri[i] = 0.8 + 1.0 * (double)(s >> 8) / (double)(1u << 24);
            Ri[i] = k == 0 ? Ri[i] + probes[k] : 0.8 + (Ri[i] - 0.8) / 5;
            lossy += (Ri[i] - probes[k]) + probes[k] != Ri[i];
        }
        mm_spheres sp = {n, P, Ri, NULL};
        mm_tunnels_opts o;
        mm_tunnels *t1 = NULL, *t2 = NULL;
        mm_alpha *a = NULL;
        mm_topology *topo = NULL;
        mm_err err;
        mm_tunnels_opts_default(&o);
        o.probe = probes[k];
        CHECK_INT(mm_alpha_create(n, P, Ri, &a, &err), MM_OK);
        CHECK_INT(mm_topology_compute(a, &topo, &err), MM_OK);
        CHECK_INT(mm_tunnels_find_inflated(&sp, &o, &t1, &err), MM_OK);
        CHECK_INT(mm_tunnels_find_alpha(&sp, a, topo, &o, &t2, &err), MM_OK);
        fprintf(stderr, "    probe %.1f: %zu tunnels, %zu radii not round-tripping\n",
                probes[k], t1 ? t1->n : 0, lossy);
        if (t1 && t2)
            check_same(t1, t2);
        mm_tunnels_free(t1);
        mm_tunnels_free(t2);
        mm_alpha_free(a);
        a = NULL;
        t2 = NULL;
        CHECK_INT(mm_alpha_create_flags(n, P, Ri, MM_ALPHA_LEAN, &a, &err), MM_OK);
        CHECK_INT(mm_tunnels_find_alpha(&sp, a, topo, &o, &t2, &err), MM_EINVAL);
        CHECK(t2 == NULL);
        mm_alpha_free(a);
        mm_topology_free(topo);
    }
}

/* One planar ring: β1 = 1, but no cells to walk (unresolved). */
static void test_planar(void)
{
    size_t n = bracelet(6.0, 1.6, 0.0) / 2;
    mm_tunnels *t = find(n, 1.4, 1.0);
    CHECK(t && t->beta1 == 1 && t->n == 0);
    mm_tunnels_free(t);
}

static void test_errors(void)
{
    mm_tunnels_opts o;
    mm_tunnels *t = NULL;
    mm_err err;
    mm_tunnels_opts_default(&o);
    o.probe = -1;
    CHECK_INT(mm_tunnels_find(0, P, R, &o, &t, &err), MM_EINVAL);
    CHECK(t == NULL);
    mm_tunnels_opts_default(&o);
    CHECK_INT(mm_tunnels_find(0, P, R, &o, &t, &err), MM_OK);
    CHECK(t && t->n == 0);
    mm_tunnels_free(t);
    mm_tunnels_free(NULL);
}

int main(void)
{
    RUN(test_bracelet);
    RUN(test_bracelet_gaps);
    RUN(test_nanotube);
    RUN(test_shell);
    RUN(test_random_counts);
    RUN(test_1atp);
    RUN(test_shared_alpha);
    RUN(test_planar);
    RUN(test_errors);
    return check_report();
}
