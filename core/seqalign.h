/* core/seqalign.h — global sequence alignment (Needleman–Wunsch with affine
 * gaps, Gotoh) for pairing residues of homologous chains.
 *
 * Scoring.  Proteins use NCBI's BLOSUM62 (with its B, Z, X and * rows);
 * nucleic acids use +5 match, -4 mismatch, -2 against N, -1 for N–N (the
 * EDNAFULL values for A, C, G, T/U, N).  A gap of length L costs
 * gap_open + (L − 1) · gap_extend.  The defaults are EMBOSS needle's:
 * open 10, extend 0.5, END GAPS FREE (needle's -endweight N): leading and
 * trailing overhangs, as left by missing termini, cost nothing.  The score
 * is then exactly Biopython's PairwiseAligner score with
 * open_gap_score = -10, extend_gap_score = -0.5 and all end-gap scores 0.
 *
 * Input.  One-letter sequences as NUL-terminated strings, case-insensitive.
 * For proteins any letter outside BLOSUM62's alphabet (U, O, J) scores as
 * X; for nucleic acids anything but A, C, G, T, U scores as N.  Characters
 * other than letters (and '*' for proteins) are rejected with MM_EINVAL.
 *
 * Determinism.  Among co-optimal alignments the traceback, walking back
 * from the end, prefers a match column, then a gap in B, then a gap in A,
 * so the same input always gives the same alignment.
 *
 * Cost: O(na · nb) time and bytes (one traceback byte per cell); inputs
 * with na · nb above 2^30 are refused with MM_EINVAL.
 *
 * Ownership: mm_seqalign_global returns a result the caller frees with
 * mm_seqalign_free.
 */
#ifndef MM_CORE_SEQALIGN_H
#define MM_CORE_SEQALIGN_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { MM_SEQ_PROTEIN = 0, MM_SEQ_NUCLEIC = 1 };

typedef struct mm_seqalign_opts {
    double gap_open;    /* >= 0: cost of a gap's first position (10) */
    double gap_extend;  /* >= 0: cost of each further position (0.5) */
    int end_gaps;       /* 0: end gaps free (default); 1: charged as inner */
    int kind;           /* MM_SEQ_PROTEIN (default) or MM_SEQ_NUCLEIC */
} mm_seqalign_opts;

typedef struct mm_seqalign {
    size_t na, nb;
    long *a_to_b;        /* na entries: aligned index in B, or -1 */
    long *b_to_a;        /* nb entries: aligned index in A, or -1 */
    double score;
    size_t n_aligned;    /* residue pairs in match columns */
    size_t n_identical;  /* pairs with the same (upper-case) letter */
    double identity;     /* n_identical / n_aligned (0 when none) */
    double coverage;     /* n_aligned / min(na, nb) (0 when either is 0) */
} mm_seqalign;

/* open 10, extend 0.5, end gaps free, protein. */
MM_API void mm_seqalign_opts_default(mm_seqalign_opts *o);

/* Aligns a against b globally (opts NULL: defaults).  Either sequence may
 * be empty.  *out is set only on success. */
MM_API int mm_seqalign_global(const char *a, const char *b,
                       const mm_seqalign_opts *opts, mm_seqalign **out,
                       mm_err *err);

/* Frees a result; accepts NULL. */
MM_API void mm_seqalign_free(mm_seqalign *al);

/* Substitution score of two one-letter codes under kind's scheme. */
MM_API int mm_seqalign_pair_score(char x, char y, int kind);

/* One-letter amino-acid code of a residue name (case-insensitive, blanks
 * ignored): the standard 20, MSE→M, SEP→S, TPO→T, PTR→Y, the protonation
 * variants HID/HIE/HIP/HSD/HSE/HSP→H, CYX/CYM→C, ASH→D, GLH→E, LYN→K,
 * ASX→B, GLX→Z; 'X' for anything else. */
MM_API char mm_seqalign_residue_code(const char *resname);

/* One-letter nucleotide code (A, C, G, T or U) of a residue name: A C G U T,
 * DA DC DG DT DU, RA RC RG RU, ADE CYT GUA THY URA, and the AMBER terminal
 * forms with a trailing 5 or 3 (DA5, RU3, ...); 0 when it is none of these. */
MM_API char mm_seqalign_nucleotide_code(const char *resname);

#ifdef __cplusplus
}
#endif

#endif
