/* formats/source_track.h — the tracking pipeline on any multi-frame input:
 * frames of an mm_source loaded (one thread), selected by a policy, turned
 * into spheres and analysed in parallel chunks, their tracks linked into an
 * mm_tracking_result (core/tracking.h).  Deterministic: the result does not
 * depend on the thread count, and when frames fail the error is the lowest
 * frame's (loading or analysis), prefixed with its label where the analysis
 * failed. */
#ifndef MM_FORMATS_SOURCE_TRACK_H
#define MM_FORMATS_SOURCE_TRACK_H

#include "core/api.h"

#include <stddef.h>

#include "core/err.h"
#include "core/select.h"
#include "core/track.h"
#include "core/tracking.h"
#include "formats/source.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Called after each chunk with the frames done so far and the total. */
typedef void (*mm_source_progress_fn)(size_t done, size_t total, void *ctx);

/* Tracks every frame of src.  policy: the selection of every frame (its
 * model is replaced by each frame's); source: the name the report gives
 * the input; progress may be NULL.  *out (caller frees with
 * mm_tracking_result_free) is set only on success.  Errors: those of the
 * source, the selection, the analysis, MM_ENOMEM. */
MM_API int mm_source_track(mm_source *src, const char *source, const mm_policy *policy,
                    const mm_track_opts *to, mm_source_progress_fn progress, void *ctx,
                    mm_tracking_result **out, mm_err *err);

/* The same in memory O(atoms + tracks), whatever the number of frames:
 * frames are loaded and analysed in windows of 32 (of each only the
 * selected atoms are copied), linked one by one (mm_tracking_stream) and
 * handed to sink (may be NULL) as they are linked, then freed.  *out holds
 * the tracks and their info but no frames (frames NULL). */
MM_API int mm_source_track_stream(mm_source *src, const char *source, const mm_policy *policy,
                                  const mm_track_opts *to, mm_source_progress_fn progress,
                                  void *ctx, mm_tracking_sink sink, void *sink_ctx,
                                  mm_tracking_result **out, mm_err *err);

/* Frames are analysed in blocks of this many (the streaming window). */
#define MM_SOURCE_TRACK_CHUNK 32

/* Analyses frames [k0, k0 + n) of src into out[0..n) (analysed and kept,
 * as core/tracking.h's mm_tracking_frame_keep_atoms leaves them; the
 * caller frees them with mm_tracking_frame_free, also on failure).  When
 * frames fail, the lowest one's error.  mm_source_track_chunk is the
 * default (ctx unused); a distributed run (molmorph/mpi_track.h) gives
 * one that receives blocks analysed elsewhere. */
typedef int (*mm_source_chunk_fn)(void *ctx, mm_source *src, size_t k0, size_t n,
                                  const mm_policy *policy, mm_tracking_frame *out, mm_err *err);
MM_API int mm_source_track_chunk(void *ctx, mm_source *src, size_t k0, size_t n,
                                 const mm_policy *policy, mm_tracking_frame *out, mm_err *err);

/* mm_source_track_stream with the blocks of MM_SOURCE_TRACK_CHUNK frames
 * (starting at multiples of it) analysed by chunk(chunk_ctx, ...) (NULL:
 * mm_source_track_chunk). */
MM_API int mm_source_track_stream_chunks(mm_source *src, const char *source,
                                         const mm_policy *policy, const mm_track_opts *to,
                                         mm_source_progress_fn progress, void *ctx,
                                         mm_source_chunk_fn chunk, void *chunk_ctx,
                                         mm_tracking_sink sink, void *sink_ctx,
                                         mm_tracking_result **out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
