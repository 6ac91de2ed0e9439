/* tests/faults/faults.h — fault injection for tests/test_faults.c.
 *
 * The test binary is linked with -Wl,--wrap=malloc,calloc,realloc,strdup,
 * _Znwm,_Znam (see FAULT_WRAP in the Makefile): every allocation made by
 * the objects of that link (libmolmorph.a and the test itself) goes through
 * the wrappers of faults.cpp, which count them and make exactly the k-th
 * one fail (NULL from the C functions, std::bad_alloc from operator new).
 * Allocations inside shared libraries (libc, libstdc++, libgmp, libgomp)
 * are not seen.  The state is the test binary's, not the library's. */
#ifndef MM_TESTS_FAULTS_H
#define MM_TESTS_FAULTS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* From now on count allocations from 1 and fail the k-th (k = 0: none). */
void faults_arm(long k);

/* Allocations counted since faults_arm. */
long faults_count(void);

/* 1 when the armed failure has happened. */
int faults_hit(void);

/* Writes the call stack of the failed allocation to stderr (addresses for
 * addr2line -f -e BINARY), to find the code behind a wrong status. */
void faults_print_where(void);

/* malloc that is never counted nor failed, for the test's own buffers. */
void *faults_raw_malloc(size_t n);

#ifdef __cplusplus
}
#endif

#endif
