/* tests/test_tunnels_faults.c — mm_tunnels_find when the k-th allocation
 * fails, for every k until a run completes without reaching it (the
 * wrappers of tests/faults/faults.h, linked as for tests/test_faults.c).
 * Every attempt that reached the failure must return MM_ENOMEM, with that
 * status in the mm_err and *out untouched; under SAN=1 LeakSanitizer checks
 * the error paths free what they made.  The shape is a bracelet of 48 balls
 * (one tunnel) plus a second bracelet beside it (two tunnels in all), so
 * that every stage (triangulation, reduction, channels, lining) runs. */
#include "check.h"
#include "faults/faults.h"

#include <omp.h>

#include "core/tunnels.h"

static double P[3 * 96], R[96];
static int unset_;
#define UNSET ((void *)&unset_)

/* Jittered so that no four centres are cospherical: CGAL's exact fallback
 * (Mpzf) does not survive a failed malloc, and only filtered predicates
 * run on general positions. */
static double jitter(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return 0.1 * ((double)(*s >> 8) / (double)(1u << 24) - 0.5);
}

static size_t shape(void)
{
    size_t n = 0;
    unsigned seed = 7u;
    for (int b = 0; b < 2; b++)
        for (int k = 0; k < 48; k++) {
            double a = 2 * 3.14159265358979323846 * (k % 24) / 24;
            P[3 * n] = 6.0 * cos(a) + 20.0 * b + jitter(&seed);
            P[3 * n + 1] = 6.0 * sin(a) + jitter(&seed);
            P[3 * n + 2] = (k < 24 ? 1.0 : -1.0) + jitter(&seed);
            R[n++] = 1.6;
        }
    return n;
}

static void test_every_fault(void)
{
    size_t n = shape();
    long k = 1, points = 0;
    for (;; k++) {
        mm_tunnels *t = UNSET;
        mm_err err = {0, ""};
        faults_arm(k);
        int rc = mm_tunnels_find(n, P, R, NULL, &t, &err);
        int hit = faults_hit();
        faults_arm(0);
        if (!hit) {
            CHECK_INT(rc, MM_OK);
            CHECK(t != UNSET && t && t->n == 2);
            if (rc == MM_OK)
                mm_tunnels_free(t);
            break;
        }
        points++;
        CHECK_MSG(rc == MM_ENOMEM && err.code == MM_ENOMEM && t == UNSET,
                  "allocation %ld: status %d, err %d (%s)", k, rc, err.code, err.msg);
        if (rc == MM_OK && t != UNSET)
            mm_tunnels_free(t);
    }
    fprintf(stderr, "    %ld fault points\n", points);
    CHECK(points > 20);
}

int main(void)
{
    omp_set_num_threads(1);
    RUN(test_every_fault);
    return check_report();
}
