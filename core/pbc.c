#include "core/pbc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/bonds.h"

/* cos and sin of an angle in degrees, exact at 90° so that an orthorhombic
 * box has exactly zero off-diagonal terms. */
static void cos_sin(double deg, double *c, double *s)
{
    if (deg == 90.0) {
        *c = 0.0;
        *s = 1.0;
        return;
    }
    *c = cos(deg * M_PI / 180.0);
    *s = sin(deg * M_PI / 180.0);
}

static void cross(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* inv = H^-1, and the widths: column k of the inverse is (h_l × h_m) / V,
 * whose length is 1 / width_k. */
static int invert(mm_pbc_box *b)
{
    double c[3][3];
    cross(b->h[1], b->h[2], c[0]);
    cross(b->h[2], b->h[0], c[1]);
    cross(b->h[0], b->h[1], c[2]);
    double vol = dot(b->h[0], c[0]);
    if (!(vol > 1e-9))
        return 0;
    for (int k = 0; k < 3; k++) {
        for (int r = 0; r < 3; r++)
            b->inv[r][k] = c[k][r] / vol;
        b->width[k] = vol / sqrt(dot(c[k], c[k]));
    }
    return 1;
}

int mm_pbc_box_from_cell(const double cell[6], mm_pbc_box *box)
{
    mm_pbc_box b;
    double ca, cb, cg, sg, unused;
    for (int k = 0; k < 6; k++)
        if (!isfinite(cell[k]))
            return 0;
    if (cell[0] == 1.0 && cell[1] == 1.0 && cell[2] == 1.0)
        return 0;
    if (!(cell[0] > 0 && cell[1] > 0 && cell[2] > 0))
        return 0;
    for (int k = 3; k < 6; k++)
        if (!(cell[k] > 0 && cell[k] < 180))
            return 0;
    cos_sin(cell[3], &ca, &unused);
    cos_sin(cell[4], &cb, &unused);
    cos_sin(cell[5], &cg, &sg);
    memset(&b, 0, sizeof b);
    b.h[0][0] = cell[0];
    b.h[1][0] = cell[1] * cg;
    b.h[1][1] = cell[1] * sg;
    b.h[2][0] = cell[2] * cb;
    b.h[2][1] = cell[2] * (ca - cb * cg) / sg;
    double zz = 1.0 - cb * cb - ((ca - cb * cg) / sg) * ((ca - cb * cg) / sg);
    if (!(zz > 0))
        return 0;
    b.h[2][2] = cell[2] * sqrt(zz);
    if (!invert(&b))
        return 0;
    for (int k = 0; k < 3; k++)
        if (b.width[k] < 2 * MM_BOND_REACH)
            return 0;
    *box = b;
    return 1;
}

static void image(const mm_pbc_box *box, const double d[3], const int n[3], double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = d[c] + n[0] * box->h[0][c] + n[1] * box->h[1][c] + n[2] * box->h[2][c];
}

void mm_pbc_min_image(const mm_pbc_box *box, const double d[3], double out[3], int shift[3])
{
    int n0[3], best[3];
    for (int k = 0; k < 3; k++) {
        double f = d[0] * box->inv[0][k] + d[1] * box->inv[1][k] + d[2] * box->inv[2][k];
        n0[k] = -(int)floor(f + 0.5);
        best[k] = n0[k];
    }
    double v[3], bv[3];
    image(box, d, n0, bv);
    double bd = dot(bv, bv);
    /* In a skewed box the rounded image need not be the nearest; one of its
     * neighbours then is.  Offset 0 goes first, so ties keep the rounding. */
    for (int o = 0; o < 27; o++) {
        int n[3] = {n0[0] + o % 3 - 1, n0[1] + o / 3 % 3 - 1, n0[2] + o / 9 - 1};
        image(box, d, n, v);
        if (dot(v, v) < bd) {
            bd = dot(v, v);
            memcpy(bv, v, sizeof v);
            memcpy(best, n, sizeof n);
        }
    }
    memcpy(out, bv, sizeof bv);
    if (shift)
        memcpy(shift, best, sizeof best);
}

/* Bonds as adjacency lists: the neighbours of i are list[first[i] ..
 * first[i + 1]), in increasing order: the bonds come sorted by (i, j) with
 * i < j, so the first pass lays down each atom's lower neighbours in order
 * and the second its higher ones. */
static int adjacency(size_t n, const mm_bond *b, size_t nb, size_t **first, size_t **list)
{
    size_t *f = mm_calloc_array(n + 2, sizeof *f), *l = mm_alloc_array(2 * nb + 1, sizeof *l);
    if (!f || !l) {
        free(f);
        free(l);
        return -1;
    }
    for (size_t e = 0; e < nb; e++) {
        f[b[e].i + 2]++;
        f[b[e].j + 2]++;
    }
    for (size_t i = 0; i < n; i++)
        f[i + 2] += f[i + 1];
    /* f[i + 1] is now the fill position of i; after the fill it is i's end. */
    for (size_t e = 0; e < nb; e++)
        l[f[b[e].j + 1]++] = b[e].i;
    for (size_t e = 0; e < nb; e++)
        l[f[b[e].i + 1]++] = b[e].j;
    *first = f;
    *list = l;
    return 0;
}

/* Breadth-first from each unvisited atom in index order; shift[3i..] is the
 * whole number of box vectors atom i moves by, the root's being zero. */
static void walk(size_t n, const size_t *first, const size_t *list, const double *xyz,
                 const mm_pbc_box *box, int *shift, unsigned char *seen, size_t *queue,
                 mm_pbc_stats *st)
{
    for (size_t root = 0; root < n; root++) {
        if (seen[root])
            continue;
        size_t head = 0, tail = 0, moved = 0;
        seen[root] = 1;
        memset(shift + 3 * root, 0, 3 * sizeof *shift);
        queue[tail++] = root;
        while (head < tail) {
            size_t i = queue[head++];
            for (size_t e = first[i]; e < first[i + 1]; e++) {
                size_t j = list[e];
                if (seen[j])
                    continue;
                double d[3] = {xyz[3 * j] - xyz[3 * i], xyz[3 * j + 1] - xyz[3 * i + 1],
                               xyz[3 * j + 2] - xyz[3 * i + 2]};
                int s[3];
                mm_pbc_min_image(box, d, d, s);
                for (int k = 0; k < 3; k++)
                    shift[3 * j + k] = shift[3 * i + k] + s[k];
                moved += shift[3 * j] || shift[3 * j + 1] || shift[3 * j + 2];
                seen[j] = 1;
                queue[tail++] = j;
            }
        }
        if (st && moved) {
            st->molecules++;
            st->atoms += moved;
        }
    }
}

int mm_pbc_unwrap(const mm_mol *m, const size_t *idx, size_t n, double *xyz,
                  const mm_pbc_box *box, mm_pbc_stats *st, mm_err *err)
{
    mm_bond *b = NULL;
    size_t nb = 0, *first = NULL, *list = NULL, *queue = mm_alloc_array(n + 1, sizeof *queue);
    int *shift = mm_alloc_array(n + 1, 3 * sizeof *shift);
    unsigned char *seen = mm_calloc_array(n + 1, 1);
    int rc = queue && shift && seen ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = mm_bonds_infer_box(m, idx, n, xyz, box, &b, &nb, err);
    if (!rc && adjacency(n, b, nb, &first, &list))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc) {
        walk(n, first, list, xyz, box, shift, seen, queue, st);
        for (size_t i = 0; i < n; i++)
            if (shift[3 * i] || shift[3 * i + 1] || shift[3 * i + 2])
                image(box, xyz + 3 * i, shift + 3 * i, xyz + 3 * i);
    }
    free(b);
    free(first);
    free(list);
    free(queue);
    free(shift);
    free(seen);
    return rc;
}

int mm_pbc_unwrap_model(mm_mol *m, int model, const double *cell, mm_pbc_stats *st, mm_err *err)
{
    mm_pbc_box box;
    if (model < 1 || (size_t)model > m->nmodels)
        return mm_err_set(err, MM_EINVAL, "%s: no model %d (the file has %zu)", m->source, model,
                          m->nmodels);
    if (!cell)
        cell = m->has_cell ? m->cell : NULL;
    if (!cell || !mm_pbc_box_from_cell(cell, &box))
        return MM_OK;
    const mm_model *md = &m->models[model - 1];
    size_t n = md->count, *idx = mm_alloc_array(n + 1, sizeof *idx);
    double *xyz = mm_alloc_array(n + 1, 3 * sizeof *xyz);
    int rc = idx && xyz ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; !rc && i < n; i++) {
        idx[i] = md->first + i;
        memcpy(xyz + 3 * i, m->atoms[idx[i]].xyz, 3 * sizeof *xyz);
    }
    if (!rc)
        rc = mm_pbc_unwrap(m, idx, n, xyz, &box, st, err);
    for (size_t i = 0; !rc && i < n; i++)
        memcpy(m->atoms[idx[i]].xyz, xyz + 3 * i, 3 * sizeof *xyz);
    if (!rc && st)
        st->frames++;
    free(idx);
    free(xyz);
    return rc;
}

/* One residue of a model: atoms [first, end) sharing chain, number,
 * insertion code and name. */
typedef struct residue {
    size_t first, end;
} residue;

static int same_residue(const mm_atom *a, const mm_atom *b)
{
    return a->resseq == b->resseq && a->icode == b->icode && !strcmp(a->chain, b->chain)
           && !strcmp(a->resname, b->resname);
}

/* The first atom called name in r, or NULL. */
static const mm_atom *named(const mm_mol *m, residue r, const char *name)
{
    for (size_t i = r.first; i < r.end; i++)
        if (!strcmp(m->atoms[i].name, name))
            return &m->atoms[i];
    return NULL;
}

typedef struct stretch_log {
    size_t count, used;
    char *msg;
    size_t size;
} stretch_log;

static void check_pair(const mm_atom *a, const mm_atom *b, double max, stretch_log *log)
{
    if (!a || !b)
        return;
    double d[3] = {a->xyz[0] - b->xyz[0], a->xyz[1] - b->xyz[1], a->xyz[2] - b->xyz[2]};
    double len = sqrt(dot(d, d));
    if (!(len > max))
        return;
    if (log->count++ < MM_PBC_STRETCHED_NAMED && log->msg && log->used < log->size) {
        int w = snprintf(log->msg + log->used, log->size - log->used,
                         "%s%s:%s%d%.*s:%s–%s:%s%d%.*s:%s %.1f Å", log->used ? ", " : "",
                         a->chain, a->resname, a->resseq, a->icode != ' ', &a->icode, a->name,
                         b->chain, b->resname, b->resseq, b->icode != ' ', &b->icode, b->name, len);
        if (w > 0)
            log->used += (size_t)w < log->size - log->used ? (size_t)w : log->size - log->used - 1;
    }
}

/* Residue q follows p in one chain: the next number, or the same number
 * with another insertion code. */
static int consecutive(const mm_atom *p, const mm_atom *q)
{
    if (strcmp(p->chain, q->chain))
        return 0;
    return q->resseq == p->resseq + 1 || (q->resseq == p->resseq && q->icode != p->icode);
}

static void check_residue(const mm_mol *m, residue r, const residue *prev, stretch_log *log)
{
    static const char *const intra[][2] = {{"N", "CA"}, {"CA", "C"}, {"C", "O"}, {"CA", "CB"}};
    for (size_t k = 0; k < sizeof intra / sizeof intra[0]; k++)
        check_pair(named(m, r, intra[k][0]), named(m, r, intra[k][1]), 4.0, log);
    if (!prev || !mm_mol_is_polymer_residue(m->atoms[prev->first].resname)
        || !consecutive(&m->atoms[prev->first], &m->atoms[r.first]))
        return;
    check_pair(named(m, *prev, "CA"), named(m, r, "CA"), 4.2, log);
    check_pair(named(m, *prev, "C"), named(m, r, "N"), 4.0, log);
    check_pair(named(m, *prev, "O3'"), named(m, r, "P"), 4.0, log);
}

size_t mm_pbc_stretched(const mm_mol *m, int model, char *msg, size_t size)
{
    stretch_log log = {0, 0, msg, size};
    if (msg && size)
        msg[0] = '\0';
    if (model < 1 || (size_t)model > m->nmodels)
        return 0;
    const mm_model *md = &m->models[model - 1];
    residue prev = {0, 0}, cur;
    int have_prev = 0;
    for (size_t i = md->first; i < md->first + md->count; i = cur.end) {
        cur.first = i;
        cur.end = i + 1;
        while (cur.end < md->first + md->count && same_residue(&m->atoms[i], &m->atoms[cur.end]))
            cur.end++;
        if (mm_mol_is_polymer_residue(m->atoms[i].resname)) {
            check_residue(m, cur, have_prev ? &prev : NULL, &log);
            prev = cur;
            have_prev = 1;
        } else {
            have_prev = 0;
        }
    }
    return log.count;
}

size_t mm_pbc_stretched_warning(const mm_mol *m, int model, char *msg, size_t size)
{
    char named[512];
    size_t n = mm_pbc_stretched(m, model, named, sizeof named);
    if (msg && size)
        msg[0] = '\0';
    if (n && msg && size)
        snprintf(msg, size,
                 "%zu bond%s stretched past 4 Å (%s%s) and no periodic box to make the "
                 "molecules whole; are they broken across the box?",
                 n, n == 1 ? "" : "s", named, n > MM_PBC_STRETCHED_NAMED ? ", ..." : "");
    return n;
}
