/* formats/trr.h — GROMACS TRR trajectories (full-precision coordinates,
 * velocities and forces; the atoms come from a topology file).
 *
 * Our own reader of the XDR layout (HACKING.md, "XTC codec"): single and
 * double precision, frames with or without box, coordinates, velocities
 * and forces.  Opening walks the frame headers once and builds an index, so
 * mm_trr_read_frame(k) seeks straight to frame k.  Units as MDAnalysis
 * gives them: coordinates and box in Å, velocities in Å/ps, forces in
 * kJ/(mol Å).  At least one frame must hold coordinates; frames without
 * them are counted and flagged (mm_trr_frame_flags).  A malformed header
 * is an error naming the file, frame and byte offset; a trailing frame cut
 * short is left out with a warning.  The handle owns its open file;
 * mm_trr_close releases it.
 */
#ifndef MM_FORMATS_TRR_H
#define MM_FORMATS_TRR_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "formats/traj.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_trr mm_trr;

#define MM_TRR_BOX 1
#define MM_TRR_X 2
#define MM_TRR_V 4
#define MM_TRR_F 8
#define MM_TRR_DOUBLE 16

/* Opens a TRR and indexes its frames.  *out is the caller's, set only on
 * success (mm_trr_close).  Errors: MM_EIO, MM_EPARSE, MM_EUNSUP (blocks we
 * do not read), MM_EEMPTY (no complete frame, or none with coordinates),
 * MM_ENOMEM. */
MM_API int mm_trr_open(const char *path, mm_trr **out, mm_err *err);

MM_API size_t mm_trr_natoms(const mm_trr *t);
MM_API size_t mm_trr_nframes(const mm_trr *t);
MM_API int mm_trr_truncated(const mm_trr *t);
MM_API const char *mm_trr_warning(const mm_trr *t);   /* NULL, or one sentence (owned by t) */

/* What frame k holds: MM_TRR_BOX | MM_TRR_X | ... (0 for k out of range). */
MM_API int mm_trr_frame_flags(const mm_trr *t, size_t k);

/* Reads frame k (0-based): xyz, v and f (3 * natoms doubles each) may each
 * be NULL; asking for one the frame lacks is MM_EINVAL.  meta may be NULL.
 * One thread at a time per handle. */
MM_API int mm_trr_read_frame(mm_trr *t, size_t k, double *xyz, double *v, double *f,
                             mm_traj_meta *meta, mm_err *err);

/* Releases the handle and closes its file; accepts NULL. */
MM_API void mm_trr_close(mm_trr *t);

#ifdef __cplusplus
}
#endif

#endif
