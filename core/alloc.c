#include "core/alloc.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

/* The byte count for n elements of size bytes, 1 for an empty array (so
 * the result is a real, freeable block), 0 when n * size is more than
 * PTRDIFF_MAX (no object can be larger, and malloc is not even asked:
 * a saturated mm_size_mul lands here). */
static size_t bytes(size_t n, size_t size)
{
    if (n == 0 || size == 0)
        return 1;
    if (n > (size_t)PTRDIFF_MAX / size)
        return 0;
    return n * size;
}

void *mm_alloc_array(size_t n, size_t size)
{
    size_t b = bytes(n, size);
    return b ? malloc(b) : NULL;
}

void *mm_calloc_array(size_t n, size_t size)
{
    if (bytes(n, size) == 0)
        return NULL;
    return n && size ? calloc(n, size) : calloc(1, 1);
}

void *mm_realloc_array(void *p, size_t n, size_t size)
{
    size_t b = bytes(n, size);
    return b ? realloc(p, b) : NULL;
}

size_t mm_size_mul(size_t a, size_t b)
{
    if (b && a > SIZE_MAX / b)
        return SIZE_MAX;
    return a * b;
}
