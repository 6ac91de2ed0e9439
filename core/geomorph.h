/* core/geomorph.h — progressive morph: the level of detail refines while
 * the morph runs (paper section 6; README.md, `molmorph morph`, --progressive).
 *
 * Particles are the level-0 pairs (a, b) of a match, as for mm_morph_run.
 * For a particle and a hierarchy level j, its sphere at time t is
 *   S_j(t) = G(t) · [(1 − t) · A_j + t · B'_j],  radius (1 − t) rA_j + t rB_j,
 * where A_j is A's level-j ancestor of a (the level-j sphere whose subtree
 * holds a), B_j is B's level-j ancestor of b (B's root when B has fewer
 * levels), B'_j is B_j brought into A's frame by the inverse of xf, and G(t)
 * is the global motion mm_align_xform_lerp(xf, pivot, t) — the same
 * composition as the atom-level morph.  At level 0, S_0 is the atom-level
 * morph itself (rigid residues and restored bonds: the caller's frames).
 *
 * Frame f of F (0-based, t = f / (F − 1)) shows level λ = L·(1 − t), going
 * linearly from the start level L at the first frame to 0 at the last.  With
 * k = floor(λ) and u = λ − k, a particle is displayed as
 *   (1 − u) · S_k(t) + u · S_{k+1}(t)   (centre and radius alike),
 * so a level-(k+1) sphere moves and shrinks into its children while λ goes
 * from k+1 to k: the particles of a parent coincide while it is shown and
 * separate continuously, there are no jumps, and every frame has the same
 * particles.  The level index of frame f is ceil(λ): the level being split
 * (non-increasing with f).  Hence:
 *   first frame  every particle at the centre of A's level-L ancestor of its
 *                A atom, radius that sphere's radius (A at level L, exactly);
 *   last frame   the caller's last atom-level frame (B's atoms exactly, in
 *                B's coordinates) with B's atom radii.
 *
 * Ownership: the input is borrowed for the call; the result is the caller's
 * (mm_geomorph_result_free).
 */
#ifndef MM_CORE_GEOMORPH_H
#define MM_CORE_GEOMORPH_H

#include <stddef.h>

#include "core/api.h"
#include "core/align.h"
#include "core/err.h"
#include "core/hierarchy.h"
#include "core/match.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_geomorph_input {
    const mm_hierarchy *ha, *hb;  /* hierarchies of A's and B's spheres */
    size_t npairs;
    const mm_match_pair *pairs;   /* level-0 indices (a in ha, b in hb) */
    mm_xform xf;                  /* global rigid motion, A onto B */
    double pivot[3];              /* where the global rotation turns */
    size_t start_level;           /* L, < ha->nlevels */
    size_t frames;                /* F >= 2 */
    const double *xyz0;           /* F * npairs * 3: the atom-level frames
                                     (mm_morph_result.xyz of the same pairs) */
} mm_geomorph_input;

typedef struct mm_geomorph_result {
    size_t frames, npairs, start_level;
    size_t start_spheres;         /* A's spheres at the start level */
    double *xyz;                  /* frames * npairs * 3 */
    double *r;                    /* frames * npairs */
    double *lambda;               /* frames: the continuous level λ */
    size_t *level;                /* frames: ceil(λ) */
} mm_geomorph_result;

/* The lowest level of h with at most max_spheres spheres (the root's level
 * when none has). */
MM_API size_t mm_geomorph_start_level(const mm_hierarchy *h, size_t max_spheres);

/* Errors: MM_EINVAL (frames < 2, a start level beyond A's levels, a pair
 * out of range), MM_ENOMEM.  *out is set only on success. */
MM_API int mm_geomorph_run(const mm_geomorph_input *in, mm_geomorph_result **out, mm_err *err);

/* Releases r and its arrays; accepts NULL. */
MM_API void mm_geomorph_result_free(mm_geomorph_result *r);

#ifdef __cplusplus
}
#endif

#endif
