/* core/bonds.h — covalent bonds of a set of atoms, inferred from distances
 * (two atoms bond when closer than the sum of their covalent radii plus
 * 0.45 Å; metals are left unbonded) plus the file's CONECT records, and the
 * CA–CA pseudo-bonds of consecutive residues in a chain.
 *
 * Atoms are given as indices into a molecule; bonds come back as pairs of
 * positions in that index list (0 .. n-1), each once with i < j, sorted.
 * The caller owns *bonds (free()).
 */
#ifndef MM_CORE_BONDS_H
#define MM_CORE_BONDS_H

#include <stddef.h>

#include "core/api.h"
#include "core/mol.h"
#include "core/pbc.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_BOND_TOLERANCE 0.45

/* The longest distance a bond can have: twice the largest covalent radius
 * plus the tolerance. */
#define MM_BOND_REACH (2 * 1.39 + MM_BOND_TOLERANCE)

typedef struct mm_bond {
    size_t i, j;
    int kind;          /* MM_BOND_COVALENT or MM_BOND_CA */
} mm_bond;

enum { MM_BOND_COVALENT = 0, MM_BOND_CA = 1 };

/* Bonds among the atoms m->atoms[idx[0..n-1]] at their coordinates xyz
 * (3n; NULL to use the atoms' own). */
MM_API int mm_bonds_infer(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                   mm_bond **bonds, size_t *nbonds, mm_err *err);

/* The same under periodic boundaries: distances (covalent and CA–CA) are
 * minimum-image distances in box, so that a bond cut by a face of the box is
 * still found.  A bond found only across a face joins atoms of one residue
 * (chain, segment, number, insertion code and name) or of consecutive
 * polymer residues of one chain: in a crystal, contacts with lattice copies
 * closer than a bond (waters 1.5 Å from the protein's copy) are not bonds.  box NULL is mm_bonds_infer.  Linear in n (a k-d tree over
 * the wrapped positions, queried again at the images of atoms near a face). */
MM_API int mm_bonds_infer_box(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                              const mm_pbc_box *box, mm_bond **bonds, size_t *nbonds,
                              mm_err *err);

/* The bonds of morph particles: particle k stands for atom pa[k] of side A
 * (0 .. na-1) and atom pb[k] of side B (0 .. nb-1), and ba / bb are the
 * bonds of each side's atoms (as mm_bonds_infer gives them).  Particles k
 * and l are bonded when their atoms are bonded on both sides: a bond is a
 * length the morph keeps, and only a bond at both ends has one.  (Bonding
 * every copy of an A atom to every copy of its A neighbours, as one-to-many
 * shape pairs make copies, gave 265,680 bonds for 4 atoms against AdK.)
 * The count is at most the smaller side's sum over bonds of the copies at
 * its two ends, and the work is of that order too.  The kind is A's.
 * *out (caller frees) is sorted as mm_bonds_infer's. */
MM_API int mm_bonds_join(size_t n, const size_t *pa, const size_t *pb, size_t na, const mm_bond *ba,
                  size_t nba, size_t nb, const mm_bond *bb, size_t nbb, mm_bond **out,
                  size_t *nout, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
