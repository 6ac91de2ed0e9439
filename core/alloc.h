/* core/alloc.h — the one way the library allocates arrays.
 *
 * Every array allocation in core/, formats/, viz/ and molmorph/ goes through
 * these helpers instead of malloc(n * size): the product is checked, so a
 * count read from a file (a DCD header, a huge PDB) can never wrap around
 * size_t into a small buffer that is then overrun.
 *
 * Rules:
 *  - n * size above PTRDIFF_MAX (which covers every size_t overflow)
 *    returns NULL without calling the allocator, and
 *    mm_realloc_array leaves the old block untouched and owned by the caller.
 *  - n == 0 (or size == 0) allocates one byte, a valid unique pointer that
 *    must be freed; so NULL always means "out of memory", never "empty".
 *  - Blocks are released with free(); the caller owns what is returned.
 * mm_size_mul saturates to SIZE_MAX, so a 2-D count can be passed as
 * mm_alloc_array(mm_size_mul(rows, cols), size) and still fail cleanly. */
#ifndef MM_CORE_ALLOC_H
#define MM_CORE_ALLOC_H

#include "core/api.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* malloc of n elements of size bytes each, uninitialised. */
MM_API void *mm_alloc_array(size_t n, size_t size);

/* Same, zero-filled. */
MM_API void *mm_calloc_array(size_t n, size_t size);

/* Resizes p (which may be NULL) to n elements of size bytes; on failure
 * returns NULL and p is still valid. */
MM_API void *mm_realloc_array(void *p, size_t n, size_t size);

/* a * b, or SIZE_MAX when the product does not fit. */
MM_API size_t mm_size_mul(size_t a, size_t b);

#ifdef __cplusplus
}
#endif

#endif
