/* core/quality.h — the chemistry of a morph's frames: what a frame must keep
 * (bond lengths, bond angles as 1-3 distances, peptide planarity, CA
 * chirality, room between non-bonded heavy atoms), its restoration towards
 * those restraints, and the per-frame quality report that MolProbity-style
 * checks read (clashes, CA and peptide breaks, chirality inversions, ω,
 * angle deviations, tau, Ramachandran outliers).
 *
 * A topology is built once from the particles' atom records (NULL: names
 * unknown, only bonds and the angles between them are used), their bonds,
 * and the two end conformations a and b (b in any rigid frame: only
 * distances, angles and signed volumes are read).  Every restraint's target
 * at progress t is interpolated between its two end values, so frame 0 and
 * frame 1 need no correction.
 *
 * Units: Å and degrees.  Ownership: the topology copies what it needs; the
 * caller frees it (mm_quality_topo_free); arrays passed in are borrowed.
 */
#ifndef MM_CORE_QUALITY_H
#define MM_CORE_QUALITY_H

#include <stddef.h>

#include "core/api.h"
#include "core/bonds.h"
#include "core/err.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_QUALITY_CLASH 2.2          /* non-bonded heavy-atom pair closer than this: a clash */
#define MM_QUALITY_CA_BREAK 4.2       /* consecutive CA farther apart: a chain break */
#define MM_QUALITY_PEPTIDE_BREAK 2.0  /* C–N peptide bond longer: broken (no inference bonds it) */
#define MM_QUALITY_RELIEF 3.0         /* relief keeps non-bonded heavy pairs this far, or as far as the ends */
#define MM_QUALITY_TAU 111.2          /* N-CA-C ideal (Engh & Huber) */
#define MM_QUALITY_TAU_TOL 8.1        /* tau outlier beyond ideal +- this (about 3 sigma) */

typedef struct mm_quality_topo mm_quality_topo;

/* One frame's quality.  "Beyond the ends" means beyond the range the two
 * end conformations span for that quantity (0 when inside). */
typedef struct mm_quality_row {
    size_t clashes;           /* heavy pairs beyond 1-4 closer than MM_QUALITY_CLASH (not
                                 copies of one atom: pairs within 0.5 Å at an end) */
    double closest;           /* the closest such pair (Å; 3 when none within 3 Å) */
    size_t ca_breaks;         /* CA–CA pseudo-bonds longer than MM_QUALITY_CA_BREAK */
    size_t peptide_breaks;    /* C–N peptide bonds longer than MM_QUALITY_PEPTIDE_BREAK */
    size_t chirality_inversions; /* CA whose N-CA-C-CB improper has the other sign than at both ends */
    double omega_max;         /* largest ω deviation from planar (0 or 180°) */
    double omega_beyond;      /* largest ω deviation from planar beyond the ends' */
    double angle_mean_dev;    /* mean bond-angle deviation beyond the ends' range */
    size_t angles_off10;      /* bond angles more than 10° beyond the ends' range */
    size_t tau_outliers;      /* tau outside 111.2 +- 8.1° where inside at both ends */
    double rama_disallowed;   /* fraction of residues with (phi, psi) outside the allowed boxes */
    double max_bond_dev;      /* largest covalent bond length beyond the ends' range (Å) */
    double restore_rmsd;      /* RMS displacement by restoration from the interpolated frame */
} mm_quality_row;

/* The topology of n particles.  atoms: n records (NULL allowed); bonds as
 * mm_bonds_infer / mm_bonds_join give them; a, b: 3n end positions.
 * *out is the caller's, set only on success.  Errors: MM_ENOMEM. */
MM_API int mm_quality_topo_create(size_t n, const mm_atom *atoms, const mm_bond *bonds,
                                  size_t nbonds, const double *a, const double *b,
                                  mm_quality_topo **out, mm_err *err);

/* Releases q; accepts NULL. */
MM_API void mm_quality_topo_free(mm_quality_topo *q);

/* Counts of what q restrains: bonds, angles, planarity and chirality
 * volumes, residues with phi and psi (any pointer may be NULL). */
MM_API void mm_quality_topo_counts(const mm_quality_topo *q, size_t *bonds, size_t *angles,
                                   size_t *volumes, size_t *residues);

/* Moves x (3n, the frame at progress t in the ends' frame) towards the
 * restraints by iterative projection: at most sweeps Gauss–Seidel sweeps
 * in a fixed order over bonds, 1-3 distances, volumes (ω planarity,
 * carbonyl planarity, CA chirality) and, with relief, the non-bonded heavy
 * pairs closer than their relief distance.  Deterministic.  Errors:
 * MM_ENOMEM. */
MM_API int mm_quality_restore(const mm_quality_topo *q, double t, int sweeps, int relief,
                              double *x, mm_err *err);

/* The quality of frame x (3n).  Errors: MM_ENOMEM. */
MM_API int mm_quality_measure(const mm_quality_topo *q, const double *x, mm_quality_row *row,
                              mm_err *err);

/* The worst of n rows, field by field (n >= 1); restore_rmsd the largest. */
MM_API void mm_quality_worst(const mm_quality_row *rows, size_t n, mm_quality_row *worst);

/* Whether the inputs look unrelated (1) or not (0): sequence identity
 * below 0.30 (the twilight zone of pairwise alignment, Rost 1999; pass a
 * negative identity when unknown), an RMSD after the fit above 12 Å (AdK
 * closed -> open, one of the larger domain motions known, is 7.9 Å over all
 * pairs after the core fit), or a rigid part of less than a fifth of the
 * pairs (AdK: 47%; AdK -> 1ATP: 10%).  why (size len) gets the reason. */
MM_API int mm_quality_unrelated(double identity, double rmsd_after, double rigid_fraction,
                                char *why, size_t len);

#ifdef __cplusplus
}
#endif

#endif
