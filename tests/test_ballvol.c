/* tests/test_ballvol.c — intersections of two and three balls
 * (core/ballvol) against references computed here by other means:
 *   - closed forms: two equal balls, a ball inside another, disjoint balls;
 *   - a brute-force lattice for volumes (points inside all the balls) and a
 *     Fibonacci sample of each sphere for areas (points inside the others),
 *     on random configurations of three balls and on the special ones: a
 *     lens of two inside the third, a coin (one ball cut by two), one ball
 *     inside another, no common point;
 *   - the empty share of cells summed over a whole void is tested in
 *     test_voids.c.
 */
#include "core/ballvol.h"

#include "tests/check.h"
#include "tests/topology_shapes.h"

static double rel(double got, double want)
{
    return fabs(got - want) / (want > 1e-9 ? want : 1e-9);
}

/* Volume of the intersection of m balls on a lattice of step h. */
static double lattice_volume(int m, const double *c, const double *r, double h)
{
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = -HUGE_VAL;
        hi[k] = HUGE_VAL;
        for (int s = 0; s < m; s++) {
            lo[k] = fmax(lo[k], c[3 * s + k] - r[s]);
            hi[k] = fmin(hi[k], c[3 * s + k] + r[s]);
        }
    }
    size_t count = 0;
    for (double x = lo[0] + h / 2; x < hi[0]; x += h)
        for (double y = lo[1] + h / 2; y < hi[1]; y += h)
            for (double z = lo[2] + h / 2; z < hi[2]; z += h) {
                double p[3] = {x, y, z};
                int s = 0;
                while (s < m && shapes_dist2(p, c + 3 * s) <= r[s] * r[s])
                    s++;
                count += s == m;
            }
    return (double)count * h * h * h;
}

/* Area of sphere s inside the other m - 1 balls, from q Fibonacci points. */
static double sample_area(int m, const double *c, const double *r, int s,
                          size_t q)
{
    static double pts[3 * 200000];
    shapes_fibonacci(q, r[s], c + 3 * s, pts);
    size_t in = 0;
    for (size_t i = 0; i < q; i++) {
        int t = 0;
        while (t < m && (t == s || shapes_dist2(pts + 3 * i, c + 3 * t) <=
                                       r[t] * r[t]))
            t++;
        in += t == m;
    }
    return 4 * SHAPES_PI * r[s] * r[s] * (double)in / (double)q;
}

static void test_lens(void)
{
    double a1, a2, r = 1.7, d = 2.1;
    double v = mm_ballvol_lens(r, r, d, &a1, &a2);
    double want = SHAPES_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
    CHECK_MSG(rel(v, want) < 1e-12, "equal lens %g vs %g", v, want);
    CHECK(rel(a1, 2 * SHAPES_PI * r * (r - d / 2)) < 1e-12 && a1 == a2);
    v = mm_ballvol_lens(1, 3, 1.5, &a1, &a2); /* inside */
    CHECK(rel(v, 4.0 / 3 * SHAPES_PI) < 1e-12 && rel(a1, 4 * SHAPES_PI) < 1e-12 && a2 == 0);
    v = mm_ballvol_lens(3, 1, 1.5, &a1, &a2);
    CHECK(rel(v, 4.0 / 3 * SHAPES_PI) < 1e-12 && a1 == 0 && rel(a2, 4 * SHAPES_PI) < 1e-12);
    CHECK(mm_ballvol_lens(1, 1, 2, NULL, NULL) == 0);
    double c[6] = {0, 0, 0, 1.3, 0.4, -0.2}, rr[2] = {1.2, 0.9};
    v = mm_ballvol_lens(rr[0], rr[1], sqrt(shapes_dist2(c, c + 3)), &a1, &a2);
    double ref = lattice_volume(2, c, rr, 0.004);
    CHECK_MSG(rel(v, ref) < 2e-3, "lens %g vs lattice %g", v, ref);
    CHECK_MSG(rel(a1, sample_area(2, c, rr, 0, 200000)) < 3e-3, "lens area %g", a1);
}

/* One configuration of three balls against the lattice and the samples. */
static void check_triple(const double *c, const double *r, const char *what)
{
    double a[3], v = mm_ballvol_triple(c, r, a);
    double h = 0.006, ref = lattice_volume(3, c, r, h);
    CHECK_MSG(fabs(v - ref) < 3e-3 * ref + 2e-5, "%s: volume %.6f vs lattice %.6f",
              what, v, ref);
    for (int s = 0; s < 3; s++) {
        double as = sample_area(3, c, r, s, 200000);
        CHECK_MSG(fabs(a[s] - as) < 5e-3 * (a[s] + as) + 2e-3,
                  "%s: area %d %.5f vs sample %.5f", what, s, a[s], as);
    }
}

static void test_triple_random(void)
{
    unsigned seed = 7;
    int tried = 0;
    while (tried < 12) {
        double c[9], r[3];
        for (int k = 0; k < 9; k++) {
            seed = seed * 1103515245u + 12345u;
            c[k] = 2.5 * (double)(seed >> 8) / 16777216.0;
        }
        for (int s = 0; s < 3; s++) {
            seed = seed * 1103515245u + 12345u;
            r[s] = 0.9 + 1.2 * (double)(seed >> 8) / 16777216.0;
        }
        if (lattice_volume(3, c, r, 0.05) <= 0)
            continue; /* empty ones are tested below */
        check_triple(c, r, "random");
        tried++;
    }
}

static void test_triple_special(void)
{
    /* the lens of balls 0 and 1 inside ball 2 */
    double lens[9] = {0, 0, 0, 1, 0, 0, 0.5, 0.2, 0}, rl[3] = {1, 1, 2.5};
    check_triple(lens, rl, "lens inside the third");
    /* ball 0 cut on both sides by two large balls whose circle is far */
    double coin[9] = {0, 0, 0, -2.8, 0, 0, 2.8, 0.3, 0}, rc[3] = {1, 3, 3};
    check_triple(coin, rc, "coin");
    /* ball 1 inside ball 0 */
    double in[9] = {0, 0, 0, 0.3, 0.1, 0, 1.5, 0, 0.2}, ri[3] = {2, 0.8, 1};
    check_triple(in, ri, "one inside another");
    /* pairwise overlapping, no common point */
    double none[9] = {0, 0, 0, 1.8, 0, 0, 0.9, 1.7, 0}, rn[3] = {1, 1, 1};
    double a[3];
    CHECK(mm_ballvol_triple(none, rn, a) == 0 && a[0] == 0 && a[1] == 0 && a[2] == 0);
    CHECK(lattice_volume(3, none, rn, 0.01) == 0);
    /* two disjoint */
    double far[9] = {0, 0, 0, 5, 0, 0, 0.5, 0.5, 0}, rf[3] = {1, 1, 1};
    CHECK(mm_ballvol_triple(far, rf, NULL) == 0);
}

/* A cell whose four balls are in the shape and each triangle and edge in
 * it too: its empty share plus the shares of the union's pieces is the
 * tetrahedron's volume (nothing else is subtracted), and a cell with
 * nothing in the shape is empty in full. */
static void test_cell(void)
{
    double p[12] = {0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 4}, r[4] = {1, 1, 1, 1};
    double e, s;
    mm_ballvol_cell(p, r, 0, 0, 0, &e, &s);
    CHECK(rel(e, 64.0 / 6) < 1e-12 && s == 0);
    /* four disjoint balls in the shape: the tetrahedron less four sectors */
    mm_ballvol_cell(p, r, 15, 0, 0, &e, &s);
    double inside = 0, h = 0.01;
    for (double x = h / 2; x < 4; x += h)
        for (double y = h / 2; x + y < 4; y += h)
            for (double z = h / 2; x + y + z < 4; z += h) {
                double q[3] = {x, y, z};
                int m = 0;
                while (m < 4 && shapes_dist2(q, p + 3 * m) >= 1)
                    m++;
                inside += m == 4;
            }
    inside *= h * h * h;
    CHECK_MSG(rel(e, inside) < 3e-3, "cell %g vs lattice %g", e, inside);
}

int main(void)
{
    RUN(test_lens);
    RUN(test_triple_random);
    RUN(test_triple_special);
    RUN(test_cell);
    return check_report();
}
