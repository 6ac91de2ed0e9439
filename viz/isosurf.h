/* viz/isosurf.h — the VTK adapter that contours a sampled scalar field
 * (vtkFlyingEdges3D, gradient normals) into a triangle mesh, for the cavity
 * surfaces of viz/cavsurf.h.
 *
 * Ownership: mm_isosurf_contour fills a caller-owned mm_isosurf_mesh whose
 * arrays (malloc'd) the caller releases with mm_isosurf_mesh_free (accepts
 * NULL and an empty mesh).  The field is the caller's and is only read.
 */
#ifndef MM_VIZ_ISOSURF_H
#define MM_VIZ_ISOSURF_H

#include <stddef.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_isosurf_mesh {
    size_t np, nt;
    double *xyz, *normal;  /* 3np each; normals point out of {f > level} */
    size_t *tris;          /* 3nt point indices */
} mm_isosurf_mesh;

/* The surface f = level of the field values[nx*ny*nz] (x fastest) sampled
 * at origin + (i, j, k) * spacing.  An empty mesh (np = 0) when the field
 * never crosses the level.  MM_EINVAL (bad sizes), MM_ENOMEM; *out is set
 * only on success. */
int mm_isosurf_contour(int nx, int ny, int nz, const double origin[3], double spacing,
                       const float *values, double level, mm_isosurf_mesh *out, mm_err *err);

void mm_isosurf_mesh_free(mm_isosurf_mesh *m);

#ifdef __cplusplus
}
#endif

#endif
