#include "core/bonds.h"

#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/elements.h"
#include "core/kdtree.h"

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

static int distance_bonds(const double *xyz, const double *rc, size_t n, bond_list *l, mm_err *err)
{
    mm_kdtree *tree;
    mm_kdtree_hits hits = {NULL, NULL, 0, 0};
    int rc_ = mm_kdtree_create(n, xyz, &tree, err);
    if (rc_)
        return rc_;
    for (size_t i = 0; i < n && !rc_; i++) {
        if (rc[i] <= 0)
            continue;
        if ((rc_ = mm_kdtree_radius(tree, xyz + 3 * i, 2 * 1.39 + MM_BOND_TOLERANCE, &hits, err)))
            break;
        for (size_t h = 0; h < hits.n; h++) {
            size_t j = hits.idx[h];
            double cut = rc[i] + rc[j] + MM_BOND_TOLERANCE;
            if (j > i && rc[j] > 0 && hits.d2[h] < cut * cut && hits.d2[h] > 0.16
                && add(l, i, j, MM_BOND_COVALENT))
                rc_ = mm_err_set(err, MM_ENOMEM, "out of memory");
        }
    }
    mm_kdtree_hits_free(&hits);
    mm_kdtree_free(tree);
    return rc_;
}

static double d2(const double *a, const double *b)
{
    double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

static int ca_bonds(const mm_mol *m, const size_t *idx, size_t n, const double *xyz, bond_list *l)
{
    size_t prev = (size_t)-1;
    for (size_t i = 0; i < n; i++) {
        const mm_atom *a = &m->atoms[idx[i]];
        if (strcmp(a->name, "CA") != 0 || !mm_mol_is_polymer_residue(a->resname))
            continue;
        if (prev != (size_t)-1) {
            const mm_atom *p = &m->atoms[idx[prev]];
            if (!strcmp(p->chain, a->chain) && d2(xyz + 3 * prev, xyz + 3 * i) < MM_CA_CA_MAX * MM_CA_CA_MAX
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
    if (m->nconect == 0)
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
        st = distance_bonds(xyz, rc, n, &l, err);
    if (!st && (conect_bonds(m, idx, n, &l) || ca_bonds(m, idx, n, xyz, &l)))
        st = mm_err_set(err, MM_ENOMEM, "out of memory");
    free(rc);
    free(own);
    if (st) {
        free(l.v);
        return st;
    }
    qsort(l.v, l.n, sizeof *l.v, by_pair);
    size_t k = 0;
    for (size_t i = 0; i < l.n; i++)
        if (k == 0 || l.v[i].i != l.v[k - 1].i || l.v[i].j != l.v[k - 1].j)
            l.v[k++] = l.v[i];
    *bonds = l.v;
    *nbonds = k;
    return MM_OK;
}
