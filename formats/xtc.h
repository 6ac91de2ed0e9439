/* formats/xtc.h — GROMACS XTC trajectories (compressed coordinates; the
 * atoms come from a topology file such as a PDB).
 *
 * Decoded by our own implementation of the published xdr3dfcoord codec
 * (HACKING.md, "XTC codec"); no library.  Opening walks the file once and
 * builds an index of frame offsets from each frame's byte count, without
 * decompressing, so mm_xtc_read_frame(k) seeks straight to frame k.
 * Coordinates come out in Å (the file's nm x 10), the box too.  Every frame
 * must hold the first frame's atom count.  A frame whose header or data is
 * malformed is an error naming the file, frame and byte offset; a trailing
 * frame cut short is left out with a warning (mm_xtc_warning).  Memory is
 * O(atoms + frames).  The handle owns its open file; mm_xtc_close releases
 * it.
 *
 * The writer streams: mm_xtc_writer_open, one mm_xtc_writer_frame per
 * frame, mm_xtc_writer_close.  It compresses at the given precision (1000,
 * i.e. 0.001 nm, is GROMACS' default); frames of 9 atoms or fewer are
 * stored uncompressed, as the format says.
 */
#ifndef MM_FORMATS_XTC_H
#define MM_FORMATS_XTC_H

#include <stddef.h>
#include <stdio.h>

#include "core/api.h"
#include "core/err.h"
#include "formats/traj.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_xtc mm_xtc;

/* Opens an XTC and indexes its frames.  *out is the caller's, set only on
 * success (mm_xtc_close).  Errors: MM_EIO, MM_EPARSE (not an XTC, or a
 * malformed frame), MM_EEMPTY (no complete frame), MM_ENOMEM. */
MM_API int mm_xtc_open(const char *path, mm_xtc **out, mm_err *err);

MM_API size_t mm_xtc_natoms(const mm_xtc *x);
MM_API size_t mm_xtc_nframes(const mm_xtc *x);       /* complete frames */
MM_API int mm_xtc_truncated(const mm_xtc *x);        /* 1 when a cut last frame was left out */
MM_API const char *mm_xtc_warning(const mm_xtc *x);  /* NULL, or one sentence (owned by x) */

/* Reads frame k (0-based): xyz gets 3 * natoms doubles (Å); meta, when not
 * NULL, the step, time and box.  One thread at a time per handle. */
MM_API int mm_xtc_read_frame(mm_xtc *x, size_t k, double *xyz, mm_traj_meta *meta, mm_err *err);

/* Releases the handle and closes its file; accepts NULL. */
MM_API void mm_xtc_close(mm_xtc *x);

typedef struct mm_xtc_writer mm_xtc_writer;

/* Creates path for frames of natoms atoms at precision (values per nm; 0
 * means 1000).  *out is the caller's, set only on success. */
MM_API int mm_xtc_writer_open(const char *path, size_t natoms, double precision,
                              mm_xtc_writer **out, mm_err *err);

/* The same on a stream the caller opened and keeps (name for messages);
 * mm_xtc_writer_close then flushes f but does not close it. */
MM_API int mm_xtc_writer_begin(FILE *f, const char *name, size_t natoms, double precision,
                               mm_xtc_writer **out, mm_err *err);

/* Appends one frame: xyz in Å; meta may be NULL (step = frame number, time
 * = step, no box).  The box comes from meta->box, or from meta->cell when
 * the box is all zero.  MM_EINVAL when a coordinate does not fit the
 * precision (about 2e6 nm at 1000) or is not finite. */
MM_API int mm_xtc_writer_frame(mm_xtc_writer *w, const double *xyz, const mm_traj_meta *meta,
                               mm_err *err);

/* Flushes (and closes, when w opened it) the file and frees w, also on
 * error; accepts NULL.  Any write error so far makes it fail (MM_EIO). */
MM_API int mm_xtc_writer_close(mm_xtc_writer *w, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
