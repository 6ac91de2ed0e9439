/* formats/cif.h — mmCIF / PDBx reading (through gemmi) and writing.
 *
 * The reader (formats/cif.cpp, a C++ adapter over gemmi's CIF parser) takes
 * the _atom_site loop of the first data block: every model
 * (pdbx_PDB_model_num), altlocs, insertion codes, elements, formal charges,
 * occupancy, B, the cell (_cell) and the title (_struct.title).  Atoms keep
 * the author ids (auth_asym_id, auth_seq_id, auth_comp_id, auth_atom_id), as
 * a PDB file carries them, or with label_ids the label ids (label_asym_id,
 * label_comp_id, label_atom_id, label_seq_id; where label_seq_id is '.' —
 * waters and ligands — the residue keeps auth_seq_id and its insertion
 * code, so that such residues stay apart).  An id that mm_atom cannot hold
 * (chain over 4 characters, residue over 5, atom name over 4) is an error,
 * never truncated.  Parse errors name the file and line (`file:line: what`);
 * errors in values name the atom's row.  The caller owns the molecule.
 *
 * The writer streams one _atom_site loop: mm_cif_write_begin writes the
 * header, each mm_cif_write_model one model (pdbx_PDB_model_num 1, 2, ...),
 * mm_cif_write_end nothing more than a final newline check and the release
 * of the writer.  Author and label ids are both written from the atoms'
 * ids; label_seq_id is the residue number for polymer residues and '.'
 * for the others.  The caller owns f and the atoms, which must outlive
 * the writer.
 */
#ifndef MM_FORMATS_CIF_H
#define MM_FORMATS_CIF_H

#include <stdio.h>

#include "core/api.h"
#include "core/mol.h"
#include "formats/lines.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_cif_options {
    int label_ids;   /* 1: label_* ids instead of the author ids */
} mm_cif_options;

/* Reads an mmCIF file from an opened line reader (the caller keeps and
 * closes it).  opt may be NULL (author ids).  *out is the caller's, set only
 * on success (mm_mol_free).  Errors: MM_EPARSE (file:line: what), MM_EEMPTY
 * (no _atom_site rows), MM_ENOMEM, MM_EINTERNAL. */
MM_API int mm_cif_read_lines(mm_lines *r, const mm_cif_options *opt, mm_mol **out, mm_err *err);

/* 1 when the text starts (after blank lines and comments) with a data_
 * block header: the content test for mmCIF. */
MM_API int mm_cif_sniff(const char *data, size_t len);

typedef struct mm_cif_writer mm_cif_writer;

/* Starts a file: data_<name> (name without directories and extensions;
 * "molmorph" when NULL, empty or "-") and the atom_site loop header.
 * atoms/natoms are the records of every model, borrowed and read again at
 * each mm_cif_write_model (so a caller may change them between models).
 * *out set only on success. */
MM_API int mm_cif_write_begin(FILE *f, const char *name, const mm_atom *atoms, size_t natoms,
                              mm_cif_writer **out, mm_err *err);

/* One model: coordinates xyz[3 * i] (the atoms' own when NULL) and
 * B-factors bfactor[i] (the atoms' own when NULL).  Errors: MM_EINVAL (an id
 * that cannot be written as a CIF value, a non-finite number), MM_EIO. */
MM_API int mm_cif_write_model(mm_cif_writer *w, const double *xyz, const double *bfactor,
                              mm_err *err);

/* Finishes the file and releases w (accepts NULL); MM_EIO on a write
 * error seen at any point. */
MM_API int mm_cif_write_end(mm_cif_writer *w, mm_err *err);

/* The whole file at once, as mm_pdb_write_b: frame k's coordinates at
 * xyz[3 * (k * natoms + i)] and B at bfactor[k * natoms + i] (either NULL:
 * the atoms' own). */
MM_API int mm_cif_write(FILE *f, const char *name, const mm_atom *atoms, size_t natoms,
                        const double *xyz, const double *bfactor, size_t nframes, mm_err *err);

/* 1 when path names an mmCIF output (.cif or .mmcif, optionally .gz);
 * *gz (may be NULL) says whether it ends in .gz. */
MM_API int mm_cif_path(const char *path, int *gz);

/* A stream that gzip-compresses what is written to it into f (for .cif.gz
 * outputs); fclose(*out) ends the gzip member and leaves f open.  *out set
 * only on success. */
MM_API int mm_cif_gzip_open(FILE *f, FILE **out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
