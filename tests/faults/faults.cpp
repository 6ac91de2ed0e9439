// tests/faults/faults.cpp — the allocation wrappers of faults.h.
#include "faults.h"

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>

extern "C" {
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__real__Znwm(size_t n);
void *__real__Znam(size_t n);
}

namespace {

std::atomic<long> counted{0}, fail_at{0};
std::atomic<int> hit{0};
void *where[16];
int nwhere;

/* Counts one allocation; true when it is the one to fail. */
bool fail_now()
{
    long k = ++counted;
    if (k != fail_at.load())
        return false;
    hit = 1;
    nwhere = backtrace(where, 16);
    return true;
}

}  // namespace

extern "C" void faults_arm(long k)
{
    if (!nwhere)
        nwhere = backtrace(where, 1); /* loads what backtrace needs, now */
    counted = 0;
    hit = 0;
    fail_at = k;
}

extern "C" long faults_count(void) { return counted.load(); }
extern "C" int faults_hit(void) { return hit.load(); }
extern "C" void faults_print_where(void)
{
    backtrace_symbols_fd(where, nwhere, STDERR_FILENO);
}

extern "C" void *faults_raw_malloc(size_t n) { return __real_malloc(n); }

/* LeakSanitizer's built-in suppressions (read only in the SAN build).
 * CGAL's Compact_container allocates a block and then records it with a
 * push_back; when that push_back throws bad_alloc the block is lost.
 * That leak is CGAL's (5.5), not ours, and happens only because the test
 * fails the push_back's allocation.  The frames of those inlined functions
 * carry no class name, so the pattern is the file: it also covers a
 * leaked triangulation, which cannot happen since alpha.cpp keeps it on
 * the stack.  Default visibility: the sanitizer runtime looks the hook up
 * in the dynamic symbol table, which -fvisibility=hidden would keep it out
 * of. */
extern "C" __attribute__((visibility("default"))) const char *__lsan_default_suppressions(void)
{
    return "leak:CGAL/Compact_container.h\n";
}

extern "C" void *__wrap_malloc(size_t n)
{
    return fail_now() ? nullptr : __real_malloc(n);
}

extern "C" void *__wrap_calloc(size_t n, size_t size)
{
    return fail_now() ? nullptr : __real_calloc(n, size);
}

extern "C" void *__wrap_realloc(void *p, size_t n)
{
    return fail_now() ? nullptr : __real_realloc(p, n);
}

extern "C" char *__wrap_strdup(const char *s)
{
    return fail_now() ? nullptr : __real_strdup(s);
}

extern "C" void *__wrap__Znwm(size_t n)
{
    if (fail_now())
        throw std::bad_alloc();
    return __real__Znwm(n);
}

extern "C" void *__wrap__Znam(size_t n)
{
    if (fail_now())
        throw std::bad_alloc();
    return __real__Znam(n);
}
