/* core/morph_chain.h — a morph through waypoints: A -> B -> C -> ...
 *
 * The same particles are at every waypoint (the caller chains each atom's
 * partners from one input to the next).  Segment s morphs waypoint s into
 * waypoint s + 1 with mm_morph_stream (its own global motion xf[s], the
 * rotation about the centroid of waypoint s), and every frame goes to the
 * callback as it comes, numbered along the whole path: the first segment
 * gives all its frames, each later one all but its first (which is the
 * previous segment's last).  So memory does not grow with the number of
 * frames.  The frames are split as evenly as they go, the earlier
 * segments taking the remainder (mm_morph_chain_frames).
 *
 * Ownership: the input is borrowed for the call; the results are the
 * caller's (mm_morph_result_free each).
 */
#ifndef MM_CORE_MORPH_CHAIN_H
#define MM_CORE_MORPH_CHAIN_H

#include <stddef.h>

#include "core/api.h"
#include "core/align.h"
#include "core/bonds.h"
#include "core/err.h"
#include "core/mol.h"
#include "core/morph.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_morph_chain_input {
    size_t npairs;
    size_t nsegments;          /* >= 1; there are nsegments + 1 waypoints */
    const double *const *xyz;  /* nsegments + 1 arrays of 3 * npairs: the particles at each */
    const mm_xform *xf;        /* nsegments: segment s's global motion, waypoint s onto s + 1 */
    const size_t *group;       /* as in mm_morph_input (NULL: none) */
    const mm_bond *bonds;
    size_t nbonds;
    const mm_atom *atoms;      /* npairs records naming the particles, or NULL */
} mm_morph_chain_input;

/* The number of frames of segment s (its first included) when a path of
 * frames frames has nsegments segments. */
MM_API size_t mm_morph_chain_frames(size_t frames, size_t nsegments, size_t s);

/* Streams o->frames frames (o NULL: defaults; at least nsegments + 1)
 * through every waypoint to fn, frame f of the path as f.  On success
 * segments[s] (the caller's array of nsegments pointers) is segment s's
 * result and *out the whole path's: frames, and the largest bond, CA and
 * linear deviations over the segments; their xyz and r are NULL, and *out
 * has no quality, displacement or domains.  Errors: MM_EINVAL (too few
 * frames or segments), MM_ENOMEM, and whatever fn returns. */
MM_API int mm_morph_chain_stream(const mm_morph_chain_input *in, const mm_morph_opts *o,
                                 mm_morph_frame_fn fn, void *user, mm_morph_result **segments,
                                 mm_morph_result **out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
