/* core/match_impl.h — internal interface between the core/match*.c files
 * (not part of the library's API; include only from core/match*.c).
 *
 *   core/match.c         mm_match: options, the auto decision, the final
 *                        robust fit, statistics, the result
 *   core/match_names.c   names and sequence pairing
 *   core/match_shape.c   shape mode: hierarchies, global alignment
 *   core/match_refine.c  shape mode: progressive refinement
 *   core/match_symm.c    names made arbitrary by side-chain symmetry
 *   core/match_domains.c shape mode: piecewise-rigid moving domains
 *
 * Ownership: a pair vector owns its array (mm_pairvec_free); everything
 * else is borrowed for the duration of a call.
 */
#ifndef MM_CORE_MATCH_IMPL_H
#define MM_CORE_MATCH_IMPL_H

#include <stddef.h>

#include "core/kdtree.h"
#include "core/match.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_pairvec {
    mm_match_pair *v;
    size_t n, cap;
} mm_pairvec;

int mm_pairvec_push(mm_pairvec *p, size_t a, size_t b);
void mm_pairvec_sort(mm_pairvec *p);
void mm_pairvec_free(mm_pairvec *p);

/* The level of hierarchy h at step s of the progressive refinement (steps
 * go from the root down; a level-0 sphere is its own child once h is
 * exhausted). */
static inline size_t mm_match_step_level(const mm_hierarchy *h, size_t s)
{
    return s < h->nlevels ? h->nlevels - 1 - s : 0;
}

/* Names and sequence: in every residue whose atoms come in equivalent
 * pairs (Phe and Tyr ring CD1/CD2 with CE1/CE2, Asp OD1/OD2, Glu OE1/OE2,
 * Arg NH1/NH2), paired name to name or already twin to twin, swaps the B
 * partners of each such pair when xf brings A's atoms closer to them
 * swapped.  Needs both mols; returns the number of pairs changed (pairs
 * stay sorted by a). */
size_t mm_match_symmetric_swaps(const mm_match_input *a,
                                const mm_match_input *b, const mm_xform *xf,
                                mm_match_pair *pairs, size_t n);

/* Names: pairs every atom whose key has a partner (k-th occurrence with
 * k-th occurrence); *unique counts the A atoms whose key occurs exactly
 * once on each side. */
int mm_match_by_names(const mm_match_input *a, const mm_match_input *b,
                      mm_pairvec *out, size_t *unique, mm_err *err);

/* Polymer residues found at the same chain, number and insertion code on
 * both sides but with different residue names (mutations, renumbering). */
int mm_match_residue_conflicts(const mm_match_input *a,
                               const mm_match_input *b, size_t *out,
                               mm_err *err);

typedef struct mm_seq_stats {
    size_t residues_aligned;
    size_t identical;
    size_t polymer_a, polymer_b;   /* polymer residues of each side */
    int polymers;                  /* both sides count as polymers */
    double coverage, identity;
    size_t chains_paired;
} mm_seq_stats;

/* Sequence: chain by chain alignment, then atoms by name. */
int mm_match_by_sequence(const mm_match_input *a, const mm_match_input *b,
                         mm_pairvec *out, mm_seq_stats *st, mm_err *err);

/* Shape: fills r->ha/hb (and ownership), r->steps, r->overlap, the shape
 * timings, and the atom pairs into out. */
int mm_match_by_shape(const mm_match_input *a, const mm_match_input *b,
                      const mm_match_opts *o, mm_match_result *r,
                      mm_pairvec *out, mm_err *err);

/* ---- shared by match_shape.c and match_refine.c ---- */

/* A voxel occupancy grid of a union of balls (each inflated by margin). */
typedef struct mm_occgrid mm_occgrid;
int mm_occgrid_create(const mm_spheres *s, double margin, double h,
                      mm_occgrid **out, mm_err *err);
/* 1 when p lies inside the (inflated) union, as seen by the grid. */
int mm_occgrid_inside(const mm_occgrid *g, const double p[3]);
void mm_occgrid_free(mm_occgrid *g);
/* Share of the n points xyz, transformed by xf, inside the union. */
double mm_occgrid_overlap(const mm_occgrid *g, const mm_xform *xf, size_t n,
                          const double *xyz);

/* What the progressive refinement needs. */
typedef struct mm_shape_ctx {
    const mm_hierarchy *h[2];
    const mm_spheres *s[2];
    const mm_match_opts *o;
    size_t *pos[2];          /* inverse of h[k]->leaves */
    const mm_occgrid *occ;   /* B's exact union */
    const mm_kdtree *tree_b; /* B's level-0 centres */
    mm_xform xf;             /* current global transform of A onto B */
    double overlap;          /* of xf */
} mm_shape_ctx;

/* Trimmed RMSD (the ICP measure): the closest 60% of the nearest-neighbour
 * distances from xf(a_i) to B's level-0 centres, over the level-0 spheres
 * idx[0..n) of A (idx NULL: all of them).  work holds n doubles. */
double mm_shape_trimmed_rmsd(const mm_shape_ctx *c, const mm_xform *xf,
                             size_t n, const size_t *idx, double *work);

/* Number of user pairs contradicted by the pair (a at A's level la, b at
 * B's level lb): exactly one of the two spheres contains its atom. */
double mm_shape_fu(const mm_shape_ctx *c, size_t la, size_t a, size_t lb,
                   size_t b);

/* Dt of two nodes. */
double mm_shape_dt(const mm_match_opts *o, const mm_hnode *a,
                   const mm_hnode *b);

/* Runs the progressive refinement from the roots to level 0 under c->xf
 * (updated as it refits); fills r->steps / r->nsteps and the final pairs. */
int mm_shape_refine(mm_shape_ctx *c, mm_match_result *r, mm_pairvec *out,
                    mm_err *err);

/* Sample i of n uniform rotations (deterministic, super-Fibonacci). */
void mm_shape_rotation_sample(size_t i, size_t n, double R[9]);

/* Piecewise-rigid domains (core/match_domains.c): after the refinement
 * under c->xf, finds the groups that move against the rest, places each by
 * its own global search, and when there is at least one replaces out's
 * pairs by per-domain assignments; r->shape_domains is the number of
 * moving domains found (0: out untouched), r->parts / r->part_of the parts
 * (without moving domains one part, c->xf).  r->part_of is r's. */
int mm_shape_domains(const mm_shape_ctx *c, mm_match_result *r, mm_pairvec *out,
                     mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
