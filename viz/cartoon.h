/* viz/cartoon.h — backbone cartoons: a secondary-structure assignment from
 * the Cα trace and the ribbon mesh drawn from it (helices as wide flat
 * ribbons, strands as arrows, coil and nucleic backbones as thin tubes).
 *
 * The assignment is our own, in the spirit of P-SEA (Labesse et al. 1997):
 * it reads only Cα distances, so it works on Cα-only models, morph frames
 * and XYZ files alike, where DSSP needs every backbone atom and H-bond
 * energies.  HACKING.md ("Cartoon") gives the rules and how it compares
 * with DSSP (tests/test_cartoon.py runs dssp as the oracle).
 *
 * Ownership: mm_cartoon_build fills a caller-owned mm_cartoon_mesh whose
 * arrays it allocates; release them with mm_cartoon_mesh_free (accepts a
 * zeroed mesh).  The input arrays stay the caller's.
 */
#ifndef MM_VIZ_CARTOON_H
#define MM_VIZ_CARTOON_H

#include <stddef.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { MM_CARTOON_COIL = 'C', MM_CARTOON_HELIX = 'H', MM_CARTOON_STRAND = 'E' };

/* One residue of a backbone trace, in chain order. */
typedef struct mm_cartoon_residue {
    double ca[3];          /* the trace atom: Cα (protein) or P (nucleic) */
    double o[3];           /* the carbonyl O, orienting the ribbon's width */
    int has_o;
    int breaks;            /* 1: a new chain (or a gap) starts here */
    int nucleic;           /* 1: a nucleotide (drawn as a tube, never H/E) */
    unsigned char rgb[3];
} mm_cartoon_residue;

/* Assigns 'H', 'E' or 'C' to each of n residues into ss[n] (no NUL).
 * Helix: five consecutive Cα with the i+2, i+3, i+4 distances of an α-helix
 * (5.5, 5.3, 6.4 Å, within 0.5/0.5/0.6 Å) mark all five; strand: three or
 * more extended residues (i+2 6.7±0.6, i+3 9.9±0.9, i+4 12.4±1.1 Å) each
 * within 5.5 Å of a Cα of another extended residue at least three apart in
 * sequence (a sheet partner).  Runs shorter than 4 (helix) or 3 (strand)
 * become coil. */
void mm_cartoon_assign(size_t n, const mm_cartoon_residue *res, char *ss);

typedef struct mm_cartoon_opts {
    int samples;           /* spline points per residue (default 6) */
    int sides;             /* points around the section (default 12) */
    double coil_radius;    /* Å (0.3) */
    double helix_width, helix_thickness;    /* full sizes, Å (2.6, 0.5) */
    double strand_width, strand_thickness;  /* Å (2.0, 0.5); the arrow 3.2 */
} mm_cartoon_opts;

void mm_cartoon_opts_default(mm_cartoon_opts *o);

/* A triangle mesh with per-vertex normals and colours. */
typedef struct mm_cartoon_mesh {
    size_t np, nt;
    double *xyz, *normal;  /* 3np each */
    unsigned char *rgb;    /* 3np */
    size_t *tris;          /* 3nt */
} mm_cartoon_mesh;

/* Builds the ribbon of n residues with the assignment ss (NULL: computed
 * with mm_cartoon_assign).  opts may be NULL.  Segments of one residue are
 * skipped; a trace with no segment of two gives an empty mesh (np = 0).
 * MM_ENOMEM on allocation failure (mesh untouched). */
int mm_cartoon_build(size_t n, const mm_cartoon_residue *res, const char *ss,
                     const mm_cartoon_opts *opts, mm_cartoon_mesh *mesh, mm_err *err);

void mm_cartoon_mesh_free(mm_cartoon_mesh *mesh);

#ifdef __cplusplus
}
#endif

#endif
