/* core/msvol.h — the molecular-surface (MS) volume and area of a set of
 * empty cells of the regular triangulation: the space a probe sweeps.
 *
 * The spheres of the mm_alpha are the solvent-accessible (SA) ones, atom
 * radius + probe.  The empty space of a set of cells (a void, a pocket) is
 * the probe-centre space V; the molecular-surface region is V dilated by
 * the probe ball (V ⊕ B(probe)): every point a probe centred in V covers.
 * Its volume is V's volume plus, for each piece of V's boundary, the region
 * the probe's inward normals sweep: a conical shell under each patch of an
 * SA sphere, a toroidal wedge under each arc where two meet, a spherical
 * wedge under each vertex where three meet; its area is the contact patches
 * on the atom spheres plus the re-entrant toroidal and spherical patches.
 * Every piece is split among the cells by the same angles as the
 * inclusion–exclusion of core/ballvol.h, so nothing is sampled.  Where the
 * probe's re-entrant surface intersects itself the pieces overlap (see
 * HACKING.md, "Algorithms: void volume, area and clearance" for when that
 * happens, what is done and how it was checked against grids).
 *
 * Units: Å, Å², Å³.  Cell indices are 0-based indices into the mm_alpha's
 * cells.  Nothing is kept or allocated; all arrays are the caller's.
 */
#ifndef MM_CORE_MSVOL_H
#define MM_CORE_MSVOL_H

#include <stddef.h>

#include "core/api.h"
#include "core/alpha.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The MS volume (*volume, Å³: the empty SA volume of the cells plus the
 * probe-swept shell) and the MS area (*area, Å²) of the empty space of the
 * nc cells `cells` of a (each a finite cell not in the shape, listed once;
 * any set: a void's cells, a pocket's), for a probe of radius `probe` (Å)
 * that is already included in a's radii.  Probe 0 gives the SA volume and
 * area (core/voids.h).  *n_singular, when not NULL, is set to the number of
 * places where the re-entrant surface intersects itself (spindle tori,
 * vertex wedges reaching through the plane of their three centres), where
 * the value is not exact.  Outputs set only on success.
 * Errors: MM_EINVAL (probe negative or not finite, or larger than a radius
 * of the cells; a cell index out of range; a without cells). */
MM_API int mm_msvol_cells(const mm_alpha *a, const size_t *cells, size_t nc,
                          double probe, double *volume, double *area,
                          size_t *n_singular, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
