/* formats/report_tunnels.h — the tunnels report (core/tunnels.h): JSON and
 * a ranked text table.
 *
 * Tunnels are numbered from 1 in rank order (widest bottleneck first, then
 * shortest).  Units: Å.  atoms (may be NULL: no residues, sphere indices
 * only) is the molecule's atom array and sphere_atom[i] the atom of sphere
 * i (NULL: sphere i is atom i).  Ownership: the returned json_t is the
 * caller's (json_decref); the writer writes to a caller-owned FILE* and
 * never closes it.
 */
#ifndef MM_FORMATS_REPORT_TUNNELS_H
#define MM_FORMATS_REPORT_TUNNELS_H

#include "core/api.h"

#include <jansson.h>
#include <stdio.h>

#include "core/mol.h"
#include "core/tunnels.h"

#ifdef __cplusplus
extern "C" {
#endif

/* {"file", "probe", "beta1", "count", "unresolved", "tunnels": [{"id",
 * "bottleneck_radius", "bottleneck_center", "length", "openings": [{"center",
 * "radius"}], "bottleneck_residues", "bottleneck_atoms", "lining_residues",
 * "lining_atoms", "centerline": [[x, y, z, radius], ...]}]}; NULL when out
 * of memory. */
MM_API json_t *mm_report_tunnels_json(const char *path, const mm_tunnels *t,
                                      const mm_atom *atoms, const size_t *sphere_atom);

/* The table: a first line saying what was counted, one row per tunnel,
 * then each tunnel's bottleneck and lining residues.  Returns 0, or -1 on
 * a write error. */
MM_API int mm_report_tunnels_write_text(FILE *f, const char *path, const mm_tunnels *t,
                                        const mm_atom *atoms, const size_t *sphere_atom);

#ifdef __cplusplus
}
#endif

#endif
