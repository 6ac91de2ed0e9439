#include "core/bonds.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/elements.h"
#include "core/kdtree.h"
#include "core/pbc.h"

/* Longest CA–CA distance still taken as consecutive residues (a cis or
 * trans peptide is 2.9–3.8 Å; beyond this the chain is broken). */
#define MM_CA_CA_MAX 4.3

typedef struct bond_list {
    mm_bond *v;
    size_t n, cap;
} bond_list;

static int add(bond_list *l, size_t i, size_t j, int kind)
{
    if (i == j)
        return 0;
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 256;
        mm_bond *nv = mm_realloc_array(l->v, nc, sizeof *nv);
        if (!nv)
            return -1;
        l->v = nv;
        l->cap = nc;
    }
    l->v[l->n].i = i < j ? i : j;
    l->v[l->n].j = i < j ? j : i;
    l->v[l->n++].kind = kind;
    return 0;
}

static int by_pair(const void *pa, const void *pb)
{
    const mm_bond *a = pa, *b = pb;
    if (a->i != b->i)
        return a->i < b->i ? -1 : 1;
    if (a->j != b->j)
        return a->j < b->j ? -1 : 1;
    return (a->kind > b->kind) - (a->kind < b->kind);
}

typedef struct pos_idx {
    double x[3];
    size_t i;
} pos_idx;

/* By position, then index: atoms at one position become consecutive. */
static int by_pos(const void *pa, const void *pb)
{
    const pos_idx *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a->x[k] != b->x[k])
            return a->x[k] < b->x[k] ? -1 : 1;
    return (a->i > b->i) - (a->i < b->i);
}

/* The bonds between the atoms of two positions (a position's own atoms
 * are 0 Å apart, which is never a bond). */
static int bond_groups(const pos_idx *p, const size_t *first, size_t g, size_t h, double dd,
                       const double *rc, bond_list *l)
{
    for (size_t a = first[g]; a < first[g + 1]; a++)
        for (size_t b = first[h]; b < first[h + 1]; b++) {
            double cut = rc[p[a].i] + rc[p[b].i] + MM_BOND_TOLERANCE;
            if (dd < cut * cut && add(l, p[a].i, p[b].i, MM_BOND_COVALENT))
                return -1;
        }
    return 0;
}

/* The bonds of position g with the positions the tree finds within bond
 * reach of q (g itself or one of its periodic images); each pair once. */
static int group_query(const mm_kdtree *tree, const double q[3], const pos_idx *p,
                       const size_t *first, size_t g, const double *rc, mm_kdtree_hits *hits,
                       bond_list *l, mm_err *err)
{
    int st = mm_kdtree_radius(tree, q, MM_BOND_REACH, hits, err);
    for (size_t h = 0; h < hits->n && !st; h++)
        if (hits->idx[h] > g && hits->d2[h] > 0.16
            && bond_groups(p, first, g, hits->idx[h], hits->d2[h], rc, l))
            st = mm_err_set(err, MM_ENOMEM, "out of memory");
    return st;
}

/* Two atoms a bond across a face of the box may join: one residue, or
 * consecutive residues of one chain.  Crystal structures have lattice
 * contacts under bond length (a water 1.5 Å from a lattice copy of the
 * protein in wwPDB entries 2yex and 5opb), which are no bonds, while what a
 * simulation cuts at a face is a bond within a residue or to the next. */
static int may_bond_across(const mm_atom *a, const mm_atom *b)
{
    if (strcmp(a->chain, b->chain) || strcmp(a->segid, b->segid))
        return 0;
    if (a->resseq == b->resseq)
        return a->icode == b->icode && !strcmp(a->resname, b->resname);
    return (a->resseq == b->resseq + 1 || b->resseq == a->resseq + 1)
           && mm_mol_is_polymer_residue(a->resname) && mm_mol_is_polymer_residue(b->resname);
}

/* Drops the bonds found only across a face (longer than any bond as the
 * coordinates stand) that may_bond_across rules out. */
static void keep_across(const mm_mol *m, const size_t *idx, const double *xyz, bond_list *l)
{
    size_t k = 0;
    for (size_t e = 0; e < l->n; e++) {
        const double *a = xyz + 3 * l->v[e].i, *b = xyz + 3 * l->v[e].j;
        double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= MM_BOND_REACH * MM_BOND_REACH
            || may_bond_across(&m->atoms[idx[l->v[e].i]], &m->atoms[idx[l->v[e].j]]))
            l->v[k++] = l->v[e];
    }
    l->n = k;
}

/* Moves x into the box (fractional coordinates in [0, 1)). */
static void wrap(const mm_pbc_box *box, double x[3])
{
    double f[3], y[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        f[k] = x[0] * box->inv[0][k] + x[1] * box->inv[1][k] + x[2] * box->inv[2][k];
        f[k] -= floor(f[k]);
    }
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++)
            y[c] += f[k] * box->h[k][c];
    memcpy(x, y, sizeof y);
}

/* Under periodic boundaries a wrapped position bonds to positions across a
 * face it is within bond reach of: the query is repeated at its image one
 * box vector over, for each combination of such faces (at most 8 queries,
 * one for an atom away from every face).  mm_pbc_box_from_cell refuses
 * boxes narrower than twice the reach, so one image over is enough. */
static int image_queries(const mm_kdtree *tree, const mm_pbc_box *box, const double x[3],
                         const pos_idx *p, const size_t *first, size_t g, const double *rc,
                         mm_kdtree_hits *hits, bond_list *l, mm_err *err)
{
    int side[3];
    for (int k = 0; k < 3; k++) {
        double f = x[0] * box->inv[0][k] + x[1] * box->inv[1][k] + x[2] * box->inv[2][k];
        double near = MM_BOND_REACH / box->width[k];
        side[k] = f < near ? 1 : f > 1 - near ? -1 : 0;
    }
    int st = MM_OK;
    for (int s = 0; s < 8 && !st; s++) {
        double q[3] = {x[0], x[1], x[2]};
        int skip = 0;
        for (int k = 0; k < 3; k++)
            if (s >> k & 1) {
                skip |= side[k] == 0;
                for (int c = 0; c < 3; c++)
                    q[c] += side[k] * box->h[k][c];
            }
        if (!skip)
            st = group_query(tree, q, p, first, g, rc, hits, l, err);
    }
    return st;
}

/* Atoms closer than 0.4 Å are not bonded (a clash or a duplicate, as Open
 * Babel has it).  Atoms at exactly one position share their neighbours, so
 * the tree holds each position once: n coincident atoms cost one query, not
 * n queries of n hits each.  Atoms without a covalent radius (metals) are
 * left out from the start. */
static int distance_bonds(const double *xyz, const double *rc, size_t n, const mm_pbc_box *box,
                          bond_list *l, mm_err *err)
{
    pos_idx *p = mm_alloc_array(n, sizeof *p);
    size_t *first = mm_alloc_array(n + 1, sizeof *first), m = 0, ng = 0;
    double *ux = mm_alloc_array(n, 3 * sizeof *ux);
    mm_kdtree *tree = NULL;
    mm_kdtree_hits hits = {NULL, NULL, 0, 0};
    int st = p && first && ux ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; !st && i < n; i++)
        if (rc[i] > 0) {
            memcpy(p[m].x, xyz + 3 * i, sizeof p[m].x);
            if (box)
                wrap(box, p[m].x);
            p[m++].i = i;
        }
    if (!st && m)
        qsort(p, m, sizeof *p, by_pos);
    for (size_t i = 0; !st && i < m; i++)
        if (i == 0 || memcmp(p[i - 1].x, p[i].x, sizeof p[i].x) != 0) {
            memcpy(ux + 3 * ng, p[i].x, 3 * sizeof *ux);
            first[ng++] = i;
        }
    if (!st)
        first[ng] = m;
    if (!st)
        st = mm_kdtree_create(ng, ux, &tree, err);
    for (size_t g = 0; !st && g < ng; g++)
        st = box ? image_queries(tree, box, ux + 3 * g, p, first, g, rc, &hits, l, err)
                 : group_query(tree, ux + 3 * g, p, first, g, rc, &hits, l, err);
    mm_kdtree_hits_free(&hits);
    mm_kdtree_free(tree);
    free(p);
    free(first);
    free(ux);
    return st;
}

/* Squared distance of a and b, under the minimum image when box is given. */
static double d2(const double *a, const double *b, const mm_pbc_box *box)
{
    double v[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    if (box)
        mm_pbc_min_image(box, v, v, NULL);
    return v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
}

static int ca_bonds(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                    const mm_pbc_box *box, bond_list *l)
{
    size_t prev = (size_t)-1;
    for (size_t i = 0; i < n; i++) {
        const mm_atom *a = &m->atoms[idx[i]];
        if (strcmp(a->name, "CA") != 0 || !mm_mol_is_polymer_residue(a->resname))
            continue;
        if (prev != (size_t)-1) {
            const mm_atom *p = &m->atoms[idx[prev]];
            if (!strcmp(p->chain, a->chain) && d2(xyz + 3 * prev, xyz + 3 * i, box) < MM_CA_CA_MAX * MM_CA_CA_MAX
                && add(l, prev, i, MM_BOND_CA))
                return -1;
        }
        prev = i;
    }
    return 0;
}

typedef struct serial_pos {
    int serial;
    size_t pos;
} serial_pos;

static int by_serial(const void *pa, const void *pb)
{
    const serial_pos *a = pa, *b = pb;
    if (a->serial != b->serial)
        return a->serial < b->serial ? -1 : 1;
    return (a->pos > b->pos) - (a->pos < b->pos);
}

static long find_serial(const serial_pos *s, size_t n, int serial)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (s[mid].serial < serial)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && s[lo].serial == serial ? (long)s[lo].pos : -1;
}

/* CONECT records name atoms by serial; only bonds between selected atoms
 * count. */
static int conect_bonds(const mm_mol *m, const size_t *idx, size_t n, bond_list *l)
{
    if (m->nconect == 0 || n == 0)
        return 0;
    serial_pos *s = mm_alloc_array(n, sizeof *s);
    if (!s)
        return -1;
    for (size_t i = 0; i < n; i++) {
        s[i].serial = m->atoms[idx[i]].serial;
        s[i].pos = i;
    }
    qsort(s, n, sizeof *s, by_serial);
    for (size_t k = 0; k < m->nconect; k++) {
        long a = find_serial(s, n, m->conect[k][0]), b = find_serial(s, n, m->conect[k][1]);
        if (a >= 0 && b >= 0 && add(l, (size_t)a, (size_t)b, MM_BOND_COVALENT)) {
            free(s);
            return -1;
        }
    }
    free(s);
    return 0;
}

int mm_bonds_infer(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                   mm_bond **bonds, size_t *nbonds, mm_err *err)
{
    return mm_bonds_infer_box(m, idx, n, xyz, NULL, bonds, nbonds, err);
}

int mm_bonds_infer_box(const mm_mol *m, const size_t *idx, size_t n, const double *xyz,
                       const mm_pbc_box *box, mm_bond **bonds, size_t *nbonds, mm_err *err)
{
    bond_list l = {NULL, 0, 0};
    double *own = NULL, *rc = mm_alloc_array(n, sizeof *rc);
    int st = rc ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!st && !xyz) {
        if (!(own = mm_alloc_array(n, 3 * sizeof *own)))
            st = mm_err_set(err, MM_ENOMEM, "out of memory");
        for (size_t i = 0; own && i < n; i++)
            memcpy(own + 3 * i, m->atoms[idx[i]].xyz, 3 * sizeof *own);
        xyz = own;
    }
    for (size_t i = 0; !st && i < n; i++)
        rc[i] = mm_element_covalent(mm_element_number(m->atoms[idx[i]].element));
    if (!st && n)
        st = distance_bonds(xyz, rc, n, box, &l, err);
    if (!st && box)
        keep_across(m, idx, xyz, &l);
    if (!st && (conect_bonds(m, idx, n, &l) || ca_bonds(m, idx, n, xyz, box, &l)))
        st = mm_err_set(err, MM_ENOMEM, "out of memory");
    free(rc);
    free(own);
    if (st) {
        free(l.v);
        return st;
    }
    /* With no atoms or no bonds l.v is NULL, which qsort must not be given. */
    if (l.n)
        qsort(l.v, l.n, sizeof *l.v, by_pair);
    size_t k = 0;
    for (size_t i = 0; i < l.n; i++)
        if (k == 0 || l.v[i].i != l.v[k - 1].i || l.v[i].j != l.v[k - 1].j)
            l.v[k++] = l.v[i];
    *bonds = l.v;
    *nbonds = k;
    return MM_OK;
}

/* Particles by atom: those of atom i are list[first[i] .. first[i + 1]). */
static int by_atom(size_t n, const size_t *atom, size_t natoms, size_t **first, size_t **list)
{
    *first = mm_calloc_array(natoms + 1, sizeof **first);
    *list = mm_alloc_array(n, sizeof **list);
    if (!*first || !*list)
        return -1;
    for (size_t k = 0; k < n; k++)
        (*first)[atom[k] + 1]++;
    for (size_t i = 0; i < natoms; i++)
        (*first)[i + 1] += (*first)[i];
    size_t *fill = mm_alloc_array(natoms + 1, sizeof *fill);
    if (!fill)
        return -1;
    memcpy(fill, *first, (natoms + 1) * sizeof *fill);
    for (size_t k = 0; k < n; k++)
        (*list)[fill[atom[k]]++] = k;
    free(fill);
    return 0;
}

static const mm_bond *find_bond(const mm_bond *b, size_t nb, size_t i, size_t j)
{
    mm_bond key = {i < j ? i : j, i < j ? j : i, -1};
    size_t lo = 0, hi = nb;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (b[mid].i < key.i || (b[mid].i == key.i && b[mid].j < key.j))
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < nb && b[lo].i == key.i && b[lo].j == key.j ? &b[lo] : NULL;
}

static double copies(const mm_bond *b, size_t nb, const size_t *first)
{
    double c = 0;
    for (size_t e = 0; e < nb; e++)
        c += (double)(first[b[e].i + 1] - first[b[e].i])
             * (double)(first[b[e].j + 1] - first[b[e].j]);
    return c;
}

/* Walks the bonds of one side (s: its atoms per particle, first/list its
 * particles by atom) and keeps the particle pairs bonded on the other (o). */
static int join_side(const mm_bond *bs, size_t nbs, const size_t *first, const size_t *list,
                     const size_t *o, const mm_bond *bo, size_t nbo, int kind_from_s, bond_list *l)
{
    for (size_t e = 0; e < nbs; e++)
        for (size_t x = first[bs[e].i]; x < first[bs[e].i + 1]; x++)
            for (size_t y = first[bs[e].j]; y < first[bs[e].j + 1]; y++) {
                size_t k = list[x], m = list[y];
                const mm_bond *other = find_bond(bo, nbo, o[k], o[m]);
                if (other && add(l, k, m, kind_from_s ? bs[e].kind : other->kind))
                    return -1;
            }
    return 0;
}

int mm_bonds_join(size_t n, const size_t *pa, const size_t *pb, size_t na, const mm_bond *ba,
                  size_t nba, size_t nb, const mm_bond *bb, size_t nbb, mm_bond **out,
                  size_t *nout, mm_err *err)
{
    bond_list l = {NULL, 0, 0};
    size_t *fa = NULL, *la = NULL, *fb = NULL, *lb = NULL;
    int bad = by_atom(n, pa, na, &fa, &la) || by_atom(n, pb, nb, &fb, &lb);
    if (!bad && copies(ba, nba, fa) <= copies(bb, nbb, fb))
        bad = join_side(ba, nba, fa, la, pb, bb, nbb, 1, &l);
    else if (!bad)
        bad = join_side(bb, nbb, fb, lb, pa, ba, nba, 0, &l);
    free(fa);
    free(la);
    free(fb);
    free(lb);
    if (bad) {
        free(l.v);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (l.n)
        qsort(l.v, l.n, sizeof *l.v, by_pair);
    *out = l.v;
    *nout = l.n;
    return MM_OK;
}
