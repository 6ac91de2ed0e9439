/* formats/write.h — output files chosen by extension, and the streaming
 * trajectory writer.
 *
 * One static table maps every extension molmorph writes to a format:
 * .pdb, .pdb.gz, .cif, .cif.gz, .xyz, .dcd, .xtc (structures and
 * trajectories), .json, .csv, .txt (reports) and .xyzr (spheres).  A
 * command says which kinds it accepts (a mask of MM_WRITE_BIT(kind)); any
 * other extension is refused with a message that lists the accepted ones.
 * Extensions are matched case-insensitively, the longest first (.pdb.gz
 * before .gz).
 *
 * The trajectory writer streams frames into one output through
 * formats/outfile.h (a temporary renamed into place on close, nothing left
 * behind on failure), gzip-compressed for .gz.  A DCD or XTC file holds
 * coordinates only, so the writer also writes the atoms as a PDB topology
 * beside it (OUT.pdb for OUT.dcd, with the first frame's coordinates),
 * which MDAnalysis, VMD and PyMOL load with it.
 *
 * Ownership: mm_write_traj_open returns a handle the caller releases with
 * exactly one of mm_write_traj_close (commit) or mm_write_traj_discard.
 * The handle borrows the atoms it was opened with until then.
 */
#ifndef MM_FORMATS_WRITE_H
#define MM_FORMATS_WRITE_H

#include <stddef.h>
#include <stdio.h>

#include "core/api.h"
#include "core/err.h"
#include "core/mol.h"
#include "formats/outfile.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mm_write_kind {
    MM_WRITE_PDB,
    MM_WRITE_CIF,
    MM_WRITE_XYZ,
    MM_WRITE_DCD,
    MM_WRITE_XTC,
    MM_WRITE_JSON,
    MM_WRITE_CSV,
    MM_WRITE_TEXT,
    MM_WRITE_XYZR
} mm_write_kind;

#define MM_WRITE_BIT(kind) (1u << (kind))
/* A structure or a multi-model trajectory in one file. */
#define MM_WRITE_STRUCTURES \
    (MM_WRITE_BIT(MM_WRITE_PDB) | MM_WRITE_BIT(MM_WRITE_CIF) | MM_WRITE_BIT(MM_WRITE_XYZ))
/* The structures that carry residues, chains and B-factors (pseudo-atom outputs). */
#define MM_WRITE_PDB_OR_CIF (MM_WRITE_BIT(MM_WRITE_PDB) | MM_WRITE_BIT(MM_WRITE_CIF))
/* Those and the coordinate-only trajectories (with a topology beside). */
#define MM_WRITE_TRAJECTORIES \
    (MM_WRITE_STRUCTURES | MM_WRITE_BIT(MM_WRITE_DCD) | MM_WRITE_BIT(MM_WRITE_XTC))

typedef struct mm_write_format {
    const char *ext;      /* ".pdb.gz" */
    mm_write_kind kind;
    int gzip;             /* 1: the bytes are gzip-compressed */
    const char *name;     /* "PDB (gzip)", for messages */
} mm_write_format;

/* The format of path among the kinds in accept.  path NULL or "-" (stdout)
 * gives the table's first entry of kind deflt (which must be accepted),
 * and so does an existing device, FIFO, socket or directory whose name has
 * none of the extensions (a null device takes any format; opening a
 * directory fails later with its own message).
 * what names the output in the message ("morph -o").  Errors: MM_EINVAL
 * "PATH: cannot write '.foo' (what: .pdb, .pdb.gz, ...)". */
MM_API int mm_write_format_of(const char *path, unsigned accept, mm_write_kind deflt,
                              const char *what, const mm_write_format **fmt, mm_err *err);

/* The accepted extensions as ".pdb, .pdb.gz, .xyz" into buf (truncated to
 * size, always NUL-terminated). */
MM_API void mm_write_extensions(unsigned accept, char *buf, size_t size);

/* The path of the topology written beside a DCD/XTC output: path with its
 * extension replaced by ".pdb", into buf (size bytes); MM_EINVAL when it
 * does not fit. */
MM_API int mm_write_topology_path(const char *path, char *buf, size_t size, mm_err *err);

/* An output stream for a writer on FILE * (the PDB records of a report,
 * a JSON document): path (NULL or "-": stdout) through formats/outfile.h,
 * gzip-compressed when fmt->gzip (fmt may be NULL: plain).  *f stays valid
 * until mm_write_file_close, which commits when rc is 0 and removes the
 * file otherwise, and returns rc or the write error. */
typedef struct mm_write_file mm_write_file;
MM_API int mm_write_file_open(const char *path, const mm_write_format *fmt,
                              const mm_outfile_hooks *hooks, mm_write_file **out, FILE **f,
                              mm_err *err);
MM_API int mm_write_file_close(mm_write_file *w, int rc, mm_err *err);

typedef struct mm_write_traj_opts {
    size_t nframes;       /* frames the caller will write, 0 when unknown (DCD header; PDB
                           * refuses more than 9,999 models up front) */
    int always_models;    /* PDB: MODEL/ENDMDL even around a single frame */
    const char *comment;  /* XYZ comment line (NULL: "molmorph") */
} mm_write_traj_opts;

typedef struct mm_write_traj mm_write_traj;

/* Opens path (NULL or "-": stdout, for the text formats) to receive frames
 * of natoms atoms in format fmt (mm_write_format_of).  hooks as for
 * mm_outfile_open (may be NULL).  Errors: MM_EIO, MM_EINVAL (more frames
 * than the format holds, no stdout for a binary format), MM_ENOMEM. */
MM_API int mm_write_traj_open(const char *path, const mm_write_format *fmt, const mm_atom *atoms,
                              size_t natoms, const mm_write_traj_opts *opts,
                              const mm_outfile_hooks *hooks, mm_write_traj **out, mm_err *err);

/* Writes the next frame: xyz holds 3 * natoms coordinates (NULL: the
 * atoms' own), bfactor natoms B-factors for PDB (NULL: the atoms' own). */
MM_API int mm_write_traj_frame(mm_write_traj *w, const double *xyz, const double *bfactor,
                               mm_err *err);

/* Ends the file(s) and commits them; on any error nothing is committed.
 * w is released in every case; accepts NULL. */
MM_API int mm_write_traj_close(mm_write_traj *w, mm_err *err);

/* Removes what was written and releases w; accepts NULL. */
MM_API void mm_write_traj_discard(mm_write_traj *w);

#ifdef __cplusplus
}
#endif

#endif
