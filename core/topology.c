/* core/topology.c — Betti numbers and voids from the zero alpha-shape
 * (see core/topology.h for the method). */
#include "core/topology.h"

#include <stdlib.h>

#include "core/alloc.h"
#include "core/ballgrid.h"
#include "core/unionfind.h"

static size_t *uf_create(size_t n)
{
    size_t *parent = mm_alloc_array(n, sizeof *parent);
    if (parent)
        for (size_t i = 0; i < n; i++)
            parent[i] = i;
    return parent;
}

/* β0 and each sphere's component, by union-find over the shape's vertices
 * and edges. */
static int shape_components(const mm_alpha_view *v, mm_topology *t,
                            mm_err *err)
{
    size_t *parent = uf_create(v->n_spheres);
    size_t next = 0;
    if (!parent)
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    for (size_t e = 0; e < v->n_edges; e++)
        mm_uf_union(parent, v->edges[2 * e], v->edges[2 * e + 1]);
    for (size_t i = 0; i < v->n_spheres; i++) {
        size_t root = mm_uf_find(parent, i);
        if (v->status[i] != MM_ALPHA_VERTEX)
            t->component[i] = MM_TOPOLOGY_NONE;
        else if (root == i)
            t->component[i] = next++;
        else
            t->component[i] = t->component[root];
    }
    free(parent);
    t->n_components = next;
    t->beta0 = (long)next;
    return MM_OK;
}

/* A sphere outside the shape (hidden or exterior) has its ball inside the
 * union of the others, hence inside one component: that of the lowest-index
 * shape sphere its ball overlaps. */
static int place_outsiders(const mm_alpha_view *v, mm_topology *t,
                           mm_err *err)
{
    mm_ballgrid *g = NULL;
    unsigned char *skip = mm_alloc_array(v->n_spheres, 1);
    size_t *near = mm_alloc_array(v->n_spheres, sizeof *near);
    int rc = MM_ENOMEM;
    if (skip && near) {
        for (size_t i = 0; i < v->n_spheres; i++)
            skip[i] = v->status[i] != MM_ALPHA_VERTEX;
        rc = mm_ballgrid_create(v->n_spheres, v->xyz, v->r, skip, &g, err);
    }
    for (size_t i = 0; rc == MM_OK && i < v->n_spheres; i++) {
        if (!skip[i])
            continue;
        size_t m = mm_ballgrid_near(g, v->xyz + 3 * i, v->r[i], near);
        size_t best = MM_TOPOLOGY_NONE;
        for (size_t k = 0; k < m; k++)
            if (near[k] < best)
                best = near[k];
        t->component[i] = best == MM_TOPOLOGY_NONE ? best : t->component[best];
    }
    mm_ballgrid_free(g);
    free(skip);
    free(near);
    if (rc == MM_ENOMEM)
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    return rc;
}

/* Glues the complement: node c for finite cell c not in the shape, node
 * n_cells for the whole infinite side, joined across facets not in the
 * shape. */
static int glue_complement(const mm_alpha_view *v, size_t *parent,
                           mm_err *err)
{
    size_t outside = v->n_cells;
    for (size_t c = 0; c < v->n_cells; c++) {
        if (v->cell_in_shape[c])
            continue;
        for (int k = 0; k < 4; k++) {
            size_t nb = v->cell_neighbors[4 * c + (size_t)k];
            if (v->facet_in_shape[4 * c + (size_t)k])
                continue;
            if (nb == MM_ALPHA_INFINITE) {
                mm_uf_union(parent, c, outside);
                continue;
            }
            if (nb >= v->n_cells || v->cell_in_shape[nb])
                return mm_err_set(err, MM_EINTERNAL, "topology: facet %d of "
                                  "cell %zu is outside the shape but its "
                                  "neighbour is not", k, c);
            mm_uf_union(parent, c, nb);
        }
    }
    return MM_OK;
}

/* Lists the bounded complement components (voids) in order of their
 * lowest cell; parent is the glued union-find of glue_complement. */
static int collect_voids(const mm_alpha_view *v, size_t *parent,
                         mm_topology *t, mm_err *err)
{
    size_t out_root = mm_uf_find(parent, v->n_cells), nv = 0, nc = 0;
    size_t *id = mm_alloc_array(v->n_cells, sizeof *id);
    if (!id)
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    for (size_t c = 0; c < v->n_cells; c++) {
        size_t root = mm_uf_find(parent, c);
        id[c] = MM_TOPOLOGY_NONE;
        if (v->cell_in_shape[c] || root == out_root)
            continue;
        id[c] = root == c ? nv++ : id[root];
        nc++;
    }
    t->void_start = mm_calloc_array(nv + 1, sizeof *t->void_start);
    t->void_cells = mm_alloc_array(nc, sizeof *t->void_cells);
    if (!t->void_start || !t->void_cells) {
        free(id);
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    }
    for (size_t c = 0; c < v->n_cells; c++)
        if (id[c] != MM_TOPOLOGY_NONE)
            t->void_start[id[c] + 1]++;
    for (size_t k = 0; k < nv; k++)
        t->void_start[k + 1] += t->void_start[k];
    size_t *fill = parent; /* reused as per-void write positions */
    for (size_t k = 0; k < nv; k++)
        fill[k] = t->void_start[k];
    for (size_t c = 0; c < v->n_cells; c++)
        if (id[c] != MM_TOPOLOGY_NONE)
            t->void_cells[fill[id[c]]++] = c;
    free(id);
    t->n_voids = nv;
    t->beta2 = (long)nv;
    return MM_OK;
}

static int complement_components(const mm_alpha_view *v, mm_topology *t,
                                 mm_err *err)
{
    size_t *parent = uf_create(v->n_cells + 1);
    int rc;
    if (!parent)
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    rc = glue_complement(v, parent, err);
    if (rc == MM_OK)
        rc = collect_voids(v, parent, t, err);
    free(parent);
    return rc;
}

int mm_topology_compute(const mm_alpha *a, mm_topology **out, mm_err *err)
{
    mm_alpha_view v;
    mm_topology *t = calloc(1, sizeof *t);
    int rc;
    if (!t)
        return mm_err_set(err, MM_ENOMEM, "topology: out of memory");
    mm_alpha_get_view(a, &v);
    t->component = mm_alloc_array(v.n_spheres, sizeof *t->component);
    if (!t->component) {
        rc = mm_err_set(err, MM_ENOMEM, "topology: out of memory");
        goto fail;
    }
    rc = shape_components(&v, t, err);
    if (rc == MM_OK && v.n_vertices < v.n_spheres)
        rc = place_outsiders(&v, t, err);
    if (rc != MM_OK)
        goto fail;
    rc = complement_components(&v, t, err);
    if (rc != MM_OK)
        goto fail;
    t->euler = (long)v.n_vertices - (long)v.n_shape_edges + (long)v.n_triangles -
               (long)v.n_tetrahedra;
    t->beta1 = t->beta0 + t->beta2 - t->euler;
    if (t->beta1 < 0) {
        rc = mm_err_set(err, MM_EINTERNAL, "topology: negative beta1 "
                        "(b0 %ld, b2 %ld, chi %ld)", t->beta0, t->beta2,
                        t->euler);
        goto fail;
    }
    *out = t;
    return MM_OK;
fail:
    mm_topology_free(t);
    return rc;
}

int mm_topology_of_spheres(size_t n, const double *xyz, const double *r,
                           mm_topology **out, mm_err *err)
{
    mm_alpha *a = NULL;
    int rc = mm_alpha_create_flags(n, xyz, r, MM_ALPHA_LEAN, &a, err);
    if (rc != MM_OK)
        return rc;
    rc = mm_topology_compute(a, out, err);
    mm_alpha_free(a);
    return rc;
}

void mm_topology_free(mm_topology *t)
{
    if (!t)
        return;
    free(t->void_start);
    free(t->void_cells);
    free(t->component);
    free(t);
}
