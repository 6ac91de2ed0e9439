/* formats/dcd.h — CHARMM/NAMD DCD trajectories (coordinates only; the atoms
 * come from a topology file such as a PDB).
 *
 * Both byte orders, the CHARMM flavour (with optional unit-cell records and
 * the 4th-dimension flag) and the X-PLOR/NAMD flavour.  Files with fixed
 * atoms are refused with a clear error.  The frame count comes from the file
 * size, never from the header (which is often wrong).  The body must agree
 * with the header's layout (atom count, unit-cell and 4-D flags): the first
 * and last whole frames' record markers are checked, and a body that ends
 * between two records of a frame is an error (MM_EPARSE naming the file,
 * frame and record).  Two disagreements are only warnings, given as one
 * sentence by mm_dcd_warning for the caller to show: a trailing frame cut
 * inside a record (left out; also mm_dcd_truncated) and a header frame
 * count other than the file's.  The handle owns its open file;
 * mm_dcd_close releases it.
 */
#ifndef MM_FORMATS_DCD_H
#define MM_FORMATS_DCD_H

#include <stddef.h>
#include <stdio.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_dcd mm_dcd;

/* Opens a DCD and reads its header.  *out is the caller's, set only on
 * success (mm_dcd_close).  Errors: MM_EIO, MM_EPARSE (not a DCD),
 * MM_EUNSUP (fixed atoms), MM_EEMPTY, MM_ENOMEM. */
MM_API int mm_dcd_open(const char *path, mm_dcd **out, mm_err *err);

/* Atoms per frame, and the header facts below. */
MM_API size_t mm_dcd_natoms(const mm_dcd *d);
MM_API size_t mm_dcd_nframes(const mm_dcd *d);       /* complete frames in the file */
MM_API long mm_dcd_header_frames(const mm_dcd *d);   /* what the header claims */
MM_API int mm_dcd_has_cell(const mm_dcd *d);
MM_API int mm_dcd_truncated(const mm_dcd *d);        /* 1 when a partial frame was left out */
/* The header's clock: the step of the first frame (ISTART), the steps
 * between frames (NSAVC) and the integration time step in ps (DELTA, kept
 * in AKMA units); frame k is step istart + k * nsavc at time
 * step * dt_ps (as MDAnalysis reads it).  Returns 1 when the header gives
 * a positive step and time step, else 0 (outputs untouched). */
MM_API int mm_dcd_timing(const mm_dcd *d, long *istart, long *nsavc, double *dt_ps);
MM_API const char *mm_dcd_warning(const mm_dcd *d);  /* NULL, or the warnings (owned by d) */

/* Reads frame k (0-based) into xyz (3 * natoms doubles, Å) and, when cell is
 * not NULL and the file has unit cells, the cell (a, b, c, alpha, beta,
 * gamma) into cell; without a cell record cell is filled with zeros.  Safe
 * to call from one thread at a time per handle. */
MM_API int mm_dcd_read_frame(mm_dcd *d, size_t k, double *xyz, double *cell, mm_err *err);

/* Releases the handle and closes its file; accepts NULL. */
MM_API void mm_dcd_close(mm_dcd *d);

/* Writes a CHARMM-flavour DCD (native byte order unless swap) of nframes
 * frames of natoms atoms, for tests and exports; cells may be NULL. */
MM_API int mm_dcd_write(const char *path, size_t natoms, size_t nframes, const double *xyz,
                 const double *cells, int swap, mm_err *err);

/* The streaming pieces of that writer (formats/write.h uses them): the
 * header, one frame (xyz: 3 * natoms doubles; cell NULL, or the six values
 * of mm_dcd_read_frame, then the header must say cells), and the frame
 * count patched into a header already written to the seekable file fd
 * (when the count given to the header turned out wrong).  f and fd stay
 * the caller's.  Errors: MM_EIO, MM_EINVAL (over 2^31 atoms or frames),
 * MM_ENOMEM. */
MM_API int mm_dcd_write_header(FILE *f, size_t natoms, size_t nframes, int cells, int swap,
                               mm_err *err);
MM_API int mm_dcd_write_frame(FILE *f, size_t natoms, const double *xyz, const double *cell,
                              int swap, mm_err *err);
MM_API int mm_dcd_write_nframes(int fd, size_t nframes, int swap, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
