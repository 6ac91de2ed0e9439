/* core/morph.h — interpolated frames between two matched conformations.
 *
 * Each pair k (an A sphere a_k matched with a B sphere b_k) becomes one
 * particle.  B is first brought into A's frame by the inverse of the global
 * rigid transform xf (A onto B).  In that common frame every rigid group
 * (usually one residue) moves as a body — the rotation interpolated by
 * slerp about its centroid, the residual of each particle added linearly so
 * that the end is exact — and the frame is then restored towards the
 * chemistry of the ends (core/quality.h: bond lengths, bond angles as 1-3
 * distances, peptide planarity and CA chirality as signed volumes, and a
 * steric relief of non-bonded heavy atoms), every target interpolated
 * between its end values.  Finally the global motion is applied as a
 * rotation by slerp about pivot plus a linear translation.  Frame 0 is A
 * exactly and the last frame is B exactly (in B's coordinates).  Each
 * frame's quality is measured, and that of plain linear interpolation
 * after the fit beside it.
 *
 * Frames are computed a few at a time and handed to a callback in order
 * (mm_morph_stream), so memory does not grow with the number of frames;
 * mm_morph_run collects them all.
 *
 * Ownership: the input is borrowed for the call; the result is the
 * caller's (mm_morph_result_free).
 */
#ifndef MM_CORE_MORPH_H
#define MM_CORE_MORPH_H

#include <stddef.h>

#include "core/api.h"
#include "core/align.h"
#include "core/bonds.h"
#include "core/domains.h"
#include "core/err.h"
#include "core/mol.h"
#include "core/quality.h"
#include "core/interp.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_MORPH_NOGROUP ((size_t)-1)

typedef struct mm_morph_input {
    size_t npairs;
    const double *a;          /* 3 * npairs: A's particle positions */
    const double *b;          /* 3 * npairs: B's particle positions */
    const double *ra, *rb;    /* npairs radii (NULL: radii not morphed) */
    const size_t *group;      /* npairs rigid-group ids or MM_MORPH_NOGROUP; NULL: none */
    const mm_bond *bonds;     /* bonds between particles (indices < npairs) */
    size_t nbonds;
    mm_xform xf;              /* global rigid motion, A onto B */
    double pivot[3];          /* where the global rotation turns (A's rigid part centroid) */
    const mm_atom *atoms;     /* npairs records naming the particles (NULL: names unknown,
                                 no planarity or chirality restraints) */
} mm_morph_input;

typedef struct mm_morph_opts {
    size_t frames;            /* >= 2, default 50 */
    int method;               /* MM_INTERP_* (core/interp.h), default MM_INTERP_CORKSCREW */
    int rate;                 /* MM_RATE_*, default MM_RATE_LINEAR */
    int domains;              /* find domains even when the method needs none */
    double stagger;           /* corkscrew: domains' start offsets (core/interp.h), default 0.15 */
    int rigid_groups;         /* interpolate groups as bodies (default 1) */
    int restore_bonds;        /* restore bond lengths in each frame (default 1) */
    int iterations;           /* restoration sweeps per frame (default 200) */
    int restore_angles;       /* with restore_bonds: also 1-3 distances, planarity and
                                 chirality (default 1; 0: bonds only, as before) */
    int relief;               /* steric relief of non-bonded heavy atoms (default 1) */
    int quality;              /* measure every frame's quality and linear's (default 1) */
} mm_morph_opts;

/* Fills *o with the defaults above. */
MM_API void mm_morph_opts_default(mm_morph_opts *o);

typedef struct mm_morph_result {
    double *xyz;              /* frames * npairs * 3 */
    double *r;                /* frames * npairs radii, or NULL */
    size_t frames;
    double max_bond_dev;      /* largest distance of a bond outside its end-point range (Å) */
    double max_ca_dev;        /* the same for CA–CA pseudo-bonds */
    double linear_max_bond_dev; /* what straight-line interpolation would give */
    mm_quality_row *quality;  /* frames rows (with opts.quality), else NULL */
    mm_quality_row *linear_quality; /* the same for linear interpolation after the fit */
    mm_quality_row worst, linear_worst; /* the worst over the path of each */
    double ca_rmsd;           /* CA RMSD of A against B after the fit (all pairs when no CA) */
    double *displacement;     /* npairs: each particle's distance A to B after the fit */
    double t_restore, t_quality; /* seconds spent restoring and measuring, summed over
                                    frames (and threads) */
    mm_domains_result *domains; /* owned; NULL unless corkscrew or opts.domains */
} mm_morph_result;

/* Receives frame f (0-based, in order) of a streamed morph: xyz 3 * npairs,
 * r npairs radii or NULL; both are valid during the call only.  Returns
 * MM_OK to go on, else a status (with err filled) that stops the morph. */
typedef int (*mm_morph_frame_fn)(void *user, size_t f, const double *xyz, const double *r,
                                 mm_err *err);

/* Computes opts->frames frames of in->npairs particles (o NULL: defaults).
 * Coordinates in Å; particle k of frame f is xyz[3 * (f * npairs + k)].
 * *out is the caller's, set only on success (mm_morph_result_free).
 * Errors: MM_EINVAL (fewer than 2 frames), MM_ENOMEM. */
MM_API int mm_morph_run(const mm_morph_input *in, const mm_morph_opts *o, mm_morph_result **out,
                 mm_err *err);

/* As mm_morph_run, but hands each frame to fn instead of keeping it:
 * (*out)->xyz and ->r are NULL, the rest as mm_morph_run's.  Errors: those
 * of mm_morph_run and whatever fn returns. */
MM_API int mm_morph_stream(const mm_morph_input *in, const mm_morph_opts *o, mm_morph_frame_fn fn,
                           void *user, mm_morph_result **out, mm_err *err);

/* Releases r and its arrays; accepts NULL. */
MM_API void mm_morph_result_free(mm_morph_result *r);

#ifdef __cplusplus
}
#endif

#endif
