#include "core/quality_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

#define DEG (180.0 / M_PI)

static double dist(const double *p, const double *q)
{
    double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
    return sqrt(x * x + y * y + z * z);
}

static double angle_at(const double *i, const double *j, const double *k)
{
    double u[3], v[3], uu = 0, vv = 0, uv = 0;
    for (int d = 0; d < 3; d++) {
        u[d] = i[d] - j[d];
        v[d] = k[d] - j[d];
        uu += u[d] * u[d];
        vv += v[d] * v[d];
        uv += u[d] * v[d];
    }
    double c = uu > 0 && vv > 0 ? uv / sqrt(uu * vv) : 1;
    return acos(c > 1 ? 1 : (c < -1 ? -1 : c)) * DEG;
}

static void cross(const double *u, const double *v, double *w)
{
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
}

double mm_quality_volume(const double *p0, const double *p1, const double *p2, const double *p3)
{
    double e1[3], e2[3], e3[3], c[3];
    for (int d = 0; d < 3; d++) {
        e1[d] = p1[d] - p0[d];
        e2[d] = p2[d] - p0[d];
        e3[d] = p3[d] - p0[d];
    }
    cross(e2, e3, c);
    return e1[0] * c[0] + e1[1] * c[1] + e1[2] * c[2];
}

/* The dihedral p0-p1-p2-p3 in degrees, in (-180, 180] (IUPAC sign). */
static double dihedral(const double *p0, const double *p1, const double *p2, const double *p3)
{
    double b0[3], b1[3], b2[3], v[3], w[3], c[3], l = 0, pv = 0, pw = 0;
    for (int d = 0; d < 3; d++) {
        b0[d] = p0[d] - p1[d];
        b1[d] = p2[d] - p1[d];
        b2[d] = p3[d] - p2[d];
        l += b1[d] * b1[d];
    }
    l = l > 0 ? sqrt(l) : 1;
    for (int d = 0; d < 3; d++) {
        b1[d] /= l;
        pv += b0[d] * b1[d];
        pw += b2[d] * b1[d];
    }
    for (int d = 0; d < 3; d++) {
        v[d] = b0[d] - pv * b1[d];
        w[d] = b2[d] - pw * b1[d];
    }
    cross(b1, v, c);
    return atan2(c[0] * w[0] + c[1] * w[1] + c[2] * w[2],
                 v[0] * w[0] + v[1] * w[1] + v[2] * w[2]) * DEG;
}

/* Deviation of a dihedral from the nearer planar value (0 or 180°). */
static double off_planar(double w)
{
    double a = fabs(w);
    return a > 90 ? 180 - a : a;
}

static double beyond(double v, double lo, double hi)
{
    if (lo > hi) {
        double s = lo;
        lo = hi;
        hi = s;
    }
    return v > hi ? v - hi : (v < lo ? lo - v : 0);
}

void mm_quality_topo_free(mm_quality_topo *q)
{
    if (!q)
        return;
    void *arrays[] = {q->heavy, q->a, q->b, q->bonds, q->la, q->lb, q->ang, q->da, q->db,
                      q->tha, q->thb, q->tau, q->vol, q->va, q->vb, q->vkind, q->om, q->oa,
                      q->ob, q->rama, q->rclass, q->xstart, q->xlist};
    for (size_t k = 0; k < sizeof arrays / sizeof *arrays; k++)
        free(arrays[k]);
    free(q);
}

void mm_quality_topo_counts(const mm_quality_topo *q, size_t *bonds, size_t *angles,
                            size_t *volumes, size_t *residues)
{
    if (bonds)
        *bonds = q->nb;
    if (angles)
        *angles = q->na;
    if (volumes)
        *volumes = q->nv;
    if (residues)
        *residues = q->nrama;
}

/* Covalent adjacency in CSR form (start has n + 1 entries). */
typedef struct adjacency {
    size_t *start, *nb;
} adjacency;

static int adjacency_build(const mm_quality_topo *q, adjacency *g)
{
    size_t n = q->n;
    g->start = mm_calloc_array(n + 1, sizeof *g->start);
    g->nb = mm_alloc_array(2 * q->nb + 1, sizeof *g->nb);
    if (!g->start || !g->nb)
        return -1;
    for (size_t b = 0; b < q->nb; b++)
        if (q->bonds[b].kind == MM_BOND_COVALENT) {
            g->start[q->bonds[b].i + 1]++;
            g->start[q->bonds[b].j + 1]++;
        }
    for (size_t k = 0; k < n; k++)
        g->start[k + 1] += g->start[k];
    size_t *fill = mm_alloc_array(n + 1, sizeof *fill);
    if (!fill)
        return -1;
    memcpy(fill, g->start, n * sizeof *fill);
    for (size_t b = 0; b < q->nb; b++)
        if (q->bonds[b].kind == MM_BOND_COVALENT) {
            g->nb[fill[q->bonds[b].i]++] = q->bonds[b].j;
            g->nb[fill[q->bonds[b].j]++] = q->bonds[b].i;
        }
    free(fill);
    return 0;
}

static int by_index(const void *pa, const void *pb)
{
    size_t a = *(const size_t *)pa, b = *(const size_t *)pb;
    return (a > b) - (a < b);
}

/* The atoms within three covalent bonds of i (i itself excluded), sorted
 * and unique, appended to the growing list. */
static int exclusions_of(const adjacency *g, size_t i, size_t **list, size_t *len, size_t *cap)
{
    size_t first = *len, frontier_lo, frontier_hi;
    size_t seed = i;
    frontier_lo = *len;
    if (*len + 1 > *cap) {
        size_t c = *cap * 2 + 64, *nl = mm_realloc_array(*list, c, sizeof *nl);
        if (!nl)
            return -1;
        *list = nl;
        *cap = c;
    }
    (*list)[(*len)++] = seed;
    for (int depth = 0; depth < 3; depth++) {
        frontier_hi = *len;
        for (size_t f = frontier_lo; f < frontier_hi; f++) {
            size_t u = (*list)[f];
            for (size_t e = g->start[u]; e < g->start[u + 1]; e++) {
                if (*len + 1 > *cap) {
                    size_t c = *cap * 2 + 64, *nl = mm_realloc_array(*list, c, sizeof *nl);
                    if (!nl)
                        return -1;
                    *list = nl;
                    *cap = c;
                }
                (*list)[(*len)++] = g->nb[e];
            }
        }
        frontier_lo = frontier_hi;
    }
    size_t m = *len - first, u = 0, *s = *list + first;
    qsort(s, m, sizeof *s, by_index);
    for (size_t k = 0; k < m; k++)
        if (s[k] != i && (u == 0 || s[k] != s[u - 1]))
            s[u++] = s[k];
    *len = first + u;
    return 0;
}

static int exclusions_build(mm_quality_topo *q, const adjacency *g)
{
    size_t len = 0, cap = 0;
    if (!(q->xstart = mm_alloc_array(q->n + 1, sizeof *q->xstart)))
        return -1;
    for (size_t i = 0; i < q->n; i++) {
        q->xstart[i] = len;
        if (exclusions_of(g, i, &q->xlist, &len, &cap))
            return -1;
    }
    q->xstart[q->n] = len;
    if (!q->xlist && !(q->xlist = malloc(sizeof *q->xlist)))
        return -1;
    return 0;
}

static int excluded(const mm_quality_topo *q, size_t i, size_t j)
{
    const size_t *lo = q->xlist + q->xstart[i];
    size_t m = q->xstart[i + 1] - q->xstart[i];
    return bsearch(&j, lo, m, sizeof *lo, by_index) != NULL;
}

static int same_residue(const mm_atom *p, const mm_atom *q)
{
    return p->resseq == q->resseq && p->icode == q->icode && !strcmp(p->chain, q->chain);
}

/* The covalent neighbour of u named name, in u's residue (same 1) or
 * another (same 0); (size_t)-1 when none. */
static size_t neighbour(const adjacency *g, const mm_atom *at, size_t u, const char *name,
                        int same)
{
    for (size_t e = g->start[u]; e < g->start[u + 1]; e++) {
        size_t v = g->nb[e];
        if (!strcmp(at[v].name, name) && same_residue(&at[u], &at[v]) == same)
            return v;
    }
    return (size_t)-1;
}

#define NONE ((size_t)-1)

static int alloc_terms(mm_quality_topo *q, const adjacency *g)
{
    size_t n = q->n, na = 0;
    for (size_t k = 0; k < n; k++) {
        size_t d = g->start[k + 1] - g->start[k];
        na += d * (d - 1) / 2;
    }
    size_t m = na ? na : 1, nn = n ? n : 1;
    q->ang = mm_alloc_array(m, sizeof *q->ang);
    q->da = mm_alloc_array(m, sizeof *q->da);
    q->db = mm_alloc_array(m, sizeof *q->db);
    q->tha = mm_alloc_array(m, sizeof *q->tha);
    q->thb = mm_alloc_array(m, sizeof *q->thb);
    q->tau = mm_calloc_array(m, sizeof *q->tau);
    q->vol = mm_alloc_array(3 * nn, sizeof *q->vol);
    q->va = mm_alloc_array(3 * nn, sizeof *q->va);
    q->vb = mm_alloc_array(3 * nn, sizeof *q->vb);
    q->vkind = mm_alloc_array(3 * nn, sizeof *q->vkind);
    q->om = mm_alloc_array(nn, sizeof *q->om);
    q->oa = mm_alloc_array(nn, sizeof *q->oa);
    q->ob = mm_alloc_array(nn, sizeof *q->ob);
    q->rama = mm_alloc_array(nn, sizeof *q->rama);
    q->rclass = mm_alloc_array(nn, sizeof *q->rclass);
    return q->ang && q->da && q->db && q->tha && q->thb && q->tau && q->vol && q->va && q->vb
           && q->vkind && q->om && q->oa && q->ob && q->rama && q->rclass ? 0 : -1;
}

/* Every pair of covalent neighbours of j makes an angle; N-CA-C of one
 * residue is tau. */
static void add_angles(mm_quality_topo *q, const adjacency *g, const mm_atom *at)
{
    for (size_t j = 0; j < q->n; j++)
        for (size_t e = g->start[j]; e < g->start[j + 1]; e++)
            for (size_t f = e + 1; f < g->start[j + 1]; f++) {
                size_t i = g->nb[e], k = g->nb[f], m = q->na++;
                q->ang[m][0] = i;
                q->ang[m][1] = j;
                q->ang[m][2] = k;
                q->da[m] = dist(q->a + 3 * i, q->a + 3 * k);
                q->db[m] = dist(q->b + 3 * i, q->b + 3 * k);
                q->tha[m] = angle_at(q->a + 3 * i, q->a + 3 * j, q->a + 3 * k);
                q->thb[m] = angle_at(q->b + 3 * i, q->b + 3 * j, q->b + 3 * k);
                if (at && !strcmp(at[j].name, "CA") && same_residue(&at[i], &at[j])
                    && same_residue(&at[k], &at[j])
                    && ((!strcmp(at[i].name, "N") && !strcmp(at[k].name, "C"))
                        || (!strcmp(at[i].name, "C") && !strcmp(at[k].name, "N"))))
                    q->tau[m] = 1;
            }
}

static void add_volume(mm_quality_topo *q, size_t p0, size_t p1, size_t p2, size_t p3, int kind)
{
    size_t m = q->nv++, ix[4] = {p0, p1, p2, p3};
    memcpy(q->vol[m], ix, sizeof ix);
    q->va[m] = mm_quality_volume(q->a + 3 * p0, q->a + 3 * p1, q->a + 3 * p2, q->a + 3 * p3);
    q->vb[m] = mm_quality_volume(q->b + 3 * p0, q->b + 3 * p1, q->b + 3 * p2, q->b + 3 * p3);
    q->vkind[m] = (unsigned char)kind;
}

/* The peptide of residue ca's N: ω (CA(i-1) C(i-1) N CA) as a dihedral and
 * as a planarity volume, and the carbonyl's planarity (CA(i-1) C O N). */
static void add_peptide(mm_quality_topo *q, const adjacency *g, const mm_atom *at, size_t ca,
                        size_t n)
{
    size_t c = neighbour(g, at, n, "C", 0);
    size_t cap = c == NONE ? NONE : neighbour(g, at, c, "CA", 1);
    size_t o = c == NONE ? NONE : neighbour(g, at, c, "O", 1);
    if (cap == NONE)
        return;
    size_t m = q->nom++;
    size_t ix[4] = {cap, c, n, ca};
    memcpy(q->om[m], ix, sizeof ix);
    q->oa[m] = off_planar(dihedral(q->a + 3 * cap, q->a + 3 * c, q->a + 3 * n, q->a + 3 * ca));
    q->ob[m] = off_planar(dihedral(q->b + 3 * cap, q->b + 3 * c, q->b + 3 * n, q->b + 3 * ca));
    add_volume(q, cap, c, n, ca, MM_QVOL_OMEGA);
    if (o != NONE)
        add_volume(q, cap, c, o, n, MM_QVOL_CARBONYL);
}

/* Per CA with N and C in its residue: the peptide before it, the chirality
 * volume (CA N C CB) and phi/psi when both neighbouring residues bond. */
static void add_residues(mm_quality_topo *q, const adjacency *g, const mm_atom *at)
{
    for (size_t ca = 0; at && ca < q->n; ca++) {
        if (strcmp(at[ca].name, "CA"))
            continue;
        size_t n = neighbour(g, at, ca, "N", 1), c = neighbour(g, at, ca, "C", 1);
        size_t cb = neighbour(g, at, ca, "CB", 1);
        if (n == NONE || c == NONE)
            continue;
        add_peptide(q, g, at, ca, n);
        if (cb != NONE)
            add_volume(q, ca, n, c, cb, MM_QVOL_CHIRAL);
        size_t cp = neighbour(g, at, n, "C", 0), nn = neighbour(g, at, c, "N", 0);
        if (cp == NONE || nn == NONE)
            continue;
        size_t m = q->nrama++, ix[5] = {cp, n, ca, c, nn};
        memcpy(q->rama[m], ix, sizeof ix);
        q->rclass[m] = !strcmp(at[ca].resname, "GLY") ? 1 : !strcmp(at[ca].resname, "PRO") ? 2 : 0;
    }
}

static int copy_inputs(mm_quality_topo *q, size_t n, const mm_atom *atoms, const mm_bond *bonds,
                       size_t nbonds, const double *a, const double *b)
{
    size_t nn = n ? n : 1, mb = nbonds ? nbonds : 1;
    q->n = n;
    q->nb = nbonds;
    q->heavy = mm_alloc_array(nn, 1);
    q->a = mm_alloc_array(nn, 3 * sizeof *q->a);
    q->b = mm_alloc_array(nn, 3 * sizeof *q->b);
    q->bonds = mm_alloc_array(mb, sizeof *q->bonds);
    q->la = mm_alloc_array(mb, sizeof *q->la);
    q->lb = mm_alloc_array(mb, sizeof *q->lb);
    if (!q->heavy || !q->a || !q->b || !q->bonds || !q->la || !q->lb)
        return -1;
    memcpy(q->a, a, 3 * n * sizeof *a);
    memcpy(q->b, b, 3 * n * sizeof *b);
    if (nbonds)
        memcpy(q->bonds, bonds, nbonds * sizeof *bonds);
    for (size_t k = 0; k < n; k++)
        q->heavy[k] = !atoms || (strcmp(atoms[k].element, "H") && strcmp(atoms[k].element, "D"));
    for (size_t k = 0; k < nbonds; k++) {
        q->la[k] = dist(a + 3 * bonds[k].i, a + 3 * bonds[k].j);
        q->lb[k] = dist(b + 3 * bonds[k].i, b + 3 * bonds[k].j);
    }
    return 0;
}

int mm_quality_topo_create(size_t n, const mm_atom *atoms, const mm_bond *bonds, size_t nbonds,
                           const double *a, const double *b, mm_quality_topo **out, mm_err *err)
{
    mm_quality_topo *q = calloc(1, sizeof *q);
    adjacency g = {NULL, NULL};
    if (!q || copy_inputs(q, n, atoms, bonds, nbonds, a, b) || adjacency_build(q, &g)
        || alloc_terms(q, &g) || exclusions_build(q, &g))
        goto nomem;
    add_angles(q, &g, atoms);
    add_residues(q, &g, atoms);
    free(g.start);
    free(g.nb);
    *out = q;
    return MM_OK;
nomem:
    free(g.start);
    free(g.nb);
    mm_quality_topo_free(q);
    return mm_err_set(err, MM_ENOMEM, "out of memory");
}

/* A uniform grid of the heavy atoms: cells of side cs, atoms of a cell in
 * index order (counting sort). */
typedef struct grid {
    double lo[3], cs;
    size_t dim[3], *start, *atom, *cell;
} grid;

static void grid_free(grid *g)
{
    free(g->start);
    free(g->atom);
    free(g->cell);
}

static size_t cell_of(const grid *g, const double *p, size_t c[3])
{
    for (int d = 0; d < 3; d++) {
        double f = floor((p[d] - g->lo[d]) / g->cs);
        c[d] = f < 0 ? 0 : ((size_t)f >= g->dim[d] ? g->dim[d] - 1 : (size_t)f);
    }
    return (c[2] * g->dim[1] + c[1]) * g->dim[0] + c[0];
}

static int grid_build(const mm_quality_topo *q, const double *x, double cs, grid *g)
{
    double hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    size_t n = q->n, ncell, c[3];
    memset(g, 0, sizeof *g);
    g->lo[0] = g->lo[1] = g->lo[2] = HUGE_VAL;
    for (size_t k = 0; k < n; k++)
        for (int d = 0; d < 3; d++) {
            g->lo[d] = fmin(g->lo[d], x[3 * k + d]);
            hi[d] = fmax(hi[d], x[3 * k + d]);
        }
    for (g->cs = cs;; g->cs *= 1.26) {
        ncell = 1;
        for (int d = 0; d < 3; d++) {
            double ext = n ? hi[d] - g->lo[d] : 0;
            g->dim[d] = (size_t)(ext / g->cs) + 1;
            ncell *= g->dim[d];
        }
        if (ncell <= 4 * n + 64)
            break;
    }
    g->start = mm_calloc_array(ncell + 1, sizeof *g->start);
    g->atom = mm_alloc_array(n + 1, sizeof *g->atom);
    g->cell = mm_alloc_array(n + 1, sizeof *g->cell);
    if (!g->start || !g->atom || !g->cell)
        return -1;
    for (size_t k = 0; k < n; k++)
        if (q->heavy[k])
            g->start[(g->cell[k] = cell_of(g, x + 3 * k, c)) + 1]++;
    for (size_t k = 0; k < ncell; k++)
        g->start[k + 1] += g->start[k];
    size_t *fill = mm_alloc_array(ncell + 1, sizeof *fill);
    if (!fill)
        return -1;
    memcpy(fill, g->start, ncell * sizeof *fill);
    for (size_t k = 0; k < n; k++)
        if (q->heavy[k])
            g->atom[fill[g->cell[k]]++] = k;
    free(fill);
    return 0;
}

typedef struct pairbuf {
    size_t (*p)[2];
    double *d;
    size_t n, cap;
} pairbuf;

static int pair_push(pairbuf *b, size_t i, size_t j, double d)
{
    if (b->n == b->cap) {
        size_t c = b->cap * 2 + 256;
        size_t (*np)[2] = mm_realloc_array(b->p, c, sizeof *np);
        if (np)
            b->p = np;
        double *nd = mm_realloc_array(b->d, c, sizeof *nd);
        if (nd)
            b->d = nd;
        if (!np || !nd)
            return -1;
        b->cap = c;
    }
    b->p[b->n][0] = i;
    b->p[b->n][1] = j;
    b->d[b->n++] = d;
    return 0;
}

/* The pairs (i, j > i) of atom i's 27 neighbouring cells. */
static int pairs_of(const mm_quality_topo *q, const grid *g, const double *x, size_t i,
                    double cutoff, pairbuf *b)
{
    size_t c[3];
    cell_of(g, x + 3 * i, c);
    for (int dz = -1; dz <= 1; dz++)
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                long cx = (long)c[0] + dx, cy = (long)c[1] + dy, cz = (long)c[2] + dz;
                if (cx < 0 || cy < 0 || cz < 0 || cx >= (long)g->dim[0]
                    || cy >= (long)g->dim[1] || cz >= (long)g->dim[2])
                    continue;
                size_t cell = ((size_t)cz * g->dim[1] + (size_t)cy) * g->dim[0] + (size_t)cx;
                for (size_t s = g->start[cell]; s < g->start[cell + 1]; s++) {
                    size_t j = g->atom[s];
                    if (j <= i)
                        continue;
                    const double *p = x + 3 * i, *r = x + 3 * j;
                    double d2 = (p[0] - r[0]) * (p[0] - r[0]) + (p[1] - r[1]) * (p[1] - r[1])
                                + (p[2] - r[2]) * (p[2] - r[2]);
                    if (d2 < cutoff * cutoff && !excluded(q, i, j)
                        && pair_push(b, i, j, sqrt(d2)))
                        return -1;
                }
            }
    return 0;
}

int mm_quality_pairs(const mm_quality_topo *q, const double *x, double cutoff,
                     size_t (**pairs)[2], double **d, size_t *np)
{
    grid g;
    pairbuf b = {NULL, NULL, 0, 0};
    int rc = grid_build(q, x, cutoff, &g);
    for (size_t i = 0; !rc && i < q->n; i++)
        if (q->heavy[i])
            rc = pairs_of(q, &g, x, i, cutoff, &b);
    grid_free(&g);
    if (rc) {
        free(b.p);
        free(b.d);
        return -1;
    }
    *pairs = b.p;
    *d = b.d;
    *np = b.n;
    return 0;
}

/* Broad Ramachandran boxes (degrees) of the allowed and generously allowed
 * regions, drawn after Morris et al. 1992 (PROCHECK) and Lovell et al.
 * 2003 (MolProbity's general case): beta and PPII, right-handed helix with
 * the bridge, and the left-handed helix.  Glycine is allowed everywhere;
 * proline only at phi in [-120, -30].  Boxes are looser than the contours,
 * so a residue outside them is clearly disallowed. */
static int rama_allowed(double phi, double psi, int cls)
{
    if (cls == 1)
        return 1;
    if (cls == 2 && (phi < -120 || phi > -30))
        return 0;
    if (phi <= -40 && (psi >= 80 || psi <= -160))
        return 1;
    if (phi >= -170 && phi <= -20 && psi >= -120 && psi <= 60)
        return 1;
    return phi >= 20 && phi <= 120 && psi >= -60 && psi <= 100;
}

static void measure_bonds(const mm_quality_topo *q, const double *x, mm_quality_row *row)
{
    for (size_t b = 0; b < q->nb; b++) {
        double l = dist(x + 3 * q->bonds[b].i, x + 3 * q->bonds[b].j);
        if (q->bonds[b].kind == MM_BOND_CA) {
            row->ca_breaks += l > MM_QUALITY_CA_BREAK;
            continue;
        }
        double dv = beyond(l, q->la[b], q->lb[b]);
        row->max_bond_dev = dv > row->max_bond_dev ? dv : row->max_bond_dev;
    }
}

static void measure_angles(const mm_quality_topo *q, const double *x, mm_quality_row *row)
{
    double sum = 0;
    for (size_t m = 0; m < q->na; m++) {
        const size_t *t = q->ang[m];
        double th = angle_at(x + 3 * t[0], x + 3 * t[1], x + 3 * t[2]);
        double dv = beyond(th, q->tha[m], q->thb[m]);
        sum += dv;
        row->angles_off10 += dv > 10;
        if (q->tau[m]) {
            double lo = MM_QUALITY_TAU - MM_QUALITY_TAU_TOL, hi = MM_QUALITY_TAU + MM_QUALITY_TAU_TOL;
            int ends_in = q->tha[m] >= lo && q->tha[m] <= hi && q->thb[m] >= lo && q->thb[m] <= hi;
            row->tau_outliers += ends_in && (th < lo || th > hi);
        }
    }
    row->angle_mean_dev = q->na ? sum / (double)q->na : 0;
}

static void measure_torsions(const mm_quality_topo *q, const double *x, mm_quality_row *row)
{
    for (size_t m = 0; m < q->nom; m++) {
        const size_t *t = q->om[m];
        double w = off_planar(dihedral(x + 3 * t[0], x + 3 * t[1], x + 3 * t[2], x + 3 * t[3]));
        double hi = fmax(q->oa[m], q->ob[m]);
        row->omega_max = fmax(row->omega_max, w);
        row->omega_beyond = fmax(row->omega_beyond, w > hi ? w - hi : 0);
        row->peptide_breaks += dist(x + 3 * t[1], x + 3 * t[2]) > MM_QUALITY_PEPTIDE_BREAK;
    }
    for (size_t m = 0; m < q->nv; m++) {
        if (q->vkind[m] != MM_QVOL_CHIRAL || (q->va[m] > 0) != (q->vb[m] > 0))
            continue;
        const size_t *t = q->vol[m];
        double v = mm_quality_volume(x + 3 * t[0], x + 3 * t[1], x + 3 * t[2], x + 3 * t[3]);
        row->chirality_inversions += (v > 0) != (q->va[m] > 0);
    }
    size_t bad = 0;
    for (size_t m = 0; m < q->nrama; m++) {
        const size_t *t = q->rama[m];
        double phi = dihedral(x + 3 * t[0], x + 3 * t[1], x + 3 * t[2], x + 3 * t[3]);
        double psi = dihedral(x + 3 * t[1], x + 3 * t[2], x + 3 * t[3], x + 3 * t[4]);
        bad += !rama_allowed(phi, psi, q->rclass[m]);
    }
    row->rama_disallowed = q->nrama ? (double)bad / (double)q->nrama : 0;
}

int mm_quality_measure(const mm_quality_topo *q, const double *x, mm_quality_row *row,
                       mm_err *err)
{
    size_t (*pairs)[2] = NULL, np = 0;
    double *d = NULL;
    memset(row, 0, sizeof *row);
    row->closest = 3;
    if (mm_quality_pairs(q, x, 3, &pairs, &d, &np))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < np; k++) {
        size_t i = pairs[k][0], j = pairs[k][1];
        /* two copies of one atom (one-to-many pairs) are no clash */
        if (dist(q->a + 3 * i, q->a + 3 * j) < 0.5 || dist(q->b + 3 * i, q->b + 3 * j) < 0.5)
            continue;
        row->clashes += d[k] < MM_QUALITY_CLASH;
        row->closest = fmin(row->closest, d[k]);
    }
    free(pairs);
    free(d);
    measure_bonds(q, x, row);
    measure_angles(q, x, row);
    measure_torsions(q, x, row);
    return MM_OK;
}

#define WORST_MAX(f) w.f = rows[k].f > w.f ? rows[k].f : w.f

void mm_quality_worst(const mm_quality_row *rows, size_t n, mm_quality_row *worst)
{
    mm_quality_row w = rows[0];
    for (size_t k = 1; k < n; k++) {
        WORST_MAX(clashes);
        w.closest = fmin(w.closest, rows[k].closest);
        WORST_MAX(ca_breaks);
        WORST_MAX(peptide_breaks);
        WORST_MAX(chirality_inversions);
        WORST_MAX(omega_max);
        WORST_MAX(omega_beyond);
        WORST_MAX(angle_mean_dev);
        WORST_MAX(angles_off10);
        WORST_MAX(tau_outliers);
        WORST_MAX(rama_disallowed);
        WORST_MAX(max_bond_dev);
        WORST_MAX(restore_rmsd);
    }
    *worst = w;
}

int mm_quality_unrelated(double identity, double rmsd_after, double rigid_fraction, char *why,
                         size_t len)
{
    if (identity >= 0 && identity < 0.30)
        return snprintf(why, len, "sequence identity %.0f%% is below 30%%", 100 * identity), 1;
    if (rmsd_after > 12)
        return snprintf(why, len, "RMSD after the fit %.1f Å is above 12 Å", rmsd_after), 1;
    if (rigid_fraction < 0.2)
        return snprintf(why, len, "the rigid part is %.0f%% of the pairs, below 20%%",
                        100 * rigid_fraction), 1;
    if (len)
        why[0] = '\0';
    return 0;
}
