/* tests/test_topology.c — Betti numbers of unions of balls whose topology
 * is known in closed form: a ring (1,1,0), a closed hollow shell (1,0,1),
 * two molecules (2,0,0), a solid blob (1,0,0), a figure eight (1,2,0), three
 * balls around a hole, and the degenerate inputs (0-3 spheres, collinear,
 * coplanar, duplicates, nested); plus invariance under rigid motions and
 * determinism. */
#include "core/topology.h"

#include "tests/check.h"
#include "tests/topology_shapes.h"

#define MAXN 4000

static double P[3 * MAXN], R[MAXN];

static mm_topology *topo(size_t n, const double *xyz, const double *r)
{
    mm_topology *t = NULL;
    mm_err err;
    int rc = mm_topology_of_spheres(n, xyz, r, &t, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc == MM_OK ? "" : err.msg);
    return t;
}

/* The topology from the adapter's full mode (mm_topology_of_spheres uses
 * the lean one), to check that both modes agree. */
static mm_topology *topo_full(size_t n, const double *xyz, const double *r)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_err err;
    int rc = mm_alpha_create(n, xyz, r, &a, &err);
    if (rc == MM_OK)
        rc = mm_topology_compute(a, &t, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc == MM_OK ? "" : err.msg);
    mm_alpha_free(a);
    return t;
}

/* Checks the Betti numbers of n spheres; returns 1 when they match. */
static int expect(size_t n, const double *xyz, const double *r, long b0,
                  long b1, long b2, const char *what)
{
    mm_topology *t = topo(n, xyz, r);
    int ok = 0;
    if (t) {
        ok = t->beta0 == b0 && t->beta1 == b1 && t->beta2 == b2;
        CHECK_MSG(ok, "%s: got (%ld, %ld, %ld), want (%ld, %ld, %ld)", what,
                  t->beta0, t->beta1, t->beta2, b0, b1, b2);
        CHECK_INT(t->n_voids, (size_t)t->beta2);
        CHECK_INT(t->n_components, (size_t)t->beta0);
    }
    mm_topology *f = topo_full(n, xyz, r);
    if (t && f) {
        CHECK_MSG(f->beta0 == t->beta0 && f->beta1 == t->beta1 &&
                      f->beta2 == t->beta2 && f->euler == t->euler,
                  "%s: full mode (%ld, %ld, %ld), lean (%ld, %ld, %ld)", what,
                  f->beta0, f->beta1, f->beta2, t->beta0, t->beta1, t->beta2);
        CHECK(!memcmp(f->component, t->component, n * sizeof *t->component));
    }
    mm_topology_free(f);
    mm_topology_free(t);
    return ok;
}

static const double O[3] = {0, 0, 0};

static void test_ring(void)
{
    /* 12 balls of radius 1 on a circle of radius 3: neighbours 1.55 apart
     * overlap, the centre is 3 from every ball centre: one tunnel. */
    shapes_ring(12, 3, 1, 0, O, P, R);
    expect(12, P, R, 1, 1, 0, "planar ring");
    shapes_ring(12, 3, 1, 0.3, O, P, R);
    expect(12, P, R, 1, 1, 0, "zigzag ring");
    /* radius 0.7: neighbours no longer overlap */
    shapes_ring(12, 3, 0.7, 0.3, O, P, R);
    expect(12, P, R, 12, 0, 0, "broken ring");
}

static void test_shell(void)
{
    double c[3] = {1, -2, 0.5};
    shapes_shell(200, 6, c, P, R);
    expect(200, P, R, 1, 0, 1, "shell");
    /* a smaller ball in the middle does not touch the shell: the void
     * stays, the core is a second component */
    P[600] = c[0];
    P[601] = c[1];
    P[602] = c[2];
    R[200] = 2;
    expect(201, P, R, 2, 0, 1, "shell with a core");
    /* a core reaching past the inside of the wall fills the cavity */
    R[200] = 5.5;
    expect(201, P, R, 1, 0, 0, "shell filled by its core");
}

static void test_two_molecules(void)
{
    double c1[3] = {0, 0, 0}, c2[3] = {20, 1, 2};
    size_t n = shapes_blob(3, 1, 0.01, c1, MAXN, P, R);
    size_t m = shapes_blob(2.5, 1.1, 0.01, c2, MAXN - n, P + 3 * n, R + n);
    expect(n, P, R, 1, 0, 0, "solid blob");
    expect(n + m, P, R, 2, 0, 0, "two blobs");
    mm_topology *t = topo(n + m, P, R);
    if (t) { /* components numbered by lowest sphere index */
        CHECK_INT(t->component[0], 0);
        CHECK_INT(t->component[n - 1], 0);
        CHECK_INT(t->component[n], 1);
        CHECK_INT(t->component[n + m - 1], 1);
    }
    mm_topology_free(t);
}

static void test_exact_lattice(void)
{
    size_t n = shapes_blob(3, 1, 0, O, MAXN, P, R);
    expect(n, P, R, 1, 0, 0, "exact lattice");
}

/* Two rings sharing one ball: a figure eight, two tunnels. */
static void test_figure_eight(void)
{
    double c2[3] = {6, 0, 0};
    shapes_ring(12, 3, 1, 0.2, O, P, R);
    shapes_ring(12, 3, 1, 0.2, c2, P + 36, R + 12);
    /* ball 6 of the second ring falls on ball 0 of the first, (3,0,-0.2),
     * and their neighbours overlap: the rings share one patch */
    expect(24, P, R, 1, 2, 0, "figure eight");
}

/* Three balls pairwise overlapping around an uncovered centre: a hole;
 * bigger balls fill it. */
static void test_three(void)
{
    double s = 2, p[9] = {0, 0, 0, s, 0, 0, s / 2, s * sqrt(3) / 2, 0};
    double r[3] = {1.1, 1.1, 1.1};
    expect(3, p, r, 1, 1, 0, "triangle with a hole");
    r[0] = r[1] = r[2] = 1.2;
    expect(3, p, r, 1, 0, 0, "filled triangle");
    r[0] = r[1] = r[2] = 0.9;
    expect(3, p, r, 3, 0, 0, "three apart");
}

static void test_degenerate(void)
{
    double p[12] = {0, 0, 0, 1, 0, 0, 5, 0, 0, 0.5, 0.5, 0};
    double r[4] = {0.8, 0.8, 0.8, 0.1};
    expect(0, NULL, NULL, 0, 0, 0, "no sphere");
    expect(1, p, r, 1, 0, 0, "one sphere");
    expect(2, p, r, 1, 0, 0, "two overlapping");
    expect(3, p, r, 2, 0, 0, "collinear, one apart");
    expect(4, p, r, 2, 0, 0, "coplanar, small one inside");
    mm_topology *t4 = topo(4, p, r);
    if (t4) /* ball 3 is left out of the shape but lies on balls 0-1 */
        CHECK_INT(t4->component[3], t4->component[0]);
    mm_topology_free(t4);
    double q[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    double s[4] = {1, 1, 0.5, 1};
    expect(4, q, s, 1, 0, 0, "all at one centre");
    /* a collinear chain of 6 and its duplicate copy */
    for (int i = 0; i < 6; i++) {
        P[3 * i] = P[3 * i + 18] = 1.5 * i;
        P[3 * i + 1] = P[3 * i + 2] = P[3 * i + 19] = P[3 * i + 20] = 0;
        R[i] = R[i + 6] = 1;
    }
    expect(12, P, R, 1, 0, 0, "duplicated chain");
    R[2] = R[8] = 0.2; /* breaks the chain at ball 2 */
    expect(12, P, R, 3, 0, 0, "broken chain");
    mm_topology *t = topo(12, P, R);
    if (t) {
        /* hidden copies are placed with the balls they lie in */
        CHECK_INT(t->component[6], t->component[0]);
        CHECK_INT(t->component[8], t->component[2]);
        CHECK_INT(t->component[0], 0);
        CHECK_INT(t->component[2], 1);
        CHECK_INT(t->component[5], 2);
    }
    mm_topology_free(t);
}

/* A rotation and translation of the shell changes nothing. */
static void test_rigid_motion(void)
{
    double a = 0.7, c = cos(a), s = sin(a);
    shapes_shell(200, 6, O, P, R);
    for (size_t i = 0; i < 200; i++) {
        double x = P[3 * i], y = P[3 * i + 1], z = P[3 * i + 2];
        P[3 * i] = c * x - s * z + 100.25;
        P[3 * i + 1] = y - 37.5;
        P[3 * i + 2] = s * x + c * z + 12.125;
    }
    expect(200, P, R, 1, 0, 1, "moved shell");
}

static void test_voids_listed(void)
{
    double c2[3] = {30, 0, 0};
    shapes_shell(200, 6, O, P, R);
    shapes_shell(150, 5, c2, P + 600, R + 200);
    mm_topology *t = NULL;
    mm_alpha *a = NULL;
    mm_err err;
    if (mm_alpha_create_flags(350, P, R, MM_ALPHA_LEAN, &a, &err) == MM_OK &&
        mm_topology_compute(a, &t, &err) == MM_OK) {
        mm_alpha_view v;
        mm_alpha_get_view(a, &v);
        CHECK_INT(t->n_voids, 2);
        CHECK_INT(t->beta0, 2);
        for (size_t k = 0; k < t->n_voids; k++) {
            size_t lo = t->void_start[k], hi = t->void_start[k + 1];
            CHECK(hi > lo);
            for (size_t i = lo; i < hi; i++) {
                size_t cell = t->void_cells[i];
                CHECK(!v.cell_in_shape[cell]);
                if (i > lo)
                    CHECK(cell > t->void_cells[i - 1]);
                /* void 0 is the first shell's (lowest sphere indices) */
                for (int j = 0; j < 4; j++)
                    CHECK((v.cells[4 * cell + (size_t)j] < 200) == (k == 0));
            }
        }
    }
    mm_alpha_free(a);
    mm_topology_free(t);
}

static void test_deterministic(void)
{
    shapes_shell(200, 6, O, P, R);
    mm_topology *t1 = topo(200, P, R), *t2 = topo(200, P, R);
    if (t1 && t2) {
        CHECK_INT(t1->void_start[t1->n_voids], t2->void_start[t2->n_voids]);
        if (t1->void_start[t1->n_voids] == t2->void_start[t2->n_voids])
            CHECK(!memcmp(t1->void_cells, t2->void_cells,
                          t1->void_start[t1->n_voids] * sizeof(size_t)));
        CHECK(!memcmp(t1->component, t2->component, 200 * sizeof(size_t)));
    }
    mm_topology_free(t1);
    mm_topology_free(t2);
}

int main(void)
{
    RUN(test_ring);
    RUN(test_shell);
    RUN(test_two_molecules);
    RUN(test_exact_lattice);
    RUN(test_figure_eight);
    RUN(test_three);
    RUN(test_degenerate);
    RUN(test_rigid_motion);
    RUN(test_voids_listed);
    RUN(test_deterministic);
    return check_report();
}
