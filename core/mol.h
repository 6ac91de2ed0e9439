/* core/mol.h — a molecule as read from a file: atoms of every model.
 *
 * Atoms of all models are stored one after the other; models[k] names the
 * range of model k.  Every field of an atom is as the file gave it, except
 * the element, which may have been inferred (element_inferred is then 1).
 * An mm_mol owns all its arrays; mm_mol_free releases them.
 */
#ifndef MM_CORE_MOL_H
#define MM_CORE_MOL_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The largest coordinate magnitude and radius the readers accept (Å).  A
 * tenth of a millimetre is far beyond any molecule, and the bound keeps squares, sums
 * and the exact arithmetic of the alpha shape finite (a radius of 1e300
 * would make r² infinite). */
#define MM_COORD_MAX 1e6
#define MM_RADIUS_MAX 1e6

typedef struct mm_atom {
    int serial;              /* decoded (hybrid-36); 0 when the file had none */
    char name[5];            /* atom name, blanks trimmed */
    char name_raw[5];        /* columns 13-16 as written (for writing back) */
    char altloc;             /* ' ' when none */
    char resname[6];         /* residue name, trimmed (up to 5: CCD codes of mmCIF) */
    char chain[5];           /* chain identifier, "" when blank (up to 4: mmCIF) */
    char icode;              /* insertion code, ' ' when none */
    char element[3];         /* "C", "Fe", ...; "X" when unknown */
    char segid[5];           /* segment id (columns 73-76), trimmed */
    unsigned char hetatm;    /* 1 for HETATM records */
    unsigned char element_inferred;
    signed char charge;      /* formal charge, 0 when none */
    int resseq;              /* residue number (hybrid-36 and 5-digit aware) */
    double xyz[3];           /* Å */
    double occupancy;        /* 1 when the file had none */
    double bfactor;          /* 0 when the file had none */
    double radius;           /* > 0 only when the file gave one (xyzr input) */
    size_t line;             /* line of the record in its file, for messages */
} mm_atom;

typedef struct mm_model {
    int number;              /* the MODEL serial, or k+1 when absent */
    size_t first;            /* index of its first atom in mm_mol.atoms */
    size_t count;            /* number of atoms */
} mm_model;

typedef struct mm_mol {
    char *source;            /* file name for messages ("-" for stdin) */
    char *format;            /* "pdb", "xyz" or "xyzr" */
    mm_atom *atoms;
    size_t natoms;
    mm_model *models;
    size_t nmodels;
    int (*conect)[2];        /* CONECT bonds as serial pairs, each once */
    size_t nconect;
    double cell[6];          /* CRYST1 a b c alpha beta gamma */
    int has_cell;
    char *title;             /* first XYZ comment or PDB TITLE/HEADER, or NULL */
    size_t cap_atoms, cap_models, cap_conect;  /* allocation sizes (internal) */
} mm_mol;

/* An empty molecule named after source (copied). */
MM_API int mm_mol_create(const char *source, const char *format, mm_mol **out, mm_err *err);

/* Appends a copy of *a to the current (last) model, opening model 1 when no
 * model was opened yet.  Grows the arrays geometrically. */
MM_API int mm_mol_add_atom(mm_mol *m, const mm_atom *a, mm_err *err);

/* Opens a new model numbered number; later atoms go into it. */
MM_API int mm_mol_add_model(mm_mol *m, int number, mm_err *err);

/* Records a bond between two serials (duplicates and self-bonds ignored). */
MM_API int mm_mol_add_conect(mm_mol *m, int a, int b, mm_err *err);

/* A new molecule holding model `model` (1-based) of m as its only model,
 * with the source name and title of m. */
MM_API int mm_mol_copy_model(const mm_mol *m, int model, mm_mol **out, mm_err *err);

/* Releases m and all its arrays; accepts NULL. */
MM_API void mm_mol_free(mm_mol *m);

/* Residue names that count as water by default. */
MM_API int mm_mol_is_water(const char *resname);

/* 1 for the standard amino acids and nucleotides (and their usual variants:
 * HSD, HSE, MSE, DA, ...), 0 otherwise. */
MM_API int mm_mol_is_polymer_residue(const char *resname);

#ifdef __cplusplus
}
#endif

#endif
