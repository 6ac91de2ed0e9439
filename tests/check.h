/* tests/check.h — the small check macros every tests/test_<module>.c uses.
 *
 * A test file defines static test functions, lists them in main() with
 * RUN(fn), and ends with `return check_report();`, which prints
 * "N passed, N failed" alone on a line and returns non-zero on failure.
 * Tests find real structures through check_data() (the curated set in
 * tests/data, else ../shared/data) and check_shared() (files only the
 * larger set ../shared/data has; NULL and a "skipped:" line without it).
 */
#ifndef MM_TESTS_CHECK_H
#define MM_TESTS_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_passed_;
static int check_failed_;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (cond) {                                                          \
            check_passed_++;                                                 \
        } else {                                                             \
            check_failed_++;                                                 \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, \
                    #cond);                                                  \
        }                                                                    \
    } while (0)

#define CHECK_MSG(cond, ...)                                                 \
    do {                                                                     \
        if (cond) {                                                          \
            check_passed_++;                                                 \
        } else {                                                             \
            check_failed_++;                                                 \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, \
                    #cond);                                                  \
            fprintf(stderr, __VA_ARGS__);                                    \
            fputc('\n', stderr);                                             \
        }                                                                    \
    } while (0)

#define CHECK_INT(a, b)                                                      \
    CHECK_MSG((long long)(a) == (long long)(b), "%lld != %lld",              \
              (long long)(a), (long long)(b))

#define CHECK_NEAR(a, b, tol)                                                \
    CHECK_MSG(fabs((double)(a) - (double)(b)) <= (tol), "%.9g vs %.9g",      \
              (double)(a), (double)(b))

#define CHECK_STR(a, b)                                                      \
    CHECK_MSG(strcmp((a), (b)) == 0, "\"%s\" != \"%s\"", (a), (b))

#define RUN(fn)                                                              \
    do {                                                                     \
        fprintf(stderr, "  %s\n", #fn);                                      \
        fn();                                                                \
    } while (0)

static inline int check_report(void)
{
    printf("%d passed, %d failed\n", check_passed_, check_failed_);
    return check_failed_ ? 1 : 0;
}

/* Path of a real structure by its path in the larger set's layout (e.g.
 * "adk/adk_closed.pdb"): the curated copy in the repository (MM_TEST_DATA,
 * default tests/data; gzipped as REL.gz when large), else the larger set's
 * (MM_SHARED_DATA, default ../shared/data).  The path is in a static buffer
 * that the next call overwrites; a file found nowhere gives the larger
 * set's path, so that the reader's error names it. */
static inline const char *check_data(const char *rel)
{
    static char buf[4096];
    const char *local = getenv("MM_TEST_DATA");
    const char *root = getenv("MM_SHARED_DATA");
    static const char *const ext[] = {"", ".gz"};
    for (int k = 0; k < 2; k++) {
        snprintf(buf, sizeof buf, "%s/%s%s", local ? local : "tests/data", rel, ext[k]);
        FILE *f = fopen(buf, "rb");
        if (f) {
            fclose(f);
            return buf;
        }
    }
    snprintf(buf, sizeof buf, "%s/%s", root ? root : "../shared/data", rel);
    return buf;
}

/* Path of a file only the larger set has, or NULL when it is missing; then
 * the caller skips its checks and this prints "skipped: WHAT (needs
 * ../shared/data)", which tests/run.sh shows and counts nowhere. */
static inline const char *check_shared(const char *rel, const char *what)
{
    static char buf[4096];
    const char *root = getenv("MM_SHARED_DATA");
    snprintf(buf, sizeof buf, "%s/%s", root ? root : "../shared/data", rel);
    FILE *f = fopen(buf, "rb");
    if (!f) {
        printf("skipped: %s (needs ../shared/data)\n", what);
        return NULL;
    }
    fclose(f);
    return buf;
}

#endif
