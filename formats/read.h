/* formats/read.h — read any supported structure file.
 *
 * The format comes from `format` ("pdb", "cif", "xyz", "xyzr") when not
 * NULL, else from the file name (.pdb .ent .cif .mmcif .xyz .xyzr, each
 * optionally .gz), else from the content (a data_ block header means
 * mmCIF, a whole number on the first line XYZ, four numbers xyzr, anything
 * else PDB).  Standard input ("-") is PDB unless a format is given or it
 * starts with a data_ block.  A format ending in "+label" ("cif+label", or
 * "+label" alone for any detected format) reads mmCIF with its label ids
 * instead of the author ids (formats/cif.h).  The caller owns the returned
 * molecule.
 */
#ifndef MM_FORMATS_READ_H
#define MM_FORMATS_READ_H

#include "core/api.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads path (see above).  *out is the caller's, set only on success
 * (mm_mol_free).  Errors: MM_EIO, MM_EPARSE (file:line: what), MM_EEMPTY,
 * MM_EINVAL (unknown format), MM_ENOMEM. */
MM_API int mm_read(const char *path, const char *format, mm_mol **out, mm_err *err);

/* The format that mm_read would use for path, or NULL if the content must
 * decide; format names are static strings. */
MM_API const char *mm_read_format_from_name(const char *path);

#ifdef __cplusplus
}
#endif

#endif
