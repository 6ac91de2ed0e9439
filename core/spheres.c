#include "core/spheres.h"

#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

int mm_spheres_create(size_t n, mm_spheres **out, mm_err *err)
{
    mm_spheres *s = calloc(1, sizeof *s);
    if (!s)
        goto fail;
    s->xyz = mm_calloc_array(n, 3 * sizeof *s->xyz);
    s->r = mm_calloc_array(n, sizeof *s->r);
    s->atom = mm_alloc_array(n, sizeof *s->atom);
    if (!s->xyz || !s->r || !s->atom)
        goto fail;
    for (size_t i = 0; i < n; i++)
        s->atom[i] = MM_NO_ATOM;
    s->n = n;
    *out = s;
    return MM_OK;
fail:
    mm_spheres_free(s);
    return mm_err_set(err, MM_ENOMEM, "out of memory for %zu spheres", n);
}

void mm_spheres_free(mm_spheres *s)
{
    if (!s)
        return;
    free(s->xyz);
    free(s->r);
    free(s->atom);
    free(s);
}
