/* core/domains.h — rigid domains and hinge (bending) residues between two
 * matched conformations, after DynDom (Hayward and Berendsen 1998).
 *
 * Residues are the particles' groups (one id per residue, as
 * core/particles.h gives them), in order of id, which is chain order.  B is
 * first superposed onto A on all backbone atoms (N, CA, C; every atom when
 * no names are given).  Each residue gets the rotation vector (axis times
 * angle, degrees) of the best fit of the backbone atoms of a window of
 * `window` consecutive residues centred on it (shorter at chain ends and
 * breaks).  The rotation vectors are clustered by k-means (k = 2 ..
 * max_domains; seeds by farthest point from the mean, so deterministic);
 * runs along the chain shorter than min_segment residues join the
 * neighbouring cluster whose mean is closest.  A clustering is accepted when
 * every cluster has >= min_size residues and, for every pair of clusters,
 * the ratio of inter-domain motion (RMS displacement of the second
 * cluster's backbone atoms under its motion relative to the first) to
 * intra-domain motion (the pooled RMSD of both clusters' own fits) is >=
 * min_ratio; the largest accepted k wins (none: one domain).
 *
 * Hinge (bending) residues: around each place where the domain changes
 * along the chain, the residues within a window's half-width whose rotation
 * vector lies farther from their own domain's mean than twice that domain's
 * RMS spread (at least the two residues at the boundary).
 *
 * Each domain's motion is given relative to the fixed domain (the largest):
 * superposing B onto A by the fixed domain, the domain turns by `angle`
 * about the screw axis (unit `axis` through `point`, the point of the axis
 * nearest the domain's centroid) and shifts by `shift` along it.
 *
 * Ownership: inputs are borrowed for the call; the result is the caller's
 * (mm_domains_free).
 */
#ifndef MM_CORE_DOMAINS_H
#define MM_CORE_DOMAINS_H

#include <stddef.h>

#include "core/api.h"
#include "core/align.h"
#include "core/err.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_domains_opts {
    size_t window;       /* residues per sliding window, default 5 */
    size_t min_size;     /* residues per domain, default 20 */
    size_t min_segment;  /* shortest run kept along the chain, default 5 */
    size_t max_domains;  /* default 5 */
    double min_ratio;    /* inter/intra motion, default 1.0 (DynDom's) */
} mm_domains_opts;

MM_API void mm_domains_opts_default(mm_domains_opts *o);

typedef struct mm_domain {
    size_t nres;         /* residues in the domain */
    double angle;        /* degrees, relative to the fixed domain */
    double axis[3];      /* unit screw axis */
    double point[3];     /* a point of the axis (nearest the centroid) */
    double shift;        /* Å along the axis */
    double rmsd;         /* Å, of the domain's own fit (backbone) */
    mm_xform xf;         /* the domain's motion A onto B in A's frame */
} mm_domain;

typedef struct mm_domains_result {
    size_t nres;         /* residues (groups) */
    size_t n;            /* particles */
    size_t *res_of;      /* n: residue of each particle, or (size_t)-1 */
    size_t *first;       /* nres: first particle of each residue */
    int *label;          /* nres: domain of each residue */
    unsigned char *hinge;/* nres: 1 for a hinge (bending) residue */
    double *rotvec;      /* 3 * nres: window rotation vectors (degrees) */
    size_t ndomains;
    mm_domain *d;        /* ndomains */
    size_t fixed;        /* the domain the others move against */
    mm_xform global;     /* the backbone fit of B onto A (B into A's frame) */
} mm_domains_result;

/* Domains of n particles at a (A) and b (B), grouped by group[] (ids; a
 * MM_MORPH_NOGROUP-like (size_t)-1 is no residue) with atom records atoms
 * (NULL: no names, so every atom is backbone and every residue one chain);
 * o NULL: defaults.  Errors: MM_EINVAL (fewer than 3 residues),
 * MM_ENOMEM. */
MM_API int mm_domains_find(size_t n, const double *a, const double *b, const size_t *group,
                           const mm_atom *atoms, const mm_domains_opts *o,
                           mm_domains_result **out, mm_err *err);

/* Screw parameters of a rigid motion: angle (degrees), unit axis, the point
 * of the axis nearest near[3], and the shift along the axis. */
MM_API void mm_domains_screw(const mm_xform *xf, const double near[3], double *angle,
                             double axis[3], double point[3], double *shift);

/* Releases r; accepts NULL. */
MM_API void mm_domains_free(mm_domains_result *r);

#ifdef __cplusplus
}
#endif

#endif
