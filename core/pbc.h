/* core/pbc.h — periodic boundaries: the box of a simulation, the minimum
 * image, and molecules made whole again across the box.
 *
 * A simulation writes each atom wrapped into its periodic box, so a molecule
 * that straddles a face comes out in pieces (β0 = 3 and CA–CA gaps of 79 Å
 * on a solvated frame).  mm_pbc_unwrap follows the bonds (found under the
 * minimum-image convention, core/bonds.h) breadth-first from the first atom
 * of each connected component and puts every atom at the image nearest its
 * predecessor, as `gmx trjconv -pbc mol` and MDAnalysis' unwrap do.  Each
 * atom moves by a whole number of box vectors, and an atom whose number is
 * zero keeps its coordinates bit for bit, so a structure whose molecules
 * are whole (a crystal structure's CRYST1) is left exactly as it was.
 *
 * Ownership: everything here works on the caller's arrays; nothing is
 * kept.  Output is a function of the input only (the root of a component is
 * its lowest atom index, neighbours are visited in index order).
 */
#ifndef MM_CORE_PBC_H
#define MM_CORE_PBC_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A box as three vectors (rows: a, b, c; a along x, b in the xy plane, as
 * PDB CRYST1 and DCD cells put it), their inverse and the perpendicular
 * widths (volume over the area of the opposite face). */
typedef struct mm_pbc_box {
    double h[3][3];      /* h[k] is box vector k (Å) */
    double inv[3][3];    /* fractional f = x · inv (row vector times matrix) */
    double width[3];     /* distance between the faces spanned by the other two */
} mm_pbc_box;

/* The box of a cell (a, b, c in Å; alpha, beta, gamma in degrees).  Returns
 * 1 and fills *box when the cell is a usable periodic box, 0 when it is not:
 * a placeholder such as CRYST1 1 1 1 (NMR and cryo-EM entries), a
 * non-positive length, impossible angles, or a box narrower than twice the
 * longest bond reach (no simulation box is that small, and the neighbour
 * search looks one image away only). */
MM_API int mm_pbc_box_from_cell(const double cell[6], mm_pbc_box *box);

/* The shortest image d + n·H of the vector d (n integer, written to shift
 * when it is not NULL) into out (which may be d).  Exact for any box
 * mm_pbc_box_from_cell accepts: the rounded fractional image and its 26
 * neighbours are compared. */
MM_API void mm_pbc_min_image(const mm_pbc_box *box, const double d[3], double out[3],
                             int shift[3]);

/* What unwrapping did: molecules (connected components) with at least one
 * atom moved, atoms moved, and frames that had a box and were unwrapped. */
typedef struct mm_pbc_stats {
    size_t molecules;
    size_t atoms;
    size_t frames;
} mm_pbc_stats;

/* Makes whole the molecules of the atoms m->atoms[idx[0..n-1]] at xyz (3n,
 * changed in place).  Bonds are those of mm_bonds_infer under the minimum
 * image of box.  Adds to *st (which may be NULL) the molecules and atoms
 * moved; st->frames is left to the caller. */
MM_API int mm_pbc_unwrap(const mm_mol *m, const size_t *idx, size_t n, double *xyz,
                         const mm_pbc_box *box, mm_pbc_stats *st, mm_err *err);

/* Unwraps model `model` (1-based) of m in place, in the box `cell` (a cell
 * as above; m->cell when NULL and m->has_cell).  Does nothing when there is
 * no usable box; otherwise adds the frame to st->frames.  Returns MM_EINVAL
 * for a model that does not exist. */
MM_API int mm_pbc_unwrap_model(mm_mol *m, int model, const double *cell, mm_pbc_stats *st,
                               mm_err *err);

/* The largest number of stretched bonds named by mm_pbc_stretched. */
#define MM_PBC_STRETCHED_NAMED 3

/* Bonds that a residue topology says exist and that are stretched in model
 * `model` (1-based) of m: consecutive CA–CA of one chain (residue numbers
 * i, i+1) longer than 4.2 Å, and the bonds by atom name N–CA, CA–C, C–O,
 * CA–CB within a residue, peptide C–N and nucleic O3'–P between
 * consecutive residues longer than 4 Å.  Returns how many; the first
 * MM_PBC_STRETCHED_NAMED are described in msg (size bytes, may be NULL) as
 * "A:ALA12:CA–A:GLY13:CA 79.1 Å, ...".  Without a box these are the sign of
 * molecules broken across one that the file did not give. */
MM_API size_t mm_pbc_stretched(const mm_mol *m, int model, char *msg, size_t size);

/* mm_pbc_stretched as the warning to show for an input without a box: the
 * count, the first bonds and the likely cause, as one sentence in msg.
 * Returns the count (msg is "" for 0). */
MM_API size_t mm_pbc_stretched_warning(const mm_mol *m, int model, char *msg, size_t size);

#ifdef __cplusplus
}
#endif

#endif
