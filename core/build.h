/* core/build.h — molecules built from idealized geometry: the demo data
 * and the analytic shapes of the tests.  Each returns a new mm_mol that
 * the caller owns.
 */
#ifndef MM_CORE_BUILD_H
#define MM_CORE_BUILD_H

#include "core/api.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Poly-alanine of n residues (N, CA, C, O, CB each) with every residue at
 * backbone dihedrals phi, psi (degrees) and omega 180, from Engh & Huber
 * bond lengths and angles; L chirality.  Chain A, residues 1..n. */
MM_API int mm_build_polyala(int n, double phi, double psi, mm_mol **out, mm_err *err);

/* Buckminsterfullerene: the 60 vertices of a truncated icosahedron with
 * edge bond length bond (Å), centred on the origin. */
MM_API int mm_build_c60(double bond, mm_mol **out, mm_err *err);

/* An open (n, m) carbon nanotube of about length Å along z, C–C 1.42 Å. */
MM_API int mm_build_nanotube(int n, int m, double length, mm_mol **out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
