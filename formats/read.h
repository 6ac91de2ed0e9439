/* formats/read.h — read any supported structure file, and name the ones we
 * do not read.
 *
 * The format comes from `format` ("pdb", "cif", "xyz", "xyzr", "gro", "psf")
 * when not NULL; else from the content's magic bytes (DCD, XTC, TRR, TPR,
 * NetCDF, HDF5), which win over the name; else from the file name (.pdb
 * .ent .cif .mmcif .xyz .xyzr .gro .psf ..., each optionally .gz); else from the text
 * (a "PSF" header, mmCIF's "data_", MOL2, PRMTOP, SDF, the GRO layout of a
 * title, an atom count and fixed columns; a whole number on the first line
 * means XYZ, four numbers mean xyzr, anything else PDB).  Standard input
 * ("-") is PDB unless a format is given, its magic bytes say otherwise or
 * it opens an mmCIF data_ block.  A format ending in "+label" ("cif+label",
 * or "+label" alone for any detected format) reads mmCIF with its label
 * ids instead of the author ids (formats/cif.h).
 * A format molmorph knows but does not read (BinaryCIF, TPR, PRMTOP, NetCDF, DTR, MOL2, SDF, Maestro, ...) is refused with
 * MM_EUNSUP and a message naming the format and how to convert it.  All
 * formats live in one constant table in read.c.  The caller owns the
 * returned molecule.
 */
#ifndef MM_FORMATS_READ_H
#define MM_FORMATS_READ_H

#include "core/api.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads a structure (see above).  *out is the caller's, set only on
 * success (mm_mol_free).  A PSF or a trajectory is refused (MM_EUNSUP: it
 * needs the other half).  Errors: MM_EIO, MM_EPARSE (file:line: what),
 * MM_EEMPTY, MM_EINVAL (unknown format), MM_EUNSUP, MM_ENOMEM. */
MM_API int mm_read(const char *path, const char *format, mm_mol **out, mm_err *err);

/* As mm_read, also accepting a topology without coordinates (PSF; its
 * coordinates are zero): what --top of a trajectory takes. */
MM_API int mm_read_topology(const char *path, const char *format, mm_mol **out, mm_err *err);

/* The name of the format mm_read would choose for path ("pdb", "gro",
 * "dcd", "xtc", "tpr", ...; a static string), looking at its content when
 * it is a regular file (a pipe, FIFO or device is read only once, so only
 * its name counts: "" when that says nothing).  Errors: MM_EIO. */
MM_API int mm_read_detect(const char *path, const char *format, const char **name, mm_err *err);

/* The format path's name alone suggests, or NULL; static strings. */
MM_API const char *mm_read_format_from_name(const char *path);

#ifdef __cplusplus
}
#endif

#endif
