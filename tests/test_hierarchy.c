/* Hierarchy: parents enclose children, levels shrink to one root, leaf
 * ranges partition the atoms, the root's signature is the molecule's, and
 * computed signatures agree with the topology engine on random subtrees. */
#include "check.h"
#include "core/alpha.h"
#include "core/build.h"
#include "core/hierarchy.h"
#include "core/select.h"
#include "core/topology.h"
#include "formats/read.h"

static mm_spheres *spheres_of(mm_mol *m, double probe)
{
    mm_policy p;
    mm_selection *sel;
    mm_spheres *s;
    mm_err err;
    mm_policy_default(&p);
    if (mm_select(m, &p, &sel, &err) || mm_select_spheres(m, sel, probe, &s, NULL, 0, &err))
        return NULL;
    mm_selection_free(sel);
    return s;
}

static void betti_of_leaves(const mm_hierarchy *h, const mm_hnode *node, long *b1, long *b2)
{
    size_t n = node->leaf_count;
    double *xyz = malloc(3 * n * sizeof *xyz), *r = malloc(n * sizeof *r);
    for (size_t j = 0; j < n; j++) {
        const mm_hnode *leaf = &h->level[0][h->leaves[node->leaf_first + j]];
        memcpy(xyz + 3 * j, leaf->c, 3 * sizeof *xyz);
        r[j] = leaf->r;
    }
    mm_topology *t;
    mm_err err;
    *b1 = *b2 = -1;
    if (mm_topology_of_spheres(n, xyz, r, &t, &err) == MM_OK) {
        *b1 = t->beta1;
        *b2 = t->beta2;
        mm_topology_free(t);
    }
    free(xyz);
    free(r);
}

static void check_structure(const mm_hierarchy *h, size_t n)
{
    size_t bad_enclose = 0, bad_parent = 0;
    CHECK_INT(h->count[0], n);
    CHECK_INT(h->count[h->nlevels - 1], 1);
    for (size_t k = 1; k < h->nlevels; k++) {
        CHECK_MSG(h->count[k] < h->count[k - 1], "level %zu: %zu after %zu", k, h->count[k],
                  h->count[k - 1]);
        for (size_t i = 0; i < h->count[k]; i++) {
            const mm_hnode *p = &h->level[k][i];
            for (int c = 0; c < 2; c++) {
                if (p->child[c] == MM_HNONE)
                    continue;
                const mm_hnode *ch = &h->level[k - 1][p->child[c]];
                double dx = p->c[0] - ch->c[0], dy = p->c[1] - ch->c[1], dz = p->c[2] - ch->c[2];
                bad_enclose += sqrt(dx * dx + dy * dy + dz * dz) + ch->r > p->r;
                bad_parent += ch->parent != i;
            }
            CHECK(p->child[0] != MM_HNONE);
        }
    }
    CHECK_MSG(bad_enclose == 0, "%zu children stick out of their parents", bad_enclose);
    CHECK_INT(bad_parent, 0);
    unsigned char *seen = calloc(n, 1);
    size_t dup = 0;
    for (size_t i = 0; i < n; i++)
        dup += seen[h->leaves[i]]++ != 0;
    CHECK_INT(dup, 0);
    free(seen);
    CHECK_INT(h->level[h->nlevels - 1][0].leaf_count, n);
}

static void check_signatures(mm_hierarchy *h, const mm_spheres *s, int samples)
{
    mm_err err;
    mm_topology *t;
    CHECK(mm_hierarchy_signatures(h, &err) == MM_OK);
    CHECK(mm_topology_of_spheres(s->n, s->xyz, s->r, &t, &err) == MM_OK);
    const mm_hnode *root = &h->level[h->nlevels - 1][0];
    CHECK_INT(root->beta1, t->beta1);
    CHECK_INT(root->beta2, t->beta2);
    mm_topology_free(t);
    unsigned seed = 7;
    for (int q = 0; q < samples; q++) {
        seed = seed * 1103515245u + 12345u;
        size_t k = (seed >> 8) % h->nlevels;
        seed = seed * 1103515245u + 12345u;
        size_t i = (seed >> 8) % h->count[k];
        const mm_hnode *node = &h->level[k][i];
        if (!node->sig_computed)
            continue;
        long b1, b2;
        betti_of_leaves(h, node, &b1, &b2);
        CHECK_MSG(b1 == node->beta1 && b2 == node->beta2, "level %zu node %zu: (%ld,%ld) vs (%ld,%ld)",
                  k, i, node->beta1, node->beta2, b1, b2);
    }
}

static void run_case(mm_mol *m, double probe, long want_b1, long want_b2)
{
    mm_hierarchy *h;
    mm_err err;
    mm_spheres *s = spheres_of(m, probe);
    CHECK(s != NULL);
    if (!s)
        return;
    CHECK(mm_hierarchy_build(s, &h, &err) == MM_OK);
    check_structure(h, s->n);
    check_signatures(h, s, 40);
    if (want_b1 >= 0) {
        CHECK_INT(h->level[h->nlevels - 1][0].beta1, want_b1);
        CHECK_INT(h->level[h->nlevels - 1][0].beta2, want_b2);
    }
    mm_hierarchy_free(h);
    mm_spheres_free(s);
    mm_mol_free(m);
}

static void test_shapes(void)
{
    mm_mol *m;
    mm_err err;
    CHECK(mm_build_c60(1.44, &m, &err) == MM_OK);
    run_case(m, 0, 0, 1);
    CHECK(mm_build_nanotube(6, 6, 15, &m, &err) == MM_OK);
    run_case(m, 0, 1, 0);
    CHECK(mm_build_polyala(12, -57, -47, &m, &err) == MM_OK);
    run_case(m, 0, -1, -1);
}

static void test_tiny(void)
{
    mm_spheres *s;
    mm_hierarchy *h;
    mm_err err;
    for (size_t n = 1; n <= 4; n++) {
        mm_spheres_create(n, &s, &err);
        for (size_t i = 0; i < n; i++) {
            s->xyz[3 * i] = (double)i * 1.5;
            s->r[i] = 1.0;
        }
        if (n == 4)
            s->xyz[9] = 0; /* a duplicate of sphere 0: hidden */
        CHECK(mm_hierarchy_build(s, &h, &err) == MM_OK);
        check_structure(h, n);
        mm_hierarchy_free(h);
        mm_spheres_free(s);
    }
}

static void test_proteins(void)
{
    static const char *const files[] = {"adk/adk_closed.pdb", "pdb/1UYD.pdb"};
    for (size_t f = 0; f < 2; f++) {
        mm_mol *m;
        mm_err err;
        if (mm_read(check_data(files[f]), NULL, &m, &err)) {
            CHECK_MSG(0, "%s", err.msg);
            continue;
        }
        run_case(m, f ? 1.4 : 0, -1, -1);
    }
}

static int polyala_side(int n, mm_mol **m, mm_selection **sel, mm_spheres **sph)
{
    mm_err err;
    mm_policy p;
    mm_policy_default(&p);
    if (mm_build_polyala(n, -57, -47, m, &err) || mm_select(*m, &p, sel, &err))
        return -1;
    return mm_select_spheres(*m, *sel, 0, sph, NULL, 0, &err);
}

/* The hierarchy's edges-only alpha shape (MM_ALPHA_EDGES) gives the same
 * status, vertices, shape edges and triangulation edges as the full one,
 * and no triangles, tetrahedra or cells. */
static void test_edges_only(void)
{
    mm_mol *m;
    mm_err err;
    if (mm_read(check_data("adk/adk_closed.pdb"), NULL, &m, &err)) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    mm_spheres *s = spheres_of(m, 0);
    mm_alpha *full = NULL, *edges = NULL;
    CHECK(s != NULL);
    if (s && mm_alpha_create(s->n, s->xyz, s->r, &full, &err) == MM_OK &&
        mm_alpha_create_flags(s->n, s->xyz, s->r, MM_ALPHA_EDGES, &edges, &err) == MM_OK) {
        mm_alpha_view f, e;
        mm_alpha_get_view(full, &f);
        mm_alpha_get_view(edges, &e);
        CHECK_INT(e.dim, 3);
        CHECK_INT(e.n_hidden, f.n_hidden);
        CHECK(memcmp(e.status, f.status, s->n) == 0);
        CHECK_INT(e.n_vertices, f.n_vertices);
        CHECK(memcmp(e.vertices, f.vertices, f.n_vertices * sizeof *f.vertices) == 0);
        CHECK_INT(e.n_edges, f.n_edges);
        CHECK(f.n_edges > s->n);
        CHECK(memcmp(e.edges, f.edges, 2 * f.n_edges * sizeof *f.edges) == 0);
        CHECK_INT(e.n_tri_edges, f.n_tri_edges);
        CHECK(memcmp(e.tri_edges, f.tri_edges, 2 * f.n_tri_edges * sizeof *f.tri_edges) == 0);
        CHECK(e.triangles == NULL && e.tetrahedra == NULL && e.cells == NULL);
        CHECK_INT(e.n_cells, 0);
    } else {
        CHECK_MSG(0, "%s", err.msg);
    }
    mm_alpha_free(full);
    mm_alpha_free(edges);
    mm_spheres_free(s);
    mm_mol_free(m);
}

/* A rigid translation of a frame: the refitted tree is the old one
 * translated (enclosing spheres are translation-equivariant). */
static void test_refit(void)
{
    mm_mol *m;
    mm_selection *sel;
    mm_spheres *sph, *moved;
    mm_hierarchy *h = NULL, *ref = NULL;
    mm_err err;
    CHECK(polyala_side(12, &m, &sel, &sph) == MM_OK);
    CHECK(mm_hierarchy_build(sph, &h, &err) == MM_OK);
    CHECK(mm_hierarchy_build(sph, &ref, &err) == MM_OK);
    CHECK(mm_spheres_create(sph->n, &moved, &err) == MM_OK);
    for (size_t i = 0; i < sph->n; i++) {
        for (int d = 0; d < 3; d++)
            moved->xyz[3 * i + d] = sph->xyz[3 * i + d] + (d + 1) * 3.5;
        moved->r[i] = sph->r[i];
    }
    CHECK(mm_hierarchy_refit(h, moved, &err) == MM_OK);
    double worst = 0;
    for (size_t k = 0; k < h->nlevels; k++)
        for (size_t i = 0; i < h->count[k]; i++)
            for (int d = 0; d < 3; d++) {
                double e = fabs(h->level[k][i].c[d] - ref->level[k][i].c[d] - (d + 1) * 3.5);
                e += fabs(h->level[k][i].r - ref->level[k][i].r);
                worst = e > worst ? e : worst;
            }
    CHECK_NEAR(worst, 0, 1e-9);
    moved->n--;
    CHECK_INT(mm_hierarchy_refit(h, moved, &err), MM_EINVAL);
    mm_hierarchy_free(h);
    mm_hierarchy_free(ref);
    mm_spheres_free(moved);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(m);
}

/* n spheres at one centre: every level must pair most of them off, so the
 * levels number about log2 n and the nodes about 2n (a level that merged
 * one pair made n levels and n²/2 nodes: 80 s and 5 GB at n = 10,000). */
static void coincident(size_t n)
{
    mm_spheres *s;
    mm_hierarchy *h;
    mm_err err;
    CHECK(mm_spheres_create(n, &s, &err) == MM_OK);
    for (size_t i = 0; i < n; i++) {
        s->xyz[3 * i] = 1;
        s->xyz[3 * i + 1] = 2;
        s->xyz[3 * i + 2] = 3;
        s->r[i] = 1.7;
    }
    if (mm_hierarchy_build(s, &h, &err) != MM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        mm_spheres_free(s);
        return;
    }
    size_t nodes = 0, log2n = 0;
    for (size_t k = 0; k < h->nlevels; k++)
        nodes += h->count[k];
    while (((size_t)1 << log2n) < n)
        log2n++;
    CHECK_MSG(h->nlevels <= 2 * log2n + 2, "%zu coincident spheres: %zu levels", n, h->nlevels);
    CHECK_MSG(nodes <= 3 * n, "%zu coincident spheres: %zu nodes", n, nodes);
    CHECK_INT(h->count[h->nlevels - 1], 1);
    CHECK_INT(h->level[h->nlevels - 1][0].leaf_count, n);
    mm_hierarchy_free(h);
    mm_spheres_free(s);
}

static void test_coincident(void)
{
    coincident(1000);
    coincident(4000);
}

int main(void)
{
    RUN(test_coincident);
    RUN(test_tiny);
    RUN(test_shapes);
    RUN(test_proteins);
    RUN(test_edges_only);
    RUN(test_refit);
    return check_report();
}
