/* formats/psf.h — CHARMM, NAMD and X-PLOR protein structure files (PSF).
 *
 * A PSF is a topology: atoms (ids, segment ids, residue numbers and names,
 * atom names and types, charges, masses) and bonds, but no coordinates, so
 * molmorph takes one only as the topology of a trajectory (--top).  The
 * header flags select the column layout of the atom lines: standard
 * (I8,1X,A4,...) or EXT (I10,1X,A8,...); CHEQ columns and X-PLOR's
 * alphanumeric atom types are read alike, and a line whose fields are all
 * present (the NAMD habit) is read by whitespace instead of columns.  The
 * element comes from the mass (the nearest standard atomic mass within 0.1
 * u), else from the atom name; a massless particle (a virtual site) is
 * "X".  The chain is the segment id when that is one
 * character, or its last letter for the CHARMM-GUI names PROA, DNAB, RNAC,
 * HETD, ...; otherwise blank.  Bonds (!NBOND) become the molecule's CONECT
 * list (atom serials).  Sections after !NBOND are not read.  Coordinates
 * are all zero.
 */
#ifndef MM_FORMATS_PSF_H
#define MM_FORMATS_PSF_H

#include "core/api.h"
#include "core/mol.h"
#include "formats/lines.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads a PSF from an opened line reader (the caller keeps and closes it).
 * *out is the caller's (mm_mol_free), set only on success; its format is
 * "psf".  Errors: MM_EPARSE (file:line: what), MM_EEMPTY (no atoms),
 * MM_EIO, MM_ENOMEM. */
MM_API int mm_psf_read_lines(mm_lines *r, mm_mol **out, mm_err *err);

/* The element symbol ("C", "Fe") whose standard atomic mass is nearest to
 * mass within 0.1 u, or NULL (virtual sites, united atoms, repartitioned
 * hydrogens).  The symbol is a static string. */
MM_API const char *mm_psf_element_from_mass(double mass);

#ifdef __cplusplus
}
#endif

#endif
