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

#ifdef __cplusplus
extern "C" {
#endif

#define MM_BOND_TOLERANCE 0.45

typedef struct mm_bond {
    size_t i, j;
    int kind;          /* MM_BOND_COVALENT or MM_BOND_CA */
} mm_bond;

enum { MM_BOND_COVALENT = 0, MM_BOND_CA = 1 };

/* Bonds among the atoms m->atoms[idx[0..n-1]] at their coordinates xyz
 * (3n; NULL to use the atoms' own). */
MM_API int mm_bonds_infer(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                   mm_bond **bonds, size_t *nbonds, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
