/* core/interp.h — where every particle of a morph is at time t, before the
 * per-frame restoration (core/morph.c) and the global motion.
 *
 * All positions are in A's frame (B already brought into it).  Methods:
 *  - residue: each residue (rigid group) moves as a body by slerp about its
 *    centroid (done in core/morph.c, which owns the group fits);
 *  - corkscrew: each domain (core/domains.h) moves relative to the fixed
 *    (largest) domain by a screw motion, angle and shift along the axis
 *    scaled by t, on top of the fixed domain's own (small) screw motion;
 *    hinge residues blend the motions of the domains on either side,
 *    weighted by their place along the hinge, as ChimeraX's morph does;
 *    with a stagger S > 0 the domains do not move together: the moving
 *    domains, in order of rotation angle (largest first), start at
 *    S·i/(m − 1) (rank i of m) and each takes 1 − S of the time (a DIMS
 *    path of AdK opens the LID, the larger rotation, before the NMP);
 *  - linear: straight lines.
 * Every method adds t times each particle's residual (B minus its rigid
 * image), so t = 0 is A and t = 1 is B exactly.
 * Rates map the frame fraction f to t (as ChimeraX `morph … rate`):
 * linear t = f; ramp (ramp up: slow start) t = 1 − cos(πf/2); sinusoidal
 * (slow start and end) t = (1 − cos πf)/2.
 *
 * Ownership: mm_interp_create borrows nothing after it returns; the handle
 * is the caller's (mm_interp_free).  mm_interp_frame may run concurrently on
 * one handle.
 */
#ifndef MM_CORE_INTERP_H
#define MM_CORE_INTERP_H

#include <stddef.h>

#include "core/api.h"
#include "core/domains.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { MM_INTERP_RESIDUE = 0, MM_INTERP_CORKSCREW = 1, MM_INTERP_LINEAR = 2 };
enum { MM_RATE_LINEAR = 0, MM_RATE_RAMP = 1, MM_RATE_SINUSOIDAL = 2 };

/* "residue", "corkscrew", "linear" -> MM_INTERP_*, else -1. */
MM_API int mm_interp_method_parse(const char *s);
/* "linear", "ramp", "sinusoidal" -> MM_RATE_*, else -1. */
MM_API int mm_interp_rate_parse(const char *s);
/* The method's or rate's name ("?" when unknown). */
MM_API const char *mm_interp_method_name(int method);
MM_API const char *mm_interp_rate_name(int rate);
/* t for frame fraction f in [0, 1] under rate. */
MM_API double mm_interp_rate_apply(int rate, double f);

typedef struct mm_interp mm_interp;

/* Interpolation of n particles from a to b (both in A's frame) by method
 * (MM_INTERP_CORKSCREW or MM_INTERP_LINEAR); dom (corkscrew only, found on
 * the same particles) gives the domains and hinges; stagger in [0, 1)
 * (corkscrew only, above).  Errors: MM_EINVAL (unknown method, corkscrew
 * without dom, stagger out of range), MM_ENOMEM. */
MM_API int mm_interp_create(int method, size_t n, const double *a, const double *b,
                            const mm_domains_result *dom, double stagger, mm_interp **out,
                            mm_err *err);

/* Positions at t into x (3 * n). */
MM_API void mm_interp_frame(const mm_interp *ip, double t, double *x);

/* Releases ip; accepts NULL. */
MM_API void mm_interp_free(mm_interp *ip);

#ifdef __cplusplus
}
#endif

#endif
