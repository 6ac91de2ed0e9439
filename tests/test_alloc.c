/* core/alloc.h: overflowing products fail cleanly, empty arrays are real
 * blocks, a failed resize keeps the old block. */
#include "check.h"

#include <stdint.h>

#include "core/alloc.h"

static void test_overflow(void)
{
    size_t half = SIZE_MAX / 2 + 1;
    CHECK(mm_alloc_array(half, 2) == NULL);
    CHECK(mm_alloc_array(SIZE_MAX, sizeof(double)) == NULL);
    CHECK(mm_calloc_array(half, 4) == NULL);
    CHECK(mm_alloc_array(mm_size_mul(half, 2), 1) == NULL);
    CHECK(mm_size_mul(half, 2) == SIZE_MAX);
    CHECK(mm_size_mul(SIZE_MAX, 0) == 0);
    CHECK(mm_size_mul(0, SIZE_MAX) == 0);
    CHECK(mm_size_mul(12345, 678) == (size_t)12345 * 678);
    double *p = mm_alloc_array(4, sizeof *p);
    CHECK(p != NULL);
    if (p) {
        for (int i = 0; i < 4; i++)
            p[i] = i + 0.5;
        double *q = mm_realloc_array(p, half, 2 * sizeof *p);
        CHECK(q == NULL);
        CHECK(p[3] == 3.5); /* still ours, still intact */
        q = mm_realloc_array(p, 1000, sizeof *p);
        CHECK(q != NULL && q[2] == 2.5);
        free(q ? q : p);
    }
}

static void test_empty(void)
{
    void *a = mm_alloc_array(0, 8), *b = mm_alloc_array(8, 0), *c = mm_calloc_array(0, 0);
    CHECK(a && b && c);
    CHECK(a != b && b != c && a != c);
    unsigned char *z = mm_calloc_array(3, 5);
    CHECK(z != NULL);
    int zero = 1;
    for (int i = 0; z && i < 15; i++)
        zero &= z[i] == 0;
    CHECK(zero);
    void *r = mm_realloc_array(NULL, 0, 4);
    CHECK(r != NULL);
    free(a);
    free(b);
    free(c);
    free(z);
    free(r);
}

int main(void)
{
    RUN(test_overflow);
    RUN(test_empty);
    return check_report();
}
