/* core/particles.h — morph preparation: the particles of a morph (one per
 * matched pair, with A's atom records, residue groups and the bonds among
 * them, or the spheres of one hierarchy level), the morph input they give
 * (with the pivot of the global rotation), and the progressive
 * (level-of-detail) set-up that geomorphs a morph through the hierarchies.
 *
 * Units: Å.  Indices: 0-based; particle k is pair k of the match (or of the
 * level); atom serials are k + 1.
 * Ownership: an mm_particles owns its arrays (mm_particles_free); the morph
 * input filled by mm_particles_morph_input borrows p's arrays.
 */
#ifndef MM_CORE_PARTICLES_H
#define MM_CORE_PARTICLES_H

#include "core/api.h"

#include <stddef.h>

#include "core/bonds.h"
#include "core/err.h"
#include "core/geomorph.h"
#include "core/match.h"
#include "core/mol.h"
#include "core/morph.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A residue of one side with atoms the match left unpaired. */
typedef struct mm_particles_residue {
    char chain[8], resname[8];
    int resseq;
    char icode;               /* ' ' when none */
    size_t atoms;             /* its unpaired atoms (before any carrying) */
    int carried;              /* MM_CARRY_NONE, _BY_NAME (paired with a same-named B
                                 residue) or _RIGID (moved with the residues binding it) */
} mm_particles_residue;

enum { MM_CARRY_NONE = 0, MM_CARRY_BY_NAME = 1, MM_CARRY_RIGID = 2 };

#define MM_CARRY_CONTACT 4.5  /* Å: the residues that bind a ligand in A */

typedef struct mm_particles {
    size_t n;
    double *a, *b;         /* 3 * n: positions in A and in B */
    double *ra, *rb;       /* n radii in A and in B */
    size_t *group;         /* n rigid groups (a residue's first selected atom) or MM_MORPH_NOGROUP */
    mm_atom *atoms;        /* n atom records (A's; "S"/"SPH" for hierarchy spheres) */
    mm_bond *bonds;        /* bonds among the particles, inferred from A */
    size_t nbonds;
    size_t n_pairs;        /* particles 0 .. n_pairs-1 are the match's pairs; the rest carried */
    mm_particles_residue *unmatched_a, *unmatched_b; /* residues with unpaired atoms */
    size_t n_unmatched_a, n_unmatched_b;
} mm_particles;

/* The atom pairs of r (a and b: the inputs r was matched from).  Errors:
 * MM_ENOMEM, those of mm_bonds_infer; *p is zeroed on failure. */
MM_API int mm_particles_from_atoms(const mm_match_input *a, const mm_match_input *b,
                            const mm_match_result *r, mm_particles *p, mm_err *err);

/* Lists the residues of a and b with atoms r left unpaired and, with
 * carry, appends A's unpaired hetero residues (ligands, cofactors, ions;
 * water is not selected) to p as particles: each atom paired with the
 * same-named atom of an unpaired B residue of the same name when there is
 * one, the others moved with the rigid motion that fits the pairs within
 * MM_CARRY_CONTACT of the residue in A onto their B atoms (r's global
 * motion when fewer than 3).  A carried residue is its own rigid group and
 * keeps A's bonds.  p made by mm_particles_from_atoms from a, b and r.
 * Errors: MM_ENOMEM, those of mm_bonds_infer (p may then hold part of
 * the carried particles: free it). */
MM_API int mm_particles_carry(const mm_match_input *a, const mm_match_input *b,
                              const mm_match_result *r, int carry, mm_particles *p, mm_err *err);

/* The sphere pairs of one hierarchy level of a shape match (mm_match_lod):
 * no groups, no bonds, radius in the B-factor. */
MM_API int mm_particles_from_level(const mm_match_result *r, const mm_match_level *lv, mm_particles *p,
                            mm_err *err);

/* Zeroes p after freeing its arrays; accepts an already zeroed p. */
MM_API void mm_particles_free(mm_particles *p);

/* The morph input of p under r's global motion.  With atoms (p made by
 * mm_particles_from_atoms), the rotation turns about the centroid of the
 * rigid part (r->rigid), else about the origin. */
MM_API void mm_particles_morph_input(const mm_particles *p, const mm_match_result *r, int atoms,
                              mm_morph_input *in);

/* Progressive morph: geomorphs the atom-level frames of mr through A's and
 * B's hierarchies (r's, built here from sph_a and sph_b when r has none),
 * starting at level lod (< 0: the first level with <= 64 spheres), and puts
 * the geomorphed centres and radii in place of mr's.  *g (caller frees)
 * gets the levels; *t_hierarchy the seconds spent building hierarchies.
 * Errors: MM_EINVAL (lod beyond A's levels), those of the hierarchy and the
 * geomorph. */
MM_API int mm_particles_progressive(const mm_match_result *r, const mm_spheres *sph_a,
                             const mm_spheres *sph_b, const mm_morph_input *in, int lod,
                             mm_morph_result *mr, mm_geomorph_result **g, double *t_hierarchy,
                             mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
