/* tests/test_kdtree.c — core/kdtree against brute-force scans.
 *
 * Random clouds, a lattice full of exact distance ties and duplicated
 * points; every query is answered by a linear scan sorted by
 * (squared distance, index), which the tree must reproduce exactly.
 */
#include "core/kdtree.h"

#include "tests/check.h"

#include <stdint.h>

static double rnd(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

typedef struct ref_hit {
    double d2;
    size_t id;
} ref_hit;

static int ref_cmp(const void *a, const void *b)
{
    const ref_hit *x = a, *y = b;
    if (x->d2 != y->d2)
        return x->d2 < y->d2 ? -1 : 1;
    return x->id < y->id ? -1 : (x->id > y->id);
}

/* All points sorted by (d2, id) from q. */
static void brute_sorted(size_t n, const double *p, const double *q,
                         ref_hit *out)
{
    for (size_t i = 0; i < n; i++) {
        double dx = p[3 * i] - q[0], dy = p[3 * i + 1] - q[1],
               dz = p[3 * i + 2] - q[2];
        out[i].d2 = dx * dx + dy * dy + dz * dz;
        out[i].id = i;
    }
    qsort(out, n, sizeof *out, ref_cmp);
}

static void check_queries(size_t n, const double *p, const double *qs,
                          size_t nq, double radius)
{
    mm_kdtree *t = NULL;
    mm_err err;
    CHECK_INT(mm_kdtree_create(n, p, &t, &err), MM_OK);
    CHECK_INT(mm_kdtree_size(t), n);
    ref_hit *ref = malloc((n ? n : 1) * sizeof *ref);
    size_t k = 7, idx[7];
    double d2[7];
    mm_kdtree_hits hits = {0};
    int bad_nn = 0, bad_knn = 0, bad_rad = 0;
    for (size_t qi = 0; qi < nq; qi++) {
        const double *q = qs + 3 * qi;
        brute_sorted(n, p, q, ref);
        double d;
        long nn = mm_kdtree_nearest(t, q, &d);
        if (nn != (long)ref[0].id || d != ref[0].d2)
            bad_nn++;
        size_t got = mm_kdtree_knn(t, q, k, idx, d2);
        size_t want = n < k ? n : k;
        if (got != want)
            bad_knn++;
        for (size_t i = 0; i < got && i < want; i++)
            if (idx[i] != ref[i].id || d2[i] != ref[i].d2)
                bad_knn++;
        CHECK_INT(mm_kdtree_radius(t, q, radius, &hits, &err), MM_OK);
        size_t m = 0;
        while (m < n && ref[m].d2 <= radius * radius)
            m++;
        if (hits.n != m)
            bad_rad++;
        for (size_t i = 0; i < hits.n && i < m; i++)
            if (hits.idx[i] != ref[i].id || hits.d2[i] != ref[i].d2)
                bad_rad++;
    }
    CHECK_INT(bad_nn, 0);
    CHECK_INT(bad_knn, 0);
    CHECK_INT(bad_rad, 0);
    mm_kdtree_hits_free(&hits);
    free(ref);
    mm_kdtree_free(t);
}

static void test_random_cloud(void)
{
    uint64_t s = 99;
    size_t sizes[] = {1, 2, 5, 9, 17, 100, 1000, 5000};
    for (size_t si = 0; si < sizeof sizes / sizeof *sizes; si++) {
        size_t n = sizes[si], nq = 200;
        double *p = malloc(3 * n * sizeof *p), *q = malloc(3 * nq * sizeof *q);
        for (size_t i = 0; i < 3 * n; i++)
            p[i] = rnd(&s) * 30.0;
        for (size_t i = 0; i < 3 * nq; i++)
            q[i] = rnd(&s) * 36.0 - 3.0;
        check_queries(n, p, q, nq, 4.0);
        free(p);
        free(q);
    }
}

static void test_lattice_ties(void)
{
    /* Integer lattice, queried at lattice points and half-integers: many
     * exactly equal distances, so tie-breaking by index is exercised. */
    enum { L = 8 };
    double p[3 * L * L * L], q[3 * 300];
    size_t n = 0;
    for (int x = 0; x < L; x++)
        for (int y = 0; y < L; y++)
            for (int z = 0; z < L; z++) {
                p[3 * n] = z;
                p[3 * n + 1] = x;
                p[3 * n + 2] = y;
                n++;
            }
    uint64_t s = 5;
    for (int i = 0; i < 3 * 300; i++)
        q[i] = floor(rnd(&s) * 2 * L) / 2.0 - 0.5;
    check_queries(n, p, q, 300, 1.5);
}

/* Many coincident points, interleaved in index order with others: the
 * equal-distance pruning by smallest index must still return exactly what
 * a brute-force scan returns (ties by index). */
static void test_many_coincident(void)
{
    enum { N = 3000 };
    double *p = malloc(3 * N * sizeof *p), q[9] = {1, 2, 3, 1, 2, 3.5, -4, 0, 0};
    for (int i = 0; i < N; i++) {
        int dup = i % 3 != 2;
        p[3 * i] = dup ? 1.0 : (double)(i % 17) - 8;
        p[3 * i + 1] = dup ? 2.0 : (double)(i % 13) * 0.5;
        p[3 * i + 2] = dup ? 3.0 : (double)(i % 7);
    }
    check_queries(N, p, q, 3, 0.5);
    free(p);
}

static void test_duplicates_and_empty(void)
{
    double p[3 * 40];
    for (int i = 0; i < 40; i++) {
        p[3 * i] = (i % 3) * 1.0;
        p[3 * i + 1] = 2.0;
        p[3 * i + 2] = -1.0;
    }
    double q[6] = {0, 2, -1, 0.4, 2, -1};
    check_queries(40, p, q, 2, 0.0);
    mm_kdtree *t = NULL;
    CHECK_INT(mm_kdtree_create(0, NULL, &t, NULL), MM_OK);
    double d = -1;
    size_t idx[2];
    double d2[2];
    CHECK_INT(mm_kdtree_nearest(t, q, &d), -1);
    CHECK_INT(mm_kdtree_knn(t, q, 2, idx, d2), 0);
    mm_kdtree_hits hits = {0};
    CHECK_INT(mm_kdtree_radius(t, q, 10.0, &hits, NULL), MM_OK);
    CHECK_INT(hits.n, 0);
    mm_kdtree_hits_free(&hits);
    mm_kdtree_hits_free(NULL);
    mm_kdtree_free(t);
    mm_kdtree_free(NULL);
    double bad[3] = {0, NAN, 0};
    mm_err err;
    t = NULL;
    CHECK_INT(mm_kdtree_create(1, bad, &t, &err), MM_EINVAL);
    CHECK(t == NULL);
}

static void test_knn_all(void)
{
    /* k >= n returns every point in brute-force order. */
    uint64_t s = 77;
    enum { N = 50 };
    double p[3 * N];
    for (int i = 0; i < 3 * N; i++)
        p[i] = rnd(&s);
    mm_kdtree *t = NULL;
    CHECK_INT(mm_kdtree_create(N, p, &t, NULL), MM_OK);
    double q[3] = {0.5, 0.5, 0.5};
    size_t idx[N + 5];
    double d2[N + 5];
    ref_hit ref[N];
    brute_sorted(N, p, q, ref);
    CHECK_INT(mm_kdtree_knn(t, q, N + 5, idx, d2), N);
    int bad = 0;
    for (int i = 0; i < N; i++)
        bad += idx[i] != ref[i].id;
    CHECK_INT(bad, 0);
    mm_kdtree_free(t);
}

int main(void)
{
    RUN(test_random_cloud);
    RUN(test_lattice_ties);
    RUN(test_duplicates_and_empty);
    RUN(test_many_coincident);
    RUN(test_knn_all);
    return check_report();
}
