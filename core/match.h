/* core/match.h — correspondence between two conformations (DESIGN.md,
 * "Matching"): pairs of spheres plus the rigid superposition of A onto B.
 *
 * Modes (opts.mode):
 *   MM_MATCH_NAMES     atoms with the same chain, residue number, insertion
 *                      code, residue name and atom name.  A key that occurs
 *                      several times on a side pairs its k-th occurrence in
 *                      A with its k-th occurrence in B.
 *   MM_MATCH_SEQUENCE  each chain's residue sequence is aligned globally
 *                      (core/seqalign: Needleman–Wunsch, BLOSUM62, affine
 *                      gaps, end gaps free); chains are paired by id, the
 *                      rest by best alignment score; then atoms by name
 *                      inside aligned residues.  Non-polymer residues
 *                      (ligands, ions) pair by names when their keys agree.
 *   MM_MATCH_SHAPE     the paper's hierarchical matcher as DESIGN.md
 *                      completes it (see "Shape matching" below).  Only the
 *                      spheres are used: names are never looked at.
 *   MM_MATCH_AUTO      names when at least names_min (0.9) of the smaller
 *                      side's atoms have a same-named partner whose key is
 *                      unique on both sides AND no polymer residue has the
 *                      same chain, number and insertion code but another
 *                      residue name on the other side (that is a mutant or
 *                      a renumbered chain: DESIGN sends mutants to
 *                      sequence); else sequence when both sides are
 *                      polymers (half of their atoms or more in polymer
 *                      residues) and the alignment covers at least
 *                      seq_min_coverage (0.5) of the smaller side's polymer
 *                      residues; else shape.  result->why says which and why.
 *
 * Whatever the mode, the superposition result->xf is fitted on the final
 * pairs robustly (mm_align_robust with opts.robust: trimmed and iterated,
 * the largest part that moves as one body), and result->rigid marks the
 * pairs of that part.
 *
 * Indices.  Sphere i of a side is the i-th entry of its mm_spheres, which
 * for spheres from mm_select_spheres is the i-th selected atom (policy
 * order).  Every pair (a, b) uses those 0-based indices.
 *
 * Shape matching.
 *  1. Hierarchies of both sides (mm_hierarchy_build; mm_hierarchy_signatures
 *     when c2 > 0), unless the caller passes them.
 *  2. Global alignment.  Translation takes A's root centre to B's (scale =
 *     ratio of root radii only with opts.scale).  Rotations: n_rotations
 *     samples of a super-Fibonacci spiral (uniform on SO(3), deterministic),
 *     each scored by the share of A's sphere centres (at most 4000, evenly
 *     strided) inside B's union inflated by 1 Å, on a 0.5 Å voxel grid.
 *     Candidates: the best n_refine samples at least 20° apart (three times
 *     as many when c2 or c4 steer), the paper's exhaustive assignment of
 *     the coarsest spheres (the finest step with at most 6 spheres a side,
 *     every injective assignment, best volume-weighted fit), and with
 *     c4 > 0 and 3 user pairs or more the fit of the user pairs.  Each is
 *     refined by trimmed ICP (mm_align_icp, closest 60%) on at most 600 of
 *     A's centres and scores
 *       overlap − c2 · Dt(coarse) − c4 · violated user pairs,
 *     where overlap is the exact share of A's centres inside B's union,
 *     Dt(coarse) sums Dt over the assignment the candidate induces (by the
 *     offset power distance alone) at every coarse step with at most 64
 *     spheres a side, and a user pair is violated when its two spheres do
 *     not overlap after the transform.  The best score wins (equal scores:
 *     the lower trimmed ICP RMSD); the winner is polished by ICP on all of
 *     A's centres.  Never a reflection.
 *  3. Progressive refinement.  Steps go from the roots down; step s uses
 *     level max(0, nlevels − 1 − s) of each side (a level-0 sphere is its
 *     own child when the other side is deeper).  Every group of matched
 *     spheres (a star: one sphere and its partners) hands down its
 *     children; edges between the children weigh
 *       W = c1·π̂ + c2·Dt + c3·|Va − Vb| / V̄ + c4·fu,
 *     with π̂ = (π + 2·ra·rb) / r̄² = (d² − (ra − rb)²) / r̄², where
 *     π = d² − ra² − rb² is the power distance after the current transform
 *     (d between centres, A's radius scaled), r̄² the mean squared radius and
 *     V̄ the mean volume of the two levels.  π itself is negative for
 *     overlapping spheres and lowest for big ones; the offset 2·ra·rb makes
 *     equal concentric spheres cost 0 (a constant offset would let a small
 *     and a large atom 1.3 Å apart beat two small atoms 0.3 Å apart), and
 *     dividing by r̄² makes levels comparable, so one dimensionless
 *     tolerance serves every level.  Dt = w1·|β1a − β1b| + w2·|β2a − β2b|
 *     (hierarchy signatures); fu = number of user pairs for which exactly
 *     one of the two spheres contains its atom.  No edge above the
 *     tolerance.  Assignments are solved by mm_lap_solve.  A sphere may only
 *     gain a partner whose partners all have no other partner, so pairs are
 *     one-to-one or one-to-many, never many-to-many.  Order (one-to-one
 *     first): (a) in every group, unmatched against unmatched within the
 *     tolerance; (b) migration: a sphere still unmatched takes the best
 *     unmatched sphere of the other side anywhere at that level within the
 *     tolerance (k-d tree); (c) in every group, unmatched against unmatched
 *     beyond the tolerance; (d) one assignment between all unmatched
 *     spheres of the level, edges up to 16 × tolerance (skipped above 1200
 *     a side); (e) the paper's passes: A's unmatched children against every
 *     open child of B in the group, repeated until all are matched, then
 *     the same for B's leftovers; (f) migration to matched spheres; (g) the
 *     best edge in the group ignoring the tolerance, then the nearest
 *     sphere of the level; so every sphere of both sides ends up matched.
 *     After each step the rotation is refitted on all matched centres
 *     (robust fit, cutoff max(2 Å, r̄)) and kept when it does not raise the
 *     trimmed ICP RMSD of A's atoms.  With opts.local, every subtree under
 *     a sphere of A's first level with at least local_nodes spheres gets
 *     its own rigid motion, refitted the same way on its own pairs and kept
 *     when it does not raise its own atoms' trimmed RMSD (hinge motions).
 *
 * Ownership.  Inputs are borrowed for the call only.  A result is the
 * caller's and is freed with mm_match_result_free; hierarchies it built are
 * owned by it, hierarchies the caller passed stay the caller's and must
 * outlive the result if the caller reads result->ha/hb.
 */
#ifndef MM_CORE_MATCH_H
#define MM_CORE_MATCH_H

#include <stddef.h>

#include "core/api.h"
#include "core/align.h"
#include "core/err.h"
#include "core/hierarchy.h"
#include "core/mol.h"
#include "core/select.h"
#include "core/spheres.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    MM_MATCH_AUTO = 0,
    MM_MATCH_NAMES = 1,
    MM_MATCH_SEQUENCE = 2,
    MM_MATCH_SHAPE = 3
};

/* One side.  sph is required.  mol and sel (sel->n == sph->n, sel->atom[i]
 * the atom of sphere i) are needed by names and sequence and for the name
 * statistics; they may be NULL for pure shapes.  hier, when not NULL, is a
 * hierarchy built from exactly sph (with signatures when c2 > 0). */
typedef struct mm_match_input {
    const mm_mol *mol;
    const mm_selection *sel;
    const mm_spheres *sph;
    const mm_hierarchy *hier;
} mm_match_input;

typedef struct mm_match_opts {
    int mode;              /* MM_MATCH_* (AUTO) */
    double c1, c2, c3, c4; /* weights of π̂, Dt, volume, user pairs (1 0 0 0) */
    double w1, w2;         /* weights of |Δβ1|, |Δβ2| inside Dt (1 1) */
    double tolerance;      /* no edge with W above it (0.5: for atoms of
                              average size, centres about 1.2 Å apart) */
    int scale;             /* 1: fit a uniform scale too (0) */
    int local;             /* 1: one rigid motion per coarse subtree (0) */
    size_t local_nodes;    /* coarse level for local: first with at least
                              this many spheres on A's side (8) */
    size_t n_rotations;    /* rotation samples (4096) */
    size_t n_refine;       /* sampled rotations refined by ICP (8) */
    const size_t (*user)[2]; /* user pairs (a_index, b_index), borrowed */
    size_t n_user;
    double names_min;      /* auto: share needed for names (0.9) */
    double seq_min_coverage; /* auto: coverage needed for sequence (0.5) */
    mm_robust_opts robust; /* final rigid fit (mm_robust_opts_default) */
} mm_match_opts;

MM_API void mm_match_opts_default(mm_match_opts *o);

typedef struct mm_match_pair {
    size_t a, b;
} mm_match_pair;

/* The pairs between spheres of A's level level_a and B's level level_b at
 * one step of the shape matcher. */
typedef struct mm_match_level {
    size_t level_a, level_b;
    size_t n;
    mm_match_pair *pairs;  /* sorted by (a, b) */
} mm_match_level;

typedef struct mm_match_result {
    int mode;              /* the mode used (never AUTO) */
    char why[512];         /* one line for humans */
    mm_xform xf;           /* rigid (+ scale) superposition of A onto B */
    size_t n;              /* pairs */
    mm_match_pair *pairs;  /* sorted by (a, b) */
    unsigned char *rigid;  /* n: 1 for pairs of the rigid part */
    size_t n_rigid;
    double rmsd_before;    /* all pairs, coordinates as given */
    double rmsd_after;     /* all pairs under xf */
    double rmsd_rigid;     /* rigid part under xf */
    size_t n_one_to_one;   /* pairs whose two spheres have no other partner */
    size_t n_one_to_many;  /* the others */
    size_t unmatched_a, unmatched_b; /* spheres without a pair (0 in shape) */
    size_t symmetric_swaps; /* names/sequence: pairs whose B partner was
                               swapped with its symmetric twin (a flipped
                               Phe/Tyr ring, Asp/Glu carboxylate, Arg
                               guanidinium), then refitted */
    /* sequence mode (and auto when it tried sequence) */
    size_t residues_aligned;   /* aligned polymer residue pairs */
    double seq_coverage;       /* of the smaller side's polymer residues */
    double seq_identity;
    double names_share;        /* auto/names: share with a unique same-named
                                  partner (smaller side) */
    /* name statistics, computed after the fact when both mols are given */
    int have_names;
    double name_agreement; /* share of pairs with the same full name key */
    double same_residue;   /* share of pairs in the same residue */
    /* timings in seconds (CLOCK_MONOTONIC) */
    double t_hierarchy, t_signatures, t_alignment, t_matching, t_total;
    /* shape mode: hierarchies (owned or borrowed, see ownership above) and
     * the pairs of every step, roots first; the last step is level 0 of
     * both sides and holds the same pairs as `pairs`. */
    const mm_hierarchy *ha, *hb;
    size_t nsteps;
    mm_match_level *steps;
    double overlap;        /* shape: share of A's centres inside B's union
                              under the chosen global alignment */
    mm_xform xf_global;    /* shape: that global alignment (before the
                              refinement's refits) */
    mm_xform xf_shape;     /* shape: the matcher's transform after the last
                              refit (xf is the robust fit on the pairs) */
    int owns_ha, owns_hb;  /* internal */
} mm_match_result;

/* Matches a onto b.  o may be NULL (defaults).  Errors: MM_EINVAL (missing
 * spheres, names or sequence without mol/sel, sizes that disagree, a user
 * pair out of range, a passed hierarchy without signatures when c2 > 0),
 * MM_EEMPTY (no sphere, or names/sequence found no pair), MM_ENOMEM, and
 * whatever the hierarchy or the fits return.  *out is set only on success. */
MM_API int mm_match(const mm_match_input *a, const mm_match_input *b,
             const mm_match_opts *o, mm_match_result **out, mm_err *err);

MM_API void mm_match_result_free(mm_match_result *r);

/* The step of a shape result whose A side is hierarchy level k (for
 * morphing at level of detail k); NULL when there is none (not shape mode,
 * or k beyond A's levels).  For k = 0 it is the last step. */
MM_API const mm_match_level *mm_match_lod(const mm_match_result *r, size_t k);

/* The name of a mode ("auto", "names", "sequence", "shape"), and the mode
 * of a name (-1 when unknown). */
MM_API const char *mm_match_mode_name(int mode);
MM_API int mm_match_mode_parse(const char *name);

#ifdef __cplusplus
}
#endif

#endif
