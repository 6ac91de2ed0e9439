/* core/align.h — rigid superposition: weighted least-squares fit, robust
 * (inlier) fit, trimmed ICP, and rotation utilities for morphing.
 *
 * Conventions.  Points are packed xyz triples (p[3*i .. 3*i+2]).  A rotation
 * is a 3×3 row-major proper rotation matrix (det = +1, never a reflection).
 * A transform maps p to scale · R p + t; a fit "of A onto B" gives the
 * transform with b_i ≈ scale · R a_i + t.  Quaternions are (w, x, y, z),
 * unit length, with w >= 0.
 *
 * Fits are Horn's closed form (HACKING.md, "Algorithms: rigid fit"): always
 * a proper rotation, never a reflection; among equally good rotations of a
 * degenerate input (collinear, coincident or single points) the one of
 * smallest angle.
 *
 * Ownership: all arrays are caller-owned; nothing here keeps a pointer after
 * returning.  Results are written only on success.
 */
#ifndef MM_CORE_ALIGN_H
#define MM_CORE_ALIGN_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "core/kdtree.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_xform {
    double R[9];   /* proper rotation, row-major */
    double t[3];   /* translation, applied after rotation and scale */
    double scale;  /* uniform scale, 1 unless fitted with MM_ALIGN_SCALE */
} mm_xform;

/* Fit flags. */
enum {
    MM_ALIGN_SCALE = 1u  /* also fit a uniform scale (Umeyama/Horn) */
};

typedef struct mm_align_result {
    mm_xform xf;
    double rmsd_before;  /* weighted RMSD of the pairs as given */
    double rmsd_after;   /* weighted RMSD after applying xf to A */
    double weight;       /* total weight of the pairs used */
} mm_align_result;

/* Sets *xf to the identity (R = I, t = 0, scale 1). */
MM_API void mm_xform_identity(mm_xform *xf);
/* out = scale · R p + t; out may alias p. */
MM_API void mm_xform_apply(const mm_xform *xf, const double p[3], double out[3]);
/* Applies xf to n points; out may alias in. */
MM_API void mm_xform_apply_n(const mm_xform *xf, size_t n, const double *in,
                      double *out);
/* out = second ∘ first (first applied first); out may alias either. */
MM_API void mm_xform_compose(const mm_xform *second, const mm_xform *first,
                      mm_xform *out);

/* Weighted least-squares fit of a onto b (n pairs; w may be NULL for unit
 * weights).  Weights must be finite and >= 0 with a positive sum; pairs of
 * weight 0 are ignored.  flags: 0 or MM_ALIGN_SCALE.  Returns MM_OK,
 * MM_EEMPTY (n == 0) or MM_EINVAL (NULL arrays, non-finite values, negative
 * or all-zero weights). */
MM_API int mm_align_fit(size_t n, const double *a, const double *b, const double *w,
                 unsigned flags, mm_align_result *out, mm_err *err);

/* Weighted RMSD between xf(a_i) and b_i (w may be NULL); 0 when the total
 * weight is 0. */
MM_API double mm_align_rmsd(size_t n, const double *a, const double *b,
                     const double *w, const mm_xform *xf);

/* ---- rotations ---- */

/* Quaternion (w >= 0) of a proper rotation (Shepperd's method). */
MM_API void mm_align_rotation_to_quat(const double R[9], double q[4]);
/* Rotation of q (normalised first; the zero quaternion gives identity). */
MM_API void mm_align_quat_to_rotation(const double q[4], double R[9]);
/* The rotation a fraction t of the way from the identity to R along the
 * shortest arc (slerp): same axis, t times the angle (t may lie outside
 * [0, 1]).  For a 180° rotation the axis is the one R's quaternion gives. */
MM_API void mm_align_rotation_lerp(const double R[9], double t, double out[9]);
/* Angle in degrees, in [0, 180], of the rotation taking R1 to R2
 * (that is, of R1ᵀ R2). */
MM_API double mm_align_rotation_angle(const double R1[9], const double R2[9]);
/* The transform a fraction t of the way from identity to xf for morphing:
 * rotation by slerp, scale linear (1 + t·(scale − 1)), and the translation
 * chosen so that the pivot point (usually A's centroid) moves on the straight
 * line from pivot to xf(pivot), so frames turn about the body, not about
 * the origin.  t = 0 gives identity, t = 1 gives xf. */
MM_API void mm_align_xform_lerp(const mm_xform *xf, const double pivot[3], double t,
                         mm_xform *out);

/* ---- robust paired fit: the largest part that moves as one body ---- */

typedef struct mm_robust_opts {
    double cutoff;         /* Å; inliers have residual <= cutoff (<= 0: off) */
    double k_median;       /* also residual <= k · median inlier residual
                              (<= 0: off); at least one criterion must be on */
    double drop_fraction;  /* share of the inliers dropped per trimming step */
    double min_fraction;   /* never fewer inliers than this share (and 3) */
    int max_iter;          /* bound on fits in the growing phase */
    unsigned flags;        /* MM_ALIGN_SCALE or 0 */
} mm_robust_opts;

/* cutoff 2.0 Å, k_median off, drop_fraction 0.1, min_fraction 0.1,
 * max_iter 100, no scale. */
MM_API void mm_robust_opts_default(mm_robust_opts *o);

typedef struct mm_robust_result {
    mm_align_result fit;  /* fit and RMSDs over the inliers only */
    double rmsd_all;      /* weighted RMSD of all pairs under fit.xf */
    size_t n_inliers;
    int iterations;       /* number of fits performed */
    int converged;        /* 1: every inlier within the threshold and the
                             inlier set stable; 0: stopped at a bound */
} mm_robust_result;

/* Finds the inlier set and its fit.  Trimming phase: fit on the current
 * inliers and drop the worst drop_fraction of those above the threshold,
 * until every inlier is within it (dropping gradually keeps one bad initial
 * compromise fit from deciding everything).  Growing phase: re-admit every
 * pair within the threshold under the current fit and refit, until the set
 * no longer changes.  inlier (caller-owned, n entries, may be NULL) gets
 * 1/0.  Ties in residual are broken by index.  Errors as mm_align_fit. */
MM_API int mm_align_robust(size_t n, const double *a, const double *b,
                    const double *w, const mm_robust_opts *opts,
                    mm_robust_result *out, unsigned char *inlier, mm_err *err);

/* ---- trimmed ICP (unpaired point sets) ---- */

typedef struct mm_icp_opts {
    double keep_fraction;  /* share of A's points kept per iteration, (0, 1] */
    int max_iter;          /* bound on refits */
    double tol;            /* Å; stop when the trimmed RMSD improves less */
} mm_icp_opts;

/* keep_fraction 0.6, max_iter 100, tol 1e-7. */
MM_API void mm_icp_opts_default(mm_icp_opts *o);

typedef struct mm_icp_result {
    mm_xform xf;
    double rmsd;       /* trimmed RMSD of xf: closest keep_fraction of the
                          nearest-neighbour distances from xf(A) to B */
    size_t n_kept;
    int iterations;
    int converged;     /* 1: stopped on tol, 0: on max_iter */
} mm_icp_result;

/* Trimmed ICP (Chetverikov et al. 2002) of a (na points) onto b (nb points)
 * from the transform start (NULL: identity).  Each iteration pairs every
 * transformed a_i with its nearest b_j, keeps the closest keep_fraction
 * (at least min(na, 3); ties by index), and refits rotation and translation
 * on them; the scale stays start's.  The trimmed RMSD never increases.
 * tree_b may be NULL (built internally) or a tree over exactly b.  Returns
 * MM_OK, MM_EEMPTY (na or nb is 0), MM_EINVAL, MM_ENOMEM. */
MM_API int mm_align_icp(size_t na, const double *a, size_t nb, const double *b,
                 const mm_kdtree *tree_b, const mm_xform *start,
                 const mm_icp_opts *opts, mm_icp_result *out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
