/* formats/pdb.h — PDB reading and writing.
 *
 * The reader keeps every ATOM/HETATM record of every model (altLocs too:
 * choosing among them is core/select's job), CRYST1 wherever it stands,
 * CONECT bonds, hybrid-36 serials and residue numbers, 5-digit residue
 * numbers, CRLF endings and gzip input.  Elements come from columns 77-78,
 * or are inferred from the atom name by the PDB column rules when absent.
 * The caller owns the returned mm_mol.
 */
#ifndef MM_FORMATS_PDB_H
#define MM_FORMATS_PDB_H

#include <stdio.h>

#include "core/api.h"
#include "core/mol.h"
#include "formats/lines.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads PDB records from an opened line reader (the caller keeps and
 * closes it; formats/read.h reads a file by name).  *out is the caller's,
 * set only on success (mm_mol_free).  Errors: MM_EPARSE (with file:line),
 * MM_EEMPTY (no atom), MM_ENOMEM. */
MM_API int mm_pdb_read_lines(mm_lines *r, mm_mol **out, mm_err *err);

/* Decodes a hybrid-36 field of the given width (5 for serials, 4 for
 * residue numbers); returns 0 and sets *v, or -1 when it is not a number. */
MM_API int mm_pdb_hy36_decode(const char *field, size_t width, int *v);

/* Encodes v in hybrid-36 into out (width characters + NUL), right-aligned;
 * returns -1 when v does not fit. */
MM_API int mm_pdb_hy36_encode(int v, size_t width, char *out);

/* The element inferred from a raw 4-column atom name (columns 13-16) and its
 * residue; writes a canonical symbol or "X" into out[3]. */
MM_API void mm_pdb_infer_element(const char *name_raw, const char *resname, char out[3]);

/* Columns 13-16 for an atom name given without them (GRO, PSF): a name of
 * fewer than 4 characters with a one-letter element starts in column 14,
 * as the PDB rules place it. */
MM_API void mm_pdb_name_raw(const char *name, const char *element, char out[5]);

/* The most models a PDB file holds: MODEL's serial has columns 11-14. */
#define MM_PDB_MAX_MODELS 9999

/* Just the ATOM/HETATM records of natoms atoms (coordinates from xyz, 3 per
 * atom, or the atoms' own when xyz is NULL), with a TER record after each
 * polymer chain (the last ATOM record before the chain id changes; HETATM
 * residues between its ATOM records stay inside): no MODEL, ENDMDL or END.  A chain id longer than one
 * character or a residue name longer than four cannot be written
 * (MM_EINVAL naming mmCIF). */
MM_API int mm_pdb_write_records(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                         mm_err *err);

/* MODEL with its serial (1 to MM_PDB_MAX_MODELS, else MM_EINVAL pointing
 * to DCD/XTC/mmCIF), ENDMDL and END, each padded to 80 columns; END also
 * reports a write error on f (MM_EIO). */
MM_API int mm_pdb_write_model(FILE *f, size_t serial, mm_err *err);
/* MM_OK when n models fit a PDB file, else that MM_EINVAL message. */
MM_API int mm_pdb_check_models(size_t n, mm_err *err);
MM_API void mm_pdb_write_endmdl(FILE *f);
MM_API int mm_pdb_write_end(FILE *f, mm_err *err);

/* One frame's records, inside MODEL model/ENDMDL when model > 0 (the
 * streaming writers of formats/write.h call it frame by frame); bfactor
 * as in mm_pdb_write_b, may be NULL. */
MM_API int mm_pdb_write_frame(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                              const double *bfactor, size_t model, mm_err *err);

/* Writes nframes models of natoms atoms to f, then END: atoms[i] gives the
 * records, frame f's coordinates are xyz[3 * (f * natoms + i)] (or
 * atoms[i].xyz when xyz is NULL).  One MODEL/ENDMDL per frame when
 * nframes > 1 (or always_models), the same records in every model.  Each
 * atom keeps its own serial (atoms[i].serial, in hybrid-36 past 99999);
 * an atom without one (serial <= 0) gets i + 1.  Fails with MM_EINVAL when
 * a serial does not fit hybrid-36 or more than MM_PDB_MAX_MODELS models
 * are asked for, and MM_EIO on a write error.  The caller
 * owns f and everything passed. */
MM_API int mm_pdb_write(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                 size_t nframes, int always_models, mm_err *err);

/* As mm_pdb_write, with frame f's B-factor of atom i taken from
 * bfactor[f * natoms + i] (the atoms' own when bfactor is NULL): radii of
 * morphed spheres, which change from frame to frame. */
MM_API int mm_pdb_write_b(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                   const double *bfactor, size_t nframes, int always_models, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
