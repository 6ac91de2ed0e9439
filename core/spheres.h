/* core/spheres.h — a set of spheres (weighted points), the input of every
 * geometric module.
 *
 * Weights are radius squared (power distance π(x) = |x − c|² − r²).  An
 * mm_spheres owns its three arrays; mm_spheres_free releases all of them.
 * `atom[i]` is the index of the atom sphere i came from in its mm_mol
 * (MM_NO_ATOM for spheres that are not atoms, e.g. hierarchy nodes).
 */
#ifndef MM_CORE_SPHERES_H
#define MM_CORE_SPHERES_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_NO_ATOM ((size_t)-1)

typedef struct mm_spheres {
    size_t n;
    double *xyz;   /* 3n coordinates, x0 y0 z0 x1 ... (Å) */
    double *r;     /* n radii (Å) */
    size_t *atom;  /* n source-atom indices or MM_NO_ATOM */
} mm_spheres;

/* Allocates n spheres with zeroed coordinates and radii and atom[i] =
 * MM_NO_ATOM.  n may be 0.  *out is the caller's, set only on success. */
MM_API int mm_spheres_create(size_t n, mm_spheres **out, mm_err *err);

/* Releases s and its three arrays; accepts NULL. */
MM_API void mm_spheres_free(mm_spheres *s);

#ifdef __cplusplus
}
#endif

#endif
