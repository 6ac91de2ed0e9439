/* formats/xyz.h — XYZ (plain, multi-frame, extended comment lines) and
 * xyzr (one sphere "x y z r" per line, the MSMS convention).
 *
 * XYZ frames become models; the first column may hold element symbols or
 * atom names (the element is then inferred from the name).  The caller owns
 * the returned mm_mol.
 */
#ifndef MM_FORMATS_XYZ_H
#define MM_FORMATS_XYZ_H

#include <stdio.h>

#include "core/api.h"
#include "core/mol.h"
#include "core/spheres.h"
#include "formats/lines.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read from an opened line reader (the caller keeps and closes it); *out
 * is the caller's, set only on success (mm_mol_free).  Errors: MM_EIO,
 * MM_EPARSE (file:line), MM_EEMPTY, MM_ENOMEM. */
MM_API int mm_xyz_read_lines(mm_lines *r, mm_mol **out, mm_err *err);
MM_API int mm_xyzr_read_lines(mm_lines *r, mm_mol **out, mm_err *err);

/* nframes frames of natoms atoms; coordinates as in mm_pdb_write.  comment
 * (may be NULL) goes on each frame's second line, followed by the frame
 * number when there are several. */
MM_API int mm_xyz_write(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                 size_t nframes, const char *comment, mm_err *err);

/* One frame of that: its comment line carries "frame NUMBER" when number
 * is not 0; xyz may be NULL (the atoms' own). */
MM_API int mm_xyz_write_frame(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                              const char *comment, size_t number, mm_err *err);

/* One line "x y z r" per sphere, %.17g: reading the file back (strtod)
 * gives the same doubles bit for bit, so the spheres analysed again give
 * the same topology. */
MM_API int mm_xyzr_write(FILE *f, const mm_spheres *s, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
