/* core/quality_impl.h — internal: the topology behind core/quality.h,
 * shared by quality.c (building and measuring) and quality_restore.c (the
 * projection).  Not installed; nothing here is exported.
 *
 * Ownership: every array belongs to the topology (mm_quality_topo_free);
 * a pair list from mm_quality_pairs is the caller's (free()).
 */
#ifndef MM_CORE_QUALITY_IMPL_H
#define MM_CORE_QUALITY_IMPL_H

#include "core/quality.h"

enum { MM_QVOL_OMEGA = 0, MM_QVOL_CARBONYL = 1, MM_QVOL_CHIRAL = 2 };

struct mm_quality_topo {
    size_t n;
    unsigned char *heavy;       /* n: 1 unless hydrogen */
    double *a, *b;              /* 3n: the end positions (copies) */
    size_t nb;                  /* all bonds (covalent and CA–CA) with their end lengths */
    mm_bond *bonds;
    double *la, *lb;
    size_t na;                  /* bond angles i-j-k: 1-3 distances and angles at the ends */
    size_t (*ang)[3];
    double *da, *db, *tha, *thb;
    unsigned char *tau;         /* na: 1 for N-CA-C of one residue */
    size_t nv;                  /* signed volumes (ω, carbonyl planarity, chirality) */
    size_t (*vol)[4];
    double *va, *vb;
    unsigned char *vkind;
    size_t nom;                 /* ω dihedrals CA(i-1)-C(i-1)-N-CA with the ends' deviations */
    size_t (*om)[4];
    double *oa, *ob;
    size_t nrama;               /* phi/psi: C(i-1) N CA C N(i+1), class 0 general, 1 Gly, 2 Pro */
    size_t (*rama)[5];
    unsigned char *rclass;
    size_t *xstart, *xlist;     /* CSR: for each atom, the atoms within 3 covalent bonds, sorted */
};

/* Non-excluded heavy pairs (i < j) of x closer than cutoff, in a fixed
 * order, with their distances; *pairs and *d are the caller's (free()).
 * Returns -1 when out of memory. */
int mm_quality_pairs(const mm_quality_topo *q, const double *x, double cutoff,
                     size_t (**pairs)[2], double **d, size_t *np);

/* The signed volume (p1-p0) . ((p2-p0) x (p3-p0)). */
double mm_quality_volume(const double *p0, const double *p1, const double *p2, const double *p3);

#endif
