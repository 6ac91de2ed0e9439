/* core/match.h — correspondence between two conformations (README.md,
 * `molmorph morph`; HACKING.md, "Shape matching"): pairs of spheres plus the rigid superposition of A onto B.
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
 *   MM_MATCH_SHAPE     the paper's hierarchical matcher as molmorph
 *                      completes it (see "Shape matching" below).  Only the
 *                      spheres are used: names are never looked at.
 *   MM_MATCH_AUTO      names when at least names_min (0.9) of the smaller
 *                      side's atoms have a same-named partner whose key is
 *                      unique on both sides AND no polymer residue has the
 *                      same chain, number and insertion code but another
 *                      residue name on the other side (that is a mutant or
 *                      a renumbered chain: mutants go to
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
 * Shape matching: the hierarchies of both sides, a sampled global
 * alignment refined by trimmed ICP, then progressive refinement from the
 * roots down, so that every sphere of both sides ends up matched; the
 * algorithm is in HACKING.md, "Algorithms: shape matching".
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

/* Fills *o with the defaults given in parentheses above. */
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

/* Shape mode: a global pose that scored within 0.005 of the chosen one
 * while moving A's centres by more than 2 Å RMS (identical chains
 * permuted: the shapes cannot tell them apart). */
enum { MM_MATCH_MAX_ALT = 8, MM_MATCH_MAX_PARTS = 9 };
typedef struct mm_match_alt {
    double score;          /* the global search's score (overlap − terms) */
    double overlap;        /* share of A's centres inside B's union */
    double angle;          /* its rotation against the chosen pose's, degrees */
    double move;           /* RMS displacement of A's centres between the two, Å */
} mm_match_alt;

/* Shape mode: a part of A paired under one rigid motion (part 0 the core,
 * then the moving domains of match_domains; one part when none moved). */
typedef struct mm_match_part {
    size_t atoms;          /* A's spheres in it */
    size_t pairs;          /* final pairs whose A sphere is in it */
    mm_xform xf;           /* its motion of A onto B */
    double angle;          /* rotation of xf, degrees */
    double angle_core;     /* rotation of xf against part 0's, degrees */
    double same_residue;   /* share of its pairs in the same residue
                              (-1 when the inputs have no names) */
} mm_match_part;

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
    size_t shape_domains;  /* shape: moving domains paired by their own
                              rigid motion (0: one motion for all) */
    int owns_ha, owns_hb;  /* internal */
    /* shape: the winner first, then the poses that score as well; more
     * than one: the pose is ambiguous (the winner is the highest score,
     * ties to the lower trimmed RMSD) */
    size_t n_alternatives;
    mm_match_alt alternatives[MM_MATCH_MAX_ALT];
    /* shape: the parts and, per A sphere, its part (NULL: all in part 0) */
    size_t n_parts;
    mm_match_part parts[MM_MATCH_MAX_PARTS];
    int *part_of;          /* owned */
} mm_match_result;

/* Matches a onto b.  o may be NULL (defaults).  Errors: MM_EINVAL (missing
 * spheres, names or sequence without mol/sel, sizes that disagree, a user
 * pair out of range, a passed hierarchy without signatures when c2 > 0),
 * MM_EEMPTY (no sphere, or names/sequence found no pair), MM_ENOMEM, and
 * whatever the hierarchy or the fits return.  *out is set only on success. */
MM_API int mm_match(const mm_match_input *a, const mm_match_input *b,
             const mm_match_opts *o, mm_match_result **out, mm_err *err);

/* Releases r, its pairs and steps, and the hierarchies it built (not those
 * the caller passed); accepts NULL. */
MM_API void mm_match_result_free(mm_match_result *r);

/* The step of a shape result whose A side is hierarchy level k (for
 * morphing at level of detail k); NULL when there is none (not shape mode,
 * or k beyond A's levels).  For k = 0 it is the last step. */
MM_API const mm_match_level *mm_match_lod(const mm_match_result *r, size_t k);

/* The name of a mode ("auto", "names", "sequence", "shape"; a static
 * string), and the mode of a name (-1 when unknown). */
MM_API const char *mm_match_mode_name(int mode);
MM_API int mm_match_mode_parse(const char *name);

/* Parses a user pair 'A:chain/resseq/name=B:chain/resseq/name' (chain may
 * be empty) into the sphere indices (0-based, selection order) of the
 * selected atoms of a and b it names.  Returns MM_OK, or MM_EINVAL with a
 * message in err (a malformed pair, or no such atom); out is set only on
 * success. */
MM_API int mm_match_parse_pair(const char *text, const mm_match_input *a, const mm_match_input *b,
                        size_t out[2], mm_err *err);

/* 1 when text has the form 'A:chain/resseq/name=B:chain/resseq/name' (the
 * atoms it names are looked up later, by mm_match_parse_pair), else 0. */
MM_API int mm_match_pair_wellformed(const char *text);

#ifdef __cplusplus
}
#endif

#endif
