/* tests/test_persist.c — core/persist against closed-form geometry (a
 * triangle of balls under a far apex: its edges, its triangle and the
 * cycle they make), against the Betti numbers core/topology finds at α = 0
 * (a pair born at or below 0 that dies above is a class of the union), the
 * probe conversion for equal radii, and its argument checks.  The GUDHI
 * comparison is tests/test_persist_gudhi.py. */
#include <math.h>

#include "core/alpha.h"
#include "core/persist.h"
#include "core/topology.h"

#include "tests/check.h"

static void test_triangle_apex(void)
{
    const double L = 3, H = 20;
    double xyz[12] = {0, 0, 0, L, 0, 0, L / 2, L * sqrt(3) / 2, 0, L / 2, L * sqrt(3) / 6, H};
    double r[4] = {1, 1, 1, 1};
    mm_alpha *a = NULL;
    mm_persist *p = NULL;
    mm_err err;
    CHECK_INT(mm_alpha_create(4, xyz, r, &a, &err), MM_OK);
    CHECK_INT(mm_persist_compute(a, &p, &err), MM_OK);
    if (!p) {
        mm_alpha_free(a);
        return;
    }
    CHECK_INT(p->n_simplices, 4 + 6 + 4 + 1);
    CHECK_INT(p->n_essential[0], 1);
    int base_merges = 0, cycle = 0;
    for (size_t i = 0; i < p->n_pairs; i++) {
        const mm_persist_pair *q = &p->pairs[i];
        /* base edges: (L/2)² − r²; the base triangle: L²/3 − r² */
        if (q->dim == 0 && fabs(q->death - (L * L / 4 - 1)) < 1e-12 && q->birth == -1)
            base_merges++;
        if (q->dim == 1 && fabs(q->birth - (L * L / 4 - 1)) < 1e-12
            && fabs(q->death - (L * L / 3 - 1)) < 1e-12)
            cycle++;
    }
    CHECK_INT(base_merges, 2);
    CHECK_INT(cycle, 1);
    double mean, spread;
    size_t v[4];
    CHECK_INT(mm_persist_simplex(p, a, 0, v), 0);
    mm_persist_probe(p, a, 0, 2.0, 0.5, &mean, &spread);
    CHECK_NEAR(mean, sqrt(1 + 2.0) - 0.5, 1e-12);
    CHECK_NEAR(spread, 0, 0);
    CHECK_INT(mm_persist_simplex(p, a, p->n_simplices, v), -1);
    mm_persist_free(p);
    mm_alpha_free(a);
}

/* Betti numbers at α = 0 read off the diagram equal core/topology's, on
 * random clouds of unequal balls and a hollow shell. */
static void check_betti(size_t n, const double *xyz, const double *r)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_persist *p = NULL;
    mm_err err;
    CHECK_INT(mm_alpha_create(n, xyz, r, &a, &err), MM_OK);
    CHECK_INT(mm_topology_compute(a, &t, &err), MM_OK);
    CHECK_INT(mm_persist_compute(a, &p, &err), MM_OK);
    if (p && t) {
        long b[3] = {p->n_essential[0], 0, 0};
        for (size_t i = 0; i < p->n_pairs; i++)
            if (p->pairs[i].birth <= 0 && p->pairs[i].death > 0)
                b[p->pairs[i].dim]++;
        CHECK_INT(b[0], t->beta0);
        CHECK_INT(b[1], t->beta1);
        CHECK_INT(b[2], t->beta2);
    }
    mm_persist_free(p);
    mm_topology_free(t);
    mm_alpha_free(a);
}

static void test_betti(void)
{
    enum { N = 400 };
    static double xyz[3 * N], r[N];
    unsigned s = 12345;
    for (int trial = 0; trial < 4; trial++) {
        for (int i = 0; i < N; i++) {
            for (int k = 0; k < 3; k++) {
                s = s * 1103515245u + 12345u;
                xyz[3 * i + k] = 14.0 * ((s >> 8) & 0xffff) / 65536.0;
            }
            s = s * 1103515245u + 12345u;
            r[i] = 0.6 + 0.3 * trial + 0.8 * ((s >> 8) & 0xffff) / 65536.0;
        }
        check_betti(N, xyz, r);
    }
    const double golden = 3.14159265358979 * (3 - sqrt(5));
    for (int i = 0; i < N; i++) {
        double z = 1 - 2 * (i + 0.5) / N, rho = sqrt(1 - z * z);
        xyz[3 * i] = 8 * rho * cos(golden * i);
        xyz[3 * i + 1] = 8 * rho * sin(golden * i);
        xyz[3 * i + 2] = 8 * z;
        r[i] = 1.6;
    }
    check_betti(N, xyz, r);
}

static void test_args(void)
{
    double xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, r[4] = {1, 1, 1, 1};
    mm_alpha *a = NULL;
    mm_persist *p = NULL;
    mm_err err;
    CHECK_INT(mm_alpha_create_flags(4, xyz, r, MM_ALPHA_LEAN, &a, &err), MM_OK);
    CHECK_INT(mm_persist_compute(a, &p, &err), MM_EINVAL);
    CHECK(p == NULL);
    mm_alpha_free(a);
    mm_persist_free(NULL);
}

int main(void)
{
    RUN(test_triangle_apex);
    RUN(test_betti);
    RUN(test_args);
    return check_report();
}
