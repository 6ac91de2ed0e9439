#include "core/hierarchy.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/alpha.h"
#include "core/kdtree.h"
#include "core/topology.h"
#include "core/unionfind.h"

void mm_hierarchy_enclose(const double *ca, double ra, const double *cb, double rb,
                          double *c, double *r)
{
    double d[3] = {cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len + rb <= ra) {
        memcpy(c, ca, 3 * sizeof *c);
        *r = ra;
        return;
    }
    if (len + ra <= rb) {
        memcpy(c, cb, 3 * sizeof *c);
        *r = rb;
        return;
    }
    /* The enclosing sphere's diameter spans the far sides of both. */
    double R = (len + ra + rb) / 2;
    double t = (R - ra) / len;
    for (int k = 0; k < 3; k++)
        c[k] = ca[k] + t * d[k];
    /* Round outward so that enclosure holds in floating point too. */
    *r = R * (1 + 1e-12) + 1e-12;
}

/* A merge candidate: two spheres of the current level and the radius of
 * the sphere that would enclose both. */
typedef struct cand {
    double r;
    size_t a, b;
} cand;

static int by_radius(const void *pa, const void *pb)
{
    const cand *x = pa, *y = pb;
    if (x->r != y->r)
        return x->r < y->r ? -1 : 1;
    if (x->a != y->a)
        return x->a < y->a ? -1 : 1;
    return (x->b > y->b) - (x->b < y->b);
}

typedef struct cand_list {
    cand *v;
    size_t n, cap;
} cand_list;

static int push(cand_list *l, const mm_hnode *lv, size_t a, size_t b)
{
    if (a == b)
        return 0;
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 1024;
        cand *nv = mm_realloc_array(l->v, nc, sizeof *nv);
        if (!nv)
            return -1;
        l->v = nv;
        l->cap = nc;
    }
    double c[3];
    cand *e = &l->v[l->n++];
    e->a = a < b ? a : b;
    e->b = a < b ? b : a;
    mm_hierarchy_enclose(lv[a].c, lv[a].r, lv[b].c, lv[b].r, c, &e->r);
    return 0;
}

typedef struct hidden_link {
    size_t visible, hidden;
} hidden_link;

static int by_visible(const void *pa, const void *pb)
{
    const hidden_link *x = pa, *y = pb;
    if (x->visible != y->visible)
        return x->visible < y->visible ? -1 : 1;
    return (x->hidden > y->hidden) - (x->hidden < y->hidden);
}

/* Links every hidden sphere to its nearest visible one: a ball inside the
 * union has no alpha-shape edge, yet must merge with something.  The hidden
 * spheres that share a visible one are also chained to each other (in
 * index order): with only the star of links to the visible sphere, a level
 * could merge one pair of them, and n coincident atoms would make n levels
 * of up to n nodes each (quadratic); with the chain they pair off among
 * themselves and each level halves them. */
static int link_hidden(const mm_alpha_view *v, const mm_hnode *lv, cand_list *l, size_t *uf,
                       mm_err *err)
{
    if (v->n_hidden == 0)
        return MM_OK;
    size_t nv = v->n_vertices, nh = 0;
    double *pts = mm_alloc_array(nv, 3 * sizeof *pts);
    hidden_link *hl = mm_alloc_array(v->n_hidden, sizeof *hl);
    mm_kdtree *tree = NULL;
    int rc = pts && hl ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; !rc && i < nv; i++)
        memcpy(pts + 3 * i, lv[v->vertices[i]].c, 3 * sizeof *pts);
    if (!rc)
        rc = mm_kdtree_create(nv, pts, &tree, err);
    for (size_t i = 0; !rc && i < v->n_spheres; i++) {
        if (v->status[i] != MM_ALPHA_HIDDEN)
            continue;
        double d2;
        long j = mm_kdtree_nearest(tree, lv[i].c, &d2);
        if (j < 0)
            continue;
        size_t k = v->vertices[j];
        if (push(l, lv, i, k))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        mm_uf_union(uf, i, k);
        hl[nh].visible = k;
        hl[nh++].hidden = i;
    }
    if (!rc && nh)
        qsort(hl, nh, sizeof *hl, by_visible);
    for (size_t i = 1; !rc && i < nh; i++)
        if (hl[i].visible == hl[i - 1].visible && push(l, lv, hl[i - 1].hidden, hl[i].hidden))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    mm_kdtree_free(tree);
    free(pts);
    free(hl);
    return rc;
}

static double dist2(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

/* Kruskal over the triangulation's edges, shortest first, between the
 * components that the shape edges (and hidden links) leave apart.  An edge
 * inside one component now stays inside one and joins nothing, so only
 * the others are sorted (most edges of a protein are in its shape). */
static int join_components(const mm_alpha_view *v, const mm_hnode *lv, cand_list *l, size_t *uf,
                           mm_err *err)
{
    size_t n = 0;
    cand *e = mm_alloc_array(v->n_tri_edges, sizeof *e);
    if (!e)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < v->n_tri_edges; i++) {
        size_t a = v->tri_edges[2 * i], b = v->tri_edges[2 * i + 1];
        if (mm_uf_find(uf, a) == mm_uf_find(uf, b))
            continue;
        e[n].a = a;
        e[n].b = b;
        e[n++].r = dist2(lv[a].c, lv[b].c);
    }
    qsort(e, n, sizeof *e, by_radius);
    int rc = MM_OK;
    for (size_t i = 0; i < n && !rc; i++) {
        if (!mm_uf_union(uf, e[i].a, e[i].b))
            continue;
        if (push(l, lv, e[i].a, e[i].b))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    free(e);
    return rc;
}

static int candidates(const mm_hnode *lv, size_t n, cand_list *l, mm_err *err)
{
    double *xyz = mm_alloc_array(n, 3 * sizeof *xyz), *r = mm_alloc_array(n, sizeof *r);
    size_t *uf = mm_alloc_array(n, sizeof *uf);
    mm_alpha *a = NULL;
    int rc = MM_OK;
    if (!xyz || !r || !uf) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        memcpy(xyz + 3 * i, lv[i].c, sizeof lv[i].c);
        r[i] = lv[i].r;
        uf[i] = i;
    }
    if ((rc = mm_alpha_create_flags(n, xyz, r, MM_ALPHA_EDGES, &a, err)))
        goto done;
    mm_alpha_view v;
    mm_alpha_get_view(a, &v);
    for (size_t i = 0; i < v.n_edges && !rc; i++) {
        size_t x = v.edges[2 * i], y = v.edges[2 * i + 1];
        mm_uf_union(uf, x, y);
        if (push(l, lv, x, y))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (!rc)
        rc = link_hidden(&v, lv, l, uf, err);
    if (!rc)
        rc = join_components(&v, lv, l, uf, err);
done:
    mm_alpha_free(a);
    free(xyz);
    free(r);
    free(uf);
    return rc;
}

/* Level k+1 from level k: a greedy maximal matching over the candidates,
 * smallest enclosing radius first. */
static int next_level(mm_hnode *lv, size_t n, mm_hnode **out, size_t *nout, mm_err *err)
{
    cand_list l = {NULL, 0, 0};
    size_t *mate = mm_alloc_array(n, sizeof *mate);
    mm_hnode *up = NULL;
    int rc = mate ? candidates(lv, n, &l, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        goto done;
    qsort(l.v, l.n, sizeof *l.v, by_radius);
    for (size_t i = 0; i < n; i++)
        mate[i] = MM_HNONE;
    for (size_t i = 0; i < l.n; i++)
        if (mate[l.v[i].a] == MM_HNONE && mate[l.v[i].b] == MM_HNONE) {
            mate[l.v[i].a] = l.v[i].b;
            mate[l.v[i].b] = l.v[i].a;
        }
    if (!(up = mm_calloc_array(n, sizeof *up))) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto done;
    }
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (mate[i] != MM_HNONE && mate[i] < i)
            continue;
        mm_hnode *p = &up[m];
        p->child[0] = i;
        p->child[1] = mate[i];
        p->parent = MM_HNONE;
        p->volume = lv[i].volume;
        if (mate[i] == MM_HNONE) {
            memcpy(p->c, lv[i].c, sizeof p->c);
            p->r = lv[i].r;
        } else {
            mm_hierarchy_enclose(lv[i].c, lv[i].r, lv[mate[i]].c, lv[mate[i]].r, p->c, &p->r);
            p->volume += lv[mate[i]].volume;
            lv[mate[i]].parent = m;
        }
        lv[i].parent = m++;
    }
    if (m == n && n > 1)
        rc = mm_err_set(err, MM_EINTERNAL, "hierarchy: no merge possible among %zu spheres", n);
    *out = up;
    *nout = m;
    up = NULL;
done:
    free(up);
    free(l.v);
    free(mate);
    return rc;
}

/* Numbers the leaves depth-first from the root, so that every node's
 * level-0 spheres are one contiguous range. */
static void assign_leaves(mm_hierarchy *h, size_t k, size_t i, size_t *next)
{
    mm_hnode *node = &h->level[k][i];
    node->leaf_first = *next;
    if (k == 0) {
        h->leaves[(*next)++] = i;
    } else {
        for (int c = 0; c < 2; c++)
            if (node->child[c] != MM_HNONE)
                assign_leaves(h, k - 1, node->child[c], next);
    }
    node->leaf_count = *next - node->leaf_first;
}

static int add_level(mm_hierarchy *h, mm_hnode *lv, size_t n, mm_err *err)
{
    mm_hnode **nl = mm_realloc_array(h->level, h->nlevels + 1, sizeof *nl);
    if (nl)
        h->level = nl;
    size_t *nc = nl ? mm_realloc_array(h->count, h->nlevels + 1, sizeof *nc) : NULL;
    if (nc)
        h->count = nc;
    if (!nl || !nc) {
        free(lv);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    h->level[h->nlevels] = lv;
    h->count[h->nlevels++] = n;
    return MM_OK;
}

static int leaf_level(const mm_spheres *s, mm_hnode **out, mm_err *err)
{
    mm_hnode *lv = mm_calloc_array(s->n, sizeof *lv);
    if (!lv)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < s->n; i++) {
        memcpy(lv[i].c, s->xyz + 3 * i, sizeof lv[i].c);
        lv[i].r = s->r[i];
        lv[i].parent = lv[i].child[0] = lv[i].child[1] = MM_HNONE;
        lv[i].volume = 4.0 / 3.0 * M_PI * s->r[i] * s->r[i] * s->r[i];
    }
    *out = lv;
    return MM_OK;
}

int mm_hierarchy_build(const mm_spheres *s, mm_hierarchy **out, mm_err *err)
{
    mm_hierarchy *h = calloc(1, sizeof *h);
    mm_hnode *lv = NULL;
    if (!h)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (s->n == 0) {
        free(h);
        return mm_err_set(err, MM_EEMPTY, "hierarchy of no spheres");
    }
    int rc = leaf_level(s, &lv, err);
    if (!rc)
        rc = add_level(h, lv, s->n, err);
    while (!rc && h->count[h->nlevels - 1] > 1) {
        size_t m = 0;
        mm_hnode *up = NULL;
        rc = next_level(h->level[h->nlevels - 1], h->count[h->nlevels - 1], &up, &m, err);
        if (rc)
            free(up);
        else
            rc = add_level(h, up, m, err);
    }
    if (!rc && !(h->leaves = mm_alloc_array(s->n, sizeof *h->leaves)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc) {
        mm_hierarchy_free(h);
        return rc;
    }
    size_t next = 0;
    assign_leaves(h, h->nlevels - 1, 0, &next);
    *out = h;
    return MM_OK;
}

void mm_hierarchy_free(mm_hierarchy *h)
{
    if (!h)
        return;
    for (size_t k = 0; k < h->nlevels; k++)
        free(h->level[k]);
    free(h->level);
    free(h->count);
    free(h->leaves);
    free(h);
}

/* β1, β2 of the union of the level-0 spheres under node (k, i). */
static int node_betti(mm_hierarchy *h, size_t k, size_t i, mm_err *err)
{
    mm_hnode *node = &h->level[k][i];
    size_t n = node->leaf_count;
    double *xyz = mm_alloc_array(n, 3 * sizeof *xyz), *r = mm_alloc_array(n, sizeof *r);
    mm_topology *t = NULL;
    int rc = MM_OK;
    if (!xyz || !r) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto done;
    }
    for (size_t j = 0; j < n; j++) {
        const mm_hnode *leaf = &h->level[0][h->leaves[node->leaf_first + j]];
        memcpy(xyz + 3 * j, leaf->c, sizeof leaf->c);
        r[j] = leaf->r;
    }
    if ((rc = mm_topology_of_spheres(n, xyz, r, &t, err)) == MM_OK) {
        node->beta1 = t->beta1;
        node->beta2 = t->beta2;
        node->sig_computed = 1;
    }
done:
    mm_topology_free(t);
    free(xyz);
    free(r);
    return rc;
}

/* A node needs its own computation when its parent has a hole or a void
 * (or it is the root) and it is not a plain copy of its only child's
 * parent (carried-over nodes share their child's leaves). */
static int wanted(const mm_hierarchy *h, size_t k, size_t i)
{
    const mm_hnode *node = &h->level[k][i];
    if (node->parent == MM_HNONE)
        return 1;
    const mm_hnode *p = &h->level[k + 1][node->parent];
    return p->sig_computed && (p->beta1 != 0 || p->beta2 != 0);
}

int mm_hierarchy_signatures(mm_hierarchy *h, mm_err *err)
{
    int rc = MM_OK;
    h->n_signatures = 0;
    for (size_t k = h->nlevels; k-- > 0 && !rc;) {
        mm_hnode *lv = h->level[k];
        long n = (long)h->count[k];
        size_t done = 0;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : done)
        for (long i = 0; i < n; i++) {
            mm_err local;
            lv[i].sig_computed = 0;
            lv[i].beta1 = lv[i].beta2 = 0;
            if (!wanted(h, k, (size_t)i))
                continue;
            const mm_hnode *p = lv[i].parent == MM_HNONE ? NULL : &h->level[k + 1][lv[i].parent];
            if (p && p->child[1] == MM_HNONE) {
                lv[i].beta1 = p->beta1;
                lv[i].beta2 = p->beta2;
                lv[i].sig_computed = 1;
                continue;
            }
            if (node_betti(h, k, (size_t)i, &local)) {
#pragma omp critical
                if (!rc)
                    rc = mm_err_set(err, local.code, "%s", local.msg);
            } else {
                done++;
            }
        }
        h->n_signatures += done;
    }
    return rc;
}

int mm_hierarchy_level_spheres(const mm_hierarchy *h, size_t k, mm_spheres **out, mm_err *err)
{
    if (k >= h->nlevels)
        return mm_err_set(err, MM_EINVAL, "no level %zu (the hierarchy has %zu)", k, h->nlevels);
    mm_spheres *s;
    int rc = mm_spheres_create(h->count[k], &s, err);
    if (rc)
        return rc;
    for (size_t i = 0; i < h->count[k]; i++) {
        memcpy(s->xyz + 3 * i, h->level[k][i].c, 3 * sizeof(double));
        s->r[i] = h->level[k][i].r;
        if (k == 0)
            s->atom[i] = i;
    }
    *out = s;
    return MM_OK;
}

int mm_hierarchy_refit(mm_hierarchy *h, const mm_spheres *s, mm_err *err)
{
    if (s->n != h->count[0])
        return mm_err_set(err, MM_EINVAL, "hierarchy refit: %zu spheres for a tree of %zu",
                          s->n, h->count[0]);
    for (size_t i = 0; i < h->count[0]; i++) {
        memcpy(h->level[0][i].c, s->xyz + 3 * i, 3 * sizeof(double));
        h->level[0][i].r = s->r[i];
    }
    for (size_t k = 1; k < h->nlevels; k++)
        for (size_t i = 0; i < h->count[k]; i++) {
            mm_hnode *n = &h->level[k][i];
            const mm_hnode *a = &h->level[k - 1][n->child[0]];
            if (n->child[1] == MM_HNONE) {
                memcpy(n->c, a->c, sizeof n->c);
                n->r = a->r;
            } else {
                const mm_hnode *b = &h->level[k - 1][n->child[1]];
                mm_hierarchy_enclose(a->c, a->r, b->c, b->r, n->c, &n->r);
            }
        }
    return MM_OK;
}
