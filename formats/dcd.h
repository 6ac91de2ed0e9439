/* formats/dcd.h — CHARMM/NAMD DCD trajectories (coordinates only; the atoms
 * come from a topology file such as a PDB).
 *
 * Both byte orders, the CHARMM flavour (with optional unit-cell records and
 * the 4th-dimension flag) and the X-PLOR/NAMD flavour.  Files with fixed
 * atoms are refused with a clear error.  The frame count comes from the file
 * size, never from the header (which is often wrong); a trailing partial
 * frame is left out and reported by mm_dcd_truncated.  The handle owns its
 * open file; mm_dcd_close releases it.
 */
#ifndef MM_FORMATS_DCD_H
#define MM_FORMATS_DCD_H

#include <stddef.h>

#include "core/err.h"

typedef struct mm_dcd mm_dcd;

int mm_dcd_open(const char *path, mm_dcd **out, mm_err *err);

size_t mm_dcd_natoms(const mm_dcd *d);
size_t mm_dcd_nframes(const mm_dcd *d);       /* complete frames in the file */
long mm_dcd_header_frames(const mm_dcd *d);   /* what the header claims */
int mm_dcd_has_cell(const mm_dcd *d);
int mm_dcd_truncated(const mm_dcd *d);        /* 1 when a partial frame was left out */

/* Reads frame k (0-based) into xyz (3 * natoms doubles, Å) and, when cell is
 * not NULL and the file has unit cells, the cell (a, b, c, alpha, beta,
 * gamma) into cell; without a cell record cell is filled with zeros.  Safe
 * to call from one thread at a time per handle. */
int mm_dcd_read_frame(mm_dcd *d, size_t k, double *xyz, double *cell, mm_err *err);

void mm_dcd_close(mm_dcd *d);

/* Writes a CHARMM-flavour DCD (native byte order unless swap) of nframes
 * frames of natoms atoms, for tests and exports; cells may be NULL. */
int mm_dcd_write(const char *path, size_t natoms, size_t nframes, const double *xyz,
                 const double *cells, int swap, mm_err *err);

#endif
