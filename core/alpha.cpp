/* core/alpha.cpp — the CGAL adapter behind core/alpha.h.
 *
 * CGAL 5.5: Regular_triangulation_3 on the EPICK kernel (exact predicates).
 * The zero alpha-shape is classified here, with the kernel's exact
 * predicates and exactly the rules of CGAL's Fixed_alpha_shape_3 at α = 0
 * (a cell is in when its orthogonal sphere has radius² <= 0; a facet, edge
 * or vertex when a simplex it bounds is in, or when it is Gabriel and its
 * own orthogonal sphere has radius² <= 0; a vertex with no edge in is in
 * when it is Gabriel).  Doing it here rather than through
 * Fixed_alpha_shape_3 saves that class's map of every edge and a second
 * walk over edges and facets: each vertex's edges are found once from its
 * incident cells, already in order.  Each vertex carries its input index
 * and each finite cell its position in the sorted cell list, so adjacency
 * needs no hash map.  Everything CGAL gives is translated into input
 * indices and sorted before it leaves this file, so the output does not
 * depend on CGAL's internal order.  The triangulation is freed as soon as
 * the arrays are extracted.  The lean mode (MM_ALPHA_LEAN), what topology,
 * voids and track use, classifies only what is not implied: see the
 * comment "Lean mode" below.  With it, everything molmorph voids does
 * on top of CGAL's bare insertion costs about 25-30% of that insertion
 * (tests/bench/topology.sh), where building and sorting full lists cost
 * 100-200%.
 */
/* CGAL's own consistency assertions cost about a fifth of the
 * triangulation time; the predicates stay exact without them. */
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include "core/alpha.h"

#ifdef MM_ALPHA_PARALLEL_TU
#include <tbb/task_arena.h>
#else
#include <omp.h>
#include <cstdlib>
#endif
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <utility>
#include <vector>

#include "core/guard.hpp"
#include "core/unionfind.h"

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Regular_triangulation_vertex_base_3<K> Rvb;
typedef CGAL::Triangulation_vertex_base_with_info_3<uint32_t, K, Rvb> Vb;
/* With Discard_hidden_points CGAL never stores a hidden point, but the
 * cell base still holds its container (a std::list by default, 24 bytes in
 * each of the ~7 cells per sphere).  This container holds nothing and has
 * no size to speak of, so a cell is 72 bytes instead of 104: less memory
 * and fewer cache lines for CGAL's insertion and for every walk here. */
struct No_hidden_points {
    typedef const K::Weighted_point_3 *iterator;
    typedef const K::Weighted_point_3 *const_iterator;
    iterator begin() const { return nullptr; }
    iterator end() const { return nullptr; }
};
typedef CGAL::Regular_triangulation_cell_base_3<
    K, CGAL::Triangulation_cell_base_3<K>, CGAL::Discard_hidden_points,
    No_hidden_points> Rcb;
typedef CGAL::Triangulation_cell_base_with_info_3<uint32_t, K, Rcb> Cb;
/* core/alpha_par.cpp compiles this file a second time with
 * MM_ALPHA_PARALLEL_TU: the same code on CGAL's concurrent data structure
 * (TBB), whose cells come in no fixed order; everything below sorts what it
 * gives, so the arrays are the same (see HACKING.md, "Parallel
 * triangulation"). */
#ifdef MM_ALPHA_PARALLEL_TU
typedef CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag> Tds;
#else
typedef CGAL::Triangulation_data_structure_3<Vb, Cb> Tds;
#endif
typedef CGAL::Regular_triangulation_3<K, Tds> Rt;
typedef K::Weighted_point_3 Wpoint;
typedef Rt::Vertex_handle Vh;
typedef Rt::Cell_handle Ch;

typedef std::array<size_t, 2> Idx2;
typedef std::array<size_t, 3> Idx3;
typedef std::array<size_t, 4> Idx4;
static_assert(sizeof(Idx4) == 4 * sizeof(size_t), "flat arrays need unpadded tuples");

const uint32_t NONE32 = UINT32_MAX;
/* Cells from which the cells and facets are classified on OpenMP's
 * threads (a pure function per cell into arrays by place; the lists and
 * union-finds are then filled in order, so the bytes do not depend on the
 * threads). */
const size_t PARALLEL_CELLS = 4096;

} // namespace

struct mm_alpha {
    const double *xyz = nullptr, *r = nullptr; /* the caller's */
    size_t n = 0;
    int dim = -1;
    std::vector<unsigned char> status;
    size_t n_hidden = 0;
    std::vector<Idx2> edges, tri_edges;
    std::vector<Idx3> triangles;
    std::vector<Idx4> tets, cells, neighbors;
    std::vector<size_t> vertices;
    std::vector<unsigned char> cell_in, facet_in, edge_in;
    bool lean = false;              /* MM_ALPHA_LEAN: the next three count */
    bool edges_only = false;        /* MM_ALPHA_EDGES: no triangles or cells */
    size_t n_triangles = 0, n_tets = 0, n_shape_edges = 0;
};

namespace {

typedef std::vector<std::pair<Wpoint, uint32_t>> Points;

/* The spheres handed to CGAL: one per distinct centre, the largest radius
 * (lowest index among equals).  The others are hidden by it, and leaving
 * them out keeps CGAL from choosing between identical points.  Equal
 * centres are found with a hash table of the coordinates' bits (open
 * addressing, twice as many slots as spheres): no sort, no copy. */
Points distinct_spheres(size_t n, const double *p, const double *r)
{
    size_t cap = 16;
    while (cap < 2 * n)
        cap *= 2;
    std::vector<uint32_t> slot(cap, NONE32);
    std::vector<uint8_t> lost(n, 0);
    for (size_t i = 0; i < n; i++) {
        /* + 0.0 makes -0 and 0 (equal centres) hash alike */
        double c[3] = {p[3 * i] + 0.0, p[3 * i + 1] + 0.0, p[3 * i + 2] + 0.0};
        uint64_t h = 1469598103934665603ull, bits[3];
        std::memcpy(bits, c, sizeof bits);
        for (int k = 0; k < 3; k++)
            h = (h ^ bits[k]) * 1099511628211ull;
        size_t at = (size_t)(h ^ (h >> 29)) & (cap - 1);
        for (;; at = (at + 1) & (cap - 1)) {
            uint32_t j = slot[at];
            if (j == NONE32) {
                slot[at] = (uint32_t)i;
                break;
            }
            if (p[3 * j] != c[0] || p[3 * j + 1] != c[1] || p[3 * j + 2] != c[2])
                continue;
            /* the same centre: the larger ball (then the lower index) wins */
            if (r[i] > r[j]) {
                lost[j] = 1;
                slot[at] = (uint32_t)i;
            } else {
                lost[i] = 1;
            }
            break;
        }
    }
    Points pts;
    pts.reserve(n);
    for (size_t i = 0; i < n; i++)
        if (!lost[i])
            pts.push_back(std::make_pair(
                Wpoint(K::Point_3(p[3 * i], p[3 * i + 1], p[3 * i + 2]), r[i] * r[i]),
                (uint32_t)i));
    return pts;
}

template <size_t N>
std::array<size_t, N> sorted_tuple(std::array<size_t, N> t)
{
    std::sort(t.begin(), t.end());
    return t;
}

Idx2 edge_tuple(const Rt::Edge &e)
{
    return sorted_tuple<2>({e.first->vertex(e.second)->info(),
                            e.first->vertex(e.third)->info()});
}

Idx3 facet_tuple(const Rt::Facet &f)
{
    Idx3 t;
    for (int k = 0; k < 3; k++)
        t[k] = f.first->vertex((f.second + 1 + k) & 3)->info();
    return sorted_tuple<3>(t);
}

/* Dimension < 3, after the edges: a vertex is in the shape when one of its
 * edges is, or when it is Gabriel (no neighbour attached to it: its centre
 * is not power-closer to a neighbour than to itself) — a small ball next to
 * a bigger one can be left out this way, as in 3D. */
void set_low_dim_vertex_status(const Rt &as, mm_alpha &a,
                               const std::vector<std::pair<Vh, Vh>> &tri)
{
    const K &gt = as.geom_traits();
    for (auto v = as.finite_vertices_begin(); v != as.finite_vertices_end();
         ++v)
        a.status[v->info()] = MM_ALPHA_VERTEX;
    for (const auto &e : tri)
        for (int s = 0; s < 2; s++) {
            Vh v = s ? e.second : e.first, u = s ? e.first : e.second;
            if (gt.power_side_of_bounded_power_sphere_3_object()(
                    v->point(), u->point()) == CGAL::ON_BOUNDED_SIDE)
                a.status[v->info()] = MM_ALPHA_EXTERIOR;
        }
    for (const Idx2 &e : a.edges)
        a.status[e[0]] = a.status[e[1]] = MM_ALPHA_VERTEX;
}

void count_vertices(mm_alpha &a)
{
    for (size_t i = 0; i < a.status.size(); i++) {
        if (a.status[i] == MM_ALPHA_HIDDEN)
            a.n_hidden++;
        else if (a.status[i] == MM_ALPHA_VERTEX)
            a.vertices.push_back(i);
    }
}

/* An edge of a 2-dimensional triangulation is in the shape when one of its
 * two faces is, or when it is Gabriel (no third vertex of those faces
 * attached to it) and its own orthogonal sphere has radius² <= 0 — what
 * Fixed_alpha_shape_3 does in 3D, restricted to the plane. */
bool planar_edge_in(const Rt &as, const Rt::Edge &e,
                    const std::vector<Ch> &faces_in)
{
    const K &gt = as.geom_traits();
    Ch c = e.first;
    int k = 3 - e.second - e.third;
    Ch nb = c->neighbor(k);
    Vh v1 = c->vertex(e.second), v2 = c->vertex(e.third);
    Vh third[2] = {c->vertex(k), nb->vertex(nb->index(c))};
    Ch face[2] = {c, nb};
    bool gabriel = true;
    for (int s = 0; s < 2; s++) {
        if (as.is_infinite(third[s]))
            continue;
        if (std::binary_search(faces_in.begin(), faces_in.end(), face[s]))
            return true;
        if (gt.power_side_of_bounded_power_sphere_3_object()(
                v1->point(), v2->point(), third[s]->point()) ==
            CGAL::ON_BOUNDED_SIDE)
            gabriel = false;
    }
    return gabriel && gt.compare_weighted_squared_radius_3_object()(
                          v1->point(), v2->point(), 0.0) != CGAL::POSITIVE;
}

/* Dimension 1 or 2: no cells, the shape is classified here. */
void collect_low_dim(const Rt &as, mm_alpha &a)
{
    const K &gt = as.geom_traits();
    std::vector<Ch> faces_in;
    std::vector<std::pair<Vh, Vh>> tri;
    if (as.dimension() == 2) {
        for (auto f = as.finite_facets_begin(); f != as.finite_facets_end();
             ++f) {
            Ch c = f->first;
            if (gt.compare_weighted_squared_radius_3_object()(
                    c->vertex(0)->point(), c->vertex(1)->point(),
                    c->vertex(2)->point(), 0.0) == CGAL::POSITIVE)
                continue;
            faces_in.push_back(c);
            a.triangles.push_back(facet_tuple(*f));
        }
        std::sort(faces_in.begin(), faces_in.end());
    }
    for (auto e = as.finite_edges_begin(); e != as.finite_edges_end(); ++e) {
        a.tri_edges.push_back(edge_tuple(*e));
        tri.push_back(std::make_pair(e->first->vertex(e->second),
                                     e->first->vertex(e->third)));
        bool in;
        if (as.dimension() == 2)
            in = planar_edge_in(as, *e, faces_in);
        else
            in = gt.compare_weighted_squared_radius_3_object()(
                     e->first->vertex(e->second)->point(),
                     e->first->vertex(e->third)->point(), 0.0) != CGAL::POSITIVE;
        if (in)
            a.edges.push_back(edge_tuple(*e));
    }
    set_low_dim_vertex_status(as, a, tri);
}

/* One finite cell while the triangulation lives, in CGAL's order: its
 * vertices in ascending input order (packed in two keys, so that comparing
 * keys compares the tuples), for each the index in CGAL's cell, and its
 * place k in CGAL's order. */
struct Raw_cell {
    uint64_t hi, lo;
    std::array<uint8_t, 4> cgal;
    uint32_t k;
    uint32_t v(int m) const
    {
        return (uint32_t)((m < 2 ? hi : lo) >> (m & 1 ? 0 : 32));
    }
};

bool radius_in(const Rt &rt, const Wpoint &p, const Wpoint &q)
{
    return rt.geom_traits().compare_weighted_squared_radius_3_object()(
               p, q, 0.0) != CGAL::POSITIVE;
}

bool radius_in(const Rt &rt, const Wpoint &p, const Wpoint &q,
               const Wpoint &s)
{
    return rt.geom_traits().compare_weighted_squared_radius_3_object()(
               p, q, s, 0.0) != CGAL::POSITIVE;
}

bool radius_in(const Rt &rt, Ch c)
{
    return rt.geom_traits().compare_weighted_squared_radius_3_object()(
               c->vertex(0)->point(), c->vertex(1)->point(),
               c->vertex(2)->point(), c->vertex(3)->point(), 0.0) !=
           CGAL::POSITIVE;
}

/* Cell c as a Raw_cell with place k. */
Raw_cell raw_cell(Ch c, uint32_t k)
{
    Raw_cell rc;
    std::array<uint8_t, 4> perm = {0, 1, 2, 3};
    std::sort(perm.begin(), perm.end(), [&c](uint8_t i, uint8_t j) {
        return c->vertex(i)->info() < c->vertex(j)->info();
    });
    uint64_t v[4];
    for (int m = 0; m < 4; m++)
        v[m] = c->vertex(perm[m])->info();
    rc.hi = v[0] << 32 | v[1];
    rc.lo = v[2] << 32 | v[3];
    rc.cgal = perm;
    rc.k = k;
    return rc;
}

/* Lexicographic order of the cells' sphere tuples. */
bool raw_less(const Raw_cell &x, const Raw_cell &y)
{
    return x.hi != y.hi ? x.hi < y.hi : x.lo < y.lo;
}

/* The triangulation's finite cells, walked in CGAL's (memory) order: each
 * cell's info() becomes its place k, and the cells in the shape are
 * marked (cin, by k).  The raw cells (sort keys) only when listed. */
std::vector<Raw_cell> raw_cells(Rt &rt, std::vector<Ch> &handle,
                                std::vector<uint8_t> &cin, bool list)
{
    size_t nc = rt.number_of_finite_cells();
    std::vector<Raw_cell> raw(list ? nc : 0);
    handle.resize(nc);
    cin.resize(nc);
    uint32_t k = 0;
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end();
         ++c, ++k) {
        c->info() = k;
        handle[k] = c;
    }
#pragma omp parallel for schedule(static) if (nc >= PARALLEL_CELLS)
    for (size_t i = 0; i < nc; i++) {
        if (list)
            raw[i] = raw_cell(handle[i], (uint32_t)i);
        cin[i] = radius_in(rt, handle[i]);
    }
    return raw;
}

/* The facets of cell k that classify_facets takes (those it sees from the
 * lower side that are in the shape), as a mask by CGAL index. */
uint8_t facets_taken(const Rt &rt, const std::vector<Ch> &handle,
                     const std::vector<uint8_t> &cin, size_t k)
{
    Ch c = handle[k];
    uint8_t take = 0;
    for (int f = 0; f < 4; f++) {
        Ch nb = c->neighbor(f);
        bool inf = rt.is_infinite(nb);
        size_t j = inf ? 0 : nb->info();
        if (!inf && j < k)
            continue;
        bool in = cin[k] || (!inf && cin[j]);
        if (!in)
            in = radius_in(rt, c->vertex((f + 1) & 3)->point(),
                           c->vertex((f + 2) & 3)->point(),
                           c->vertex((f + 3) & 3)->point()) &&
                 rt.is_Gabriel(c, f);
        if (in)
            take |= (uint8_t)(1u << f);
    }
    return take;
}

/* Facets, once each from the lower side: in the shape when a cell beside
 * it is, or when Gabriel with radius² <= 0.  fmask[k] gets the in-shape
 * facets of cell k by CGAL index; the in-shape triangles are listed. */
void classify_facets(const Rt &rt, const std::vector<Ch> &handle,
                     const std::vector<uint8_t> &cin,
                     std::vector<uint8_t> &fmask, mm_alpha &a)
{
    size_t nc = handle.size();
    std::vector<uint8_t> take(nc);
#pragma omp parallel for schedule(dynamic, 1024) if (nc >= PARALLEL_CELLS)
    for (size_t k = 0; k < nc; k++)
        take[k] = facets_taken(rt, handle, cin, k);
    fmask.assign(nc, 0);
    for (size_t k = 0; k < nc; k++) {
        Ch c = handle[k];
        for (int f = 0; f < 4; f++) {
            if (!((take[k] >> f) & 1))
                continue;
            Ch nb = c->neighbor(f);
            fmask[k] |= (uint8_t)(1u << f);
            if (!rt.is_infinite(nb))
                fmask[nb->info()] |= (uint8_t)(1u << nb->index(c));
            if (!a.edges_only)
                a.triangles.push_back(facet_tuple(Rt::Facet(c, f)));
        }
    }
}

/* The cells in lexicographic order with their adjacency and
 * classification, from the raw cells (sorted here). */
void sorted_cells(const Rt &rt, std::vector<Raw_cell> &raw,
                  const std::vector<Ch> &handle,
                  const std::vector<uint8_t> &cin,
                  const std::vector<uint8_t> &fmask, mm_alpha &a)
{
    size_t nc = raw.size();
    std::sort(raw.begin(), raw.end(), raw_less);
    std::vector<uint32_t> place(nc);
    for (size_t i = 0; i < nc; i++)
        place[raw[i].k] = (uint32_t)i;
    a.cells.resize(nc);
    a.neighbors.resize(nc);
    a.cell_in.resize(nc);
    a.facet_in.resize(4 * nc);
    for (size_t i = 0; i < nc; i++) {
        const Raw_cell &rc = raw[i];
        Ch c = handle[rc.k];
        a.cell_in[i] = cin[rc.k];
        if (cin[rc.k])
            a.tets.push_back(Idx4{rc.v(0), rc.v(1), rc.v(2), rc.v(3)});
        for (int m = 0; m < 4; m++) {
            int f = rc.cgal[m];
            Ch nb = c->neighbor(f);
            a.cells[i][m] = rc.v(m);
            a.neighbors[i][m] =
                rt.is_infinite(nb) ? MM_ALPHA_INFINITE : place[nb->info()];
            a.facet_in[4 * i + m] = (fmask[rc.k] >> f) & 1;
        }
    }
}

/* One edge a-b seen from a cell around it: whether one of the cell's two
 * facets on it is in the shape, and where to test it as CGAL's edge. */
struct Edge_seen {
    uint32_t b;
    bool attached;
    Ch c;
    int i, j;
};

/* Scratch for vertex_edges, reused from vertex to vertex: the incident
 * cells, the distinct edges seen, and for each sphere b its place in seen
 * (NONE32 when not seen), so that each edge is merged as it comes instead
 * of sorting every sighting. */
struct Edge_scratch {
    std::vector<Ch> cells;
    std::vector<Edge_seen> seen;
    std::vector<uint32_t> slot;
};

/* Vertex a's edges a-b (b > a) as seen from its incident cells, one entry
 * per b (attached when any cell sees it attached), ascending b. */
void gather_edges(const Rt &rt, Vh va, const std::vector<uint8_t> &fmask,
                  Edge_scratch &w)
{
    uint32_t ia = va->info();
    w.cells.clear();
    w.seen.clear();
    rt.finite_incident_cells(va, std::back_inserter(w.cells));
    for (Ch c : w.cells) {
        int pa = c->index(va);
        uint8_t m = fmask[c->info()];
        for (int pb = 0; pb < 4; pb++) {
            if (pb == pa || c->vertex(pb)->info() < ia)
                continue;
            int o1 = -1, o2 = -1;
            for (int q = 0; q < 4; q++)
                if (q != pa && q != pb)
                    (o1 < 0 ? o1 : o2) = q;
            bool att = ((m >> o1) & 1) || ((m >> o2) & 1);
            uint32_t b = c->vertex(pb)->info();
            if (w.slot[b] != NONE32) {
                w.seen[w.slot[b]].attached |= att;
                continue;
            }
            w.slot[b] = (uint32_t)w.seen.size();
            w.seen.push_back({b, att, c, pa, pb});
        }
    }
    for (const Edge_seen &x : w.seen)
        w.slot[x.b] = NONE32;
    std::sort(w.seen.begin(), w.seen.end(),
              [](const Edge_seen &x, const Edge_seen &y) { return x.b < y.b; });
}

/* The edges a-b (b > a) of vertex a, ascending b, from its incident
 * cells; an edge is in the shape when a facet on it is, or when Gabriel
 * with radius² <= 0. */
void vertex_edges(const Rt &rt, Vh va, const std::vector<uint8_t> &fmask,
                  Edge_scratch &w, mm_alpha &a,
                  std::vector<unsigned char> &touched)
{
    uint32_t ia = va->info();
    gather_edges(rt, va, fmask, w);
    for (const Edge_seen &x : w.seen) {
        Idx2 t = {ia, x.b};
        a.tri_edges.push_back(t);
        bool in = x.attached || (radius_in(rt, x.c->vertex(x.i)->point(),
                                           x.c->vertex(x.j)->point()) &&
                                 rt.is_Gabriel(x.c, x.i, x.j));
        if (in) {
            a.edges.push_back(t);
            touched[ia] = touched[x.b] = 1;
        }
    }
}

/* The pairs of a cell's corners, in the order of the edge masks. */
const int EDGE_PAIR[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

/* Full mode: each cell's edge mask, looked up in the sorted edge list. */
void full_edge_masks(mm_alpha &a)
{
    a.edge_in.assign(a.cells.size(), 0);
    for (size_t c = 0; c < a.cells.size(); c++)
        for (int e = 0; e < 6; e++) {
            Idx2 t = {a.cells[c][EDGE_PAIR[e][0]], a.cells[c][EDGE_PAIR[e][1]]};
            if (std::binary_search(a.edges.begin(), a.edges.end(), t))
                a.edge_in[c] |= (unsigned char)(1u << e);
        }
}

/* Dimension 3: cells and facets classified in CGAL's order, then the
 * sorted cells, then each vertex's edges, then the vertices. */
void collect_3d(Rt &rt, mm_alpha &a)
{
    std::vector<Ch> handle;
    std::vector<uint8_t> cin, fmask;
    {
        std::vector<Raw_cell> raw = raw_cells(rt, handle, cin, !a.edges_only);
        if (!a.edges_only) {
            a.triangles.reserve(2 * raw.size());
            a.tets.reserve(raw.size());
        }
        classify_facets(rt, handle, cin, fmask, a);
        if (!a.edges_only)
            sorted_cells(rt, raw, handle, cin, fmask, a);
    }
    std::vector<Ch>().swap(handle);
    std::sort(a.triangles.begin(), a.triangles.end());
    size_t n = a.status.size();
    std::vector<Vh> vh(n);
    for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end();
         ++v)
        vh[v->info()] = v;
    std::vector<unsigned char> touched(n, 0);
    Edge_scratch w;
    w.slot.assign(n, NONE32);
    /* Euler: V - E + F - C = 1 with F about 2C, so E is about V + C. */
    size_t nc = rt.number_of_finite_cells();
    a.tri_edges.reserve(rt.number_of_vertices() + nc);
    a.edges.reserve(rt.number_of_vertices() + nc);
    for (size_t i = 0; i < n; i++)
        if (vh[i] != Vh())
            vertex_edges(rt, vh[i], fmask, w, a, touched);
    for (size_t i = 0; i < n; i++)
        if (vh[i] != Vh())
            a.status[i] = touched[i] || rt.is_Gabriel(vh[i])
                              ? MM_ALPHA_VERTEX
                              : MM_ALPHA_EXTERIOR;
    if (!a.edges_only)
        full_edge_masks(a);
}

/* Lean mode (MM_ALPHA_LEAN), dimension 3.  A cell of the shape is covered
 * by its balls and all its faces are in the shape, so beyond one test per
 * cell only the cells NOT in the shape ("open" cells, a quarter of them at
 * probe 1.4) need looking at: their facets and edges are the only simplices
 * whose status is not implied.  The shape's counts come from those and
 * from Euler's relation for the whole triangulation (a 3-ball: V − E + F −
 * C = 1, with 2F = 4C + the hull facets), so no edge list is built. */
const uint32_t KCELL = UINT32_MAX - 1, INFCELL = UINT32_MAX;

/* Local edge number of corners i and j (CGAL indices), as in EDGE_PAIR. */
const int EDGE_OF[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5},
                           {2, 4, 5, -1}};

struct Lean {
    std::vector<Ch> open;             /* finite cells not in the shape */
    std::vector<uint8_t> fmask;       /* per open cell, by CGAL facet index:
                                         the facet is in the shape */
    std::vector<uint8_t> emask, edone; /* per open cell, by EDGE_OF: the edge
                                          is in the shape / is decided */
    std::vector<uint32_t> cuf;        /* the complement: open cells and,
                                         last, the infinite side */
    std::vector<uint32_t> vuf;        /* the shape's components, by sphere */
    std::vector<uint8_t> touched;     /* sphere is on a simplex of the shape */
    size_t tets = 0, border = 0, extra_facets = 0, open_edges = 0;
};

uint32_t uf_root(std::vector<uint32_t> &p, uint32_t x)
{
    return mm_uf_find32(p.data(), x);
}

/* Joins two open cells (or one and the infinite side). */
void join_cells(Lean &L, uint32_t x, uint32_t y)
{
    mm_uf_union32(L.cuf.data(), x, y);
}

/* Joins two spheres of the shape; an edge that merges two components goes
 * into the spanning forest. */
void join_spheres(Lean &L, mm_alpha &a, uint32_t x, uint32_t y)
{
    L.touched[x] = L.touched[y] = 1;
    if (!mm_uf_union32(L.vuf.data(), x, y))
        return;
    a.edges.push_back(sorted_tuple<2>({x, y}));
}

/* Joins the four corners of a cell of the shape (finding the first
 * corner's root once: this runs for three quarters of all cells). */
void join_corners(Lean &L, mm_alpha &a, Ch c)
{
    uint32_t v0 = c->vertex(0)->info(), r0 = uf_root(L.vuf, v0);
    L.touched[v0] = 1;
    for (int m = 1; m < 4; m++) {
        uint32_t vm = c->vertex(m)->info(), rm = uf_root(L.vuf, vm);
        L.touched[vm] = 1;
        if (rm == r0)
            continue;
        a.edges.push_back(sorted_tuple<2>({v0, vm}));
        if (rm < r0)
            std::swap(rm, r0);
        L.vuf[rm] = r0;
    }
}

/* Every cell once: the infinite ones marked, the shape's counted and their
 * corners joined, the others listed as open. */
void lean_cells(Rt &rt, Lean &L, mm_alpha &a)
{
    L.open.reserve(rt.number_of_finite_cells() / 2);
    std::vector<Ch> all;
    all.reserve(rt.number_of_cells());
    for (auto c = rt.all_cells_begin(); c != rt.all_cells_end(); ++c)
        all.push_back(c);
    std::vector<uint8_t> in(all.size());
#pragma omp parallel for schedule(static) if (all.size() >= PARALLEL_CELLS)
    for (size_t i = 0; i < all.size(); i++)
        in[i] = !rt.is_infinite(all[i]) && radius_in(rt, all[i]);
    for (size_t i = 0; i < all.size(); i++) {
        Ch c = all[i];
        if (rt.is_infinite(c)) {
            c->info() = INFCELL;
        } else if (!in[i]) {
            c->info() = (uint32_t)L.open.size();
            L.open.push_back(c);
        } else {
            c->info() = KCELL;
            L.tets++;
            join_corners(L, a, c);
        }
    }
    size_t n = L.open.size();
    L.fmask.assign(n, 0);
    L.emask.assign(n, 0);
    L.edone.assign(n, 0);
    L.cuf.resize(n + 1);
    for (size_t i = 0; i <= n; i++)
        L.cuf[i] = (uint32_t)i;
}

bool facet_in(const Rt &rt, Ch c, int f)
{
    return radius_in(rt, c->vertex((f + 1) & 3)->point(),
                     c->vertex((f + 2) & 3)->point(),
                     c->vertex((f + 3) & 3)->point()) &&
           rt.is_Gabriel(c, f);
}

/* The facets of open cell k that lean_facets tests (towards an open cell
 * above k or the infinite side) and finds in the shape, by CGAL index. */
uint8_t lean_facets_in(const Rt &rt, Ch c, uint32_t k)
{
    uint8_t in = 0;
    for (int f = 0; f < 4; f++) {
        uint32_t j = c->neighbor(f)->info();
        if (j != KCELL && (j == INFCELL || j > k) && facet_in(rt, c, f))
            in |= (uint8_t)(1u << f);
    }
    return in;
}

/* The open cells' facets: beside a cell of the shape they are in it;
 * between two open cells (or an open cell and the infinite side) they are
 * tested, and glue the complement when out. */
void lean_facets(const Rt &rt, Lean &L, mm_alpha &a)
{
    uint32_t outside = (uint32_t)L.open.size();
    std::vector<uint8_t> in(outside);
#pragma omp parallel for schedule(dynamic, 1024) if (outside >= PARALLEL_CELLS)
    for (uint32_t k = 0; k < outside; k++)
        in[k] = lean_facets_in(rt, L.open[k], k);
    for (uint32_t k = 0; k < outside; k++) {
        Ch c = L.open[k];
        for (int f = 0; f < 4; f++) {
            Ch nb = c->neighbor(f);
            uint32_t j = nb->info();
            if (j == KCELL) {
                L.fmask[k] |= (uint8_t)(1u << f);
                L.border++;
                continue;
            }
            if (j != INFCELL && j < k)
                continue;
            if (!((in[k] >> f) & 1)) {
                join_cells(L, k, j == INFCELL ? outside : j);
                continue;
            }
            L.fmask[k] |= (uint8_t)(1u << f);
            if (j != INFCELL)
                L.fmask[j] |= (uint8_t)(1u << nb->index(c));
            L.extra_facets++;
            uint32_t v0 = c->vertex((f + 1) & 3)->info();
            join_spheres(L, a, v0, c->vertex((f + 2) & 3)->info());
            join_spheres(L, a, v0, c->vertex((f + 3) & 3)->info());
        }
    }
    std::vector<Ch> inf;
    rt.incident_cells(rt.infinite_vertex(), std::back_inserter(inf));
    for (Ch c : inf)
        if (c->neighbor(c->index(rt.infinite_vertex()))->info() == KCELL)
            L.border++;
}

/* Whether open cell m's two facets on its edge i-j are both out. */
bool facets_out(const Lean &L, uint32_t m, int i, int j)
{
    for (int q = 0; q < 4; q++)
        if (q != i && q != j && (L.fmask[m] >> q & 1))
            return false;
    return true;
}

/* Scratch of lean_edge: the open cells around an edge with the edge's
 * number in each, and the vertices seen around it. */
struct Around {
    std::vector<std::pair<uint32_t, int>> cells;
    std::vector<Vh> ring;
};

/* Whether no vertex of the ring lies inside the smallest orthogonal sphere
 * of edge p-q (is_Gabriel, without a second walk around the edge). */
bool ring_gabriel(const Rt &rt, const Wpoint &p, const Wpoint &q,
                  const std::vector<Vh> &ring)
{
    auto inside = rt.geom_traits().power_side_of_bounded_power_sphere_3_object();
    for (Vh w : ring)
        if (inside(p, q, w->point()) == CGAL::ON_BOUNDED_SIDE)
            return false;
    return true;
}

/* Edge i-j of open cell k: in the shape when a cell or facet around it is,
 * or when Gabriel with radius² <= 0.  Decided once, in one walk around the
 * edge, for all the open cells around it. */
void lean_edge(const Rt &rt, Lean &L, mm_alpha &a, uint32_t k, int i, int j,
               Around &w)
{
    Ch c = L.open[k], cur = c;
    Vh vi = c->vertex(i), vj = c->vertex(j);
    bool in = false;
    int ii = i, jj = j;
    w.cells.clear();
    w.ring.clear();
    /* around the edge by hand: each step's indices serve twice, and the
     * corner opposite the facet ahead is each ring vertex once */
    do {
        uint32_t m = cur->info();
        int ahead = Rt::next_around_edge(ii, jj);
        if (m == KCELL) {
            in = true;
        } else if (m != INFCELL) {
            in = in || !facets_out(L, m, ii, jj);
            w.cells.push_back(std::make_pair(m, EDGE_OF[ii][jj]));
        }
        if (!in && !rt.is_infinite(cur->vertex(ahead)))
            w.ring.push_back(cur->vertex(ahead));
        cur = cur->neighbor(ahead);
        ii = cur->index(vi);
        jj = cur->index(vj);
    } while (cur != c);
    if (!in && radius_in(rt, vi->point(), vj->point()) &&
        ring_gabriel(rt, vi->point(), vj->point(), w.ring)) {
        in = true;
        join_spheres(L, a, vi->info(), vj->info());
    }
    if (!in)
        L.open_edges++;
    for (const auto &x : w.cells) {
        L.edone[x.first] |= (uint8_t)(1u << x.second);
        if (in)
            L.emask[x.first] |= (uint8_t)(1u << x.second);
    }
}

void lean_edges(const Rt &rt, Lean &L, mm_alpha &a)
{
    Around around;
    for (uint32_t k = 0; k < (uint32_t)L.open.size(); k++)
        for (int e = 0; e < 6; e++) {
            int i = EDGE_PAIR[e][0], j = EDGE_PAIR[e][1];
            if (L.edone[k] >> e & 1)
                continue;
            if (!facets_out(L, k, i, j)) {
                L.edone[k] |= (uint8_t)(1u << e);
                L.emask[k] |= (uint8_t)(1u << e);
                continue;
            }
            lean_edge(rt, L, a, k, i, j, around);
        }
}

/* The open cells the complement does not join to the infinite side, in
 * lexicographic order of their spheres, with adjacency and masks. */
void lean_void_cells(Lean &L, mm_alpha &a)
{
    uint32_t n = (uint32_t)L.open.size(), out = uf_root(L.cuf, n);
    std::vector<Raw_cell> raw;
    for (uint32_t k = 0; k < n; k++) {
        if (uf_root(L.cuf, k) == out)
            continue;
        raw.push_back(raw_cell(L.open[k], k));
    }
    std::sort(raw.begin(), raw.end(), raw_less);
    std::vector<uint32_t> place(n, NONE32);
    for (size_t i = 0; i < raw.size(); i++)
        place[raw[i].k] = (uint32_t)i;
    size_t nc = raw.size();
    a.cells.resize(nc);
    a.neighbors.resize(nc);
    a.cell_in.assign(nc, 0);
    a.facet_in.resize(4 * nc);
    a.edge_in.assign(nc, 0);
    for (size_t i = 0; i < nc; i++) {
        const Raw_cell &rc = raw[i];
        Ch c = L.open[rc.k];
        for (int m = 0; m < 4; m++) {
            int f = rc.cgal[m];
            uint32_t j = c->neighbor(f)->info();
            a.cells[i][m] = rc.v(m);
            a.neighbors[i][m] = j == INFCELL ? MM_ALPHA_INFINITE
                                : j == KCELL || place[j] == NONE32
                                    ? MM_ALPHA_UNLISTED
                                    : place[j];
            a.facet_in[4 * i + m] = (L.fmask[rc.k] >> f) & 1;
        }
        for (int e = 0; e < 6; e++) {
            int ce = EDGE_OF[rc.cgal[EDGE_PAIR[e][0]]][rc.cgal[EDGE_PAIR[e][1]]];
            if (L.emask[rc.k] >> ce & 1)
                a.edge_in[i] |= (unsigned char)(1u << e);
        }
    }
}

void collect_3d_lean(Rt &rt, mm_alpha &a)
{
    size_t n = a.status.size();
    Lean L;
    L.vuf.resize(n);
    for (size_t i = 0; i < n; i++)
        L.vuf[i] = (uint32_t)i;
    L.touched.assign(n, 0);
    lean_cells(rt, L, a);
    lean_facets(rt, L, a);
    lean_edges(rt, L, a);
    for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end();
         ++v)
        a.status[v->info()] = L.touched[v->info()] || rt.is_Gabriel(v)
                                  ? MM_ALPHA_VERTEX
                                  : MM_ALPHA_EXTERIOR;
    size_t cells = rt.number_of_finite_cells();
    size_t hull = rt.number_of_cells() - cells;
    size_t all_edges = rt.number_of_vertices() + (4 * cells + hull) / 2 -
                       cells - 1;
    a.n_tets = L.tets;
    a.n_triangles = 2 * L.tets + L.border / 2 + L.extra_facets;
    a.n_shape_edges = all_edges - L.open_edges;
    lean_void_cells(L, a);
}

/* Inserts the distinct spheres into rt (in parallel when rt has a lock
 * data structure) and extracts the arrays. */
void build_in(Rt &rt, mm_alpha &a, Points &pts)
{
    rt.insert(pts.begin(), pts.end());
    Points().swap(pts);
    a.dim = rt.dimension();
    if (a.dim != 3)
        a.lean = false; /* the lists are short: always complete */
    if (a.dim == 3 && a.lean) {
        collect_3d_lean(rt, a);
    } else if (a.dim == 3) {
        collect_3d(rt, a);
        a.n_shape_edges = a.edges.size();
    } else {
        collect_low_dim(rt, a);
        std::sort(a.edges.begin(), a.edges.end());
        std::sort(a.tri_edges.begin(), a.tri_edges.end());
        std::sort(a.triangles.begin(), a.triangles.end());
        a.n_shape_edges = a.edges.size();
    }
    count_vertices(a);
}

} // namespace

#ifdef MM_ALPHA_PARALLEL_TU
/* The parallel build (declared in the serial copy of this file): CGAL's
 * concurrent insertion in an arena of `threads` TBB workers, locking a grid
 * over the bounding box of the spheres; the extraction after it is serial. */
void mm_alpha_build_parallel(mm_alpha &a, int threads)
{
    Points pts = distinct_spheres(a.n, a.xyz, a.r);
    CGAL::Bbox_3 box;
    for (const auto &p : pts)
        box += p.first.point().bbox();
    Rt::Lock_data_structure lock(box, 50);
    Rt rt(K(), &lock);
    tbb::task_arena arena(threads);
    arena.execute([&]() { build_in(rt, a, pts); });
}
#else
void mm_alpha_build_parallel(mm_alpha &a, int threads);

namespace {

/* The spheres from which the triangulation is built in parallel: off
 * unless MM_ALPHA_PARALLEL_MIN is set (e.g. 100000).  On the shared 2-core
 * machine the concurrent insertion costs more CPU than it saves in wall
 * time (tests/bench/parallel.sh: 1M spheres, 101 s on 2 threads against
 * 41 s serial at load 8), so today's serial path stays the default. */
size_t parallel_min()
{
    const char *s = std::getenv("MM_ALPHA_PARALLEL_MIN");
    if (s && *s) {
        char *end;
        unsigned long long v = std::strtoull(s, &end, 10);
        if (*end == '\0')
            return (size_t)v;
    }
    return SIZE_MAX;
}

/* Threads for the insertion: OpenMP's count (OMP_NUM_THREADS, what the
 * CLI's check_threads settled), one inside a parallel region (frames are
 * then already spread over the cores) or below the size threshold. */
int build_threads(size_t n)
{
    if (n < parallel_min() || omp_in_parallel())
        return 1;
    return omp_get_max_threads();
}

void build(mm_alpha &a)
{
    int threads = build_threads(a.n);
    if (threads > 1) {
        mm_alpha_build_parallel(a, threads);
        return;
    }
    Rt rt;
    Points pts = distinct_spheres(a.n, a.xyz, a.r);
    /* CGAL's small-hole insertion keeps a thread-local map that a
     * bad_alloc from a cell allocation leaves dirty: the next
     * triangulation in the thread then fails a CGAL assertion or links
     * wrong neighbours.  Reserving the cells (a 3-D regular
     * triangulation of atoms has about 6.5 per point) moves the
     * allocations, and so an out-of-memory failure, before it. */
    rt.tds().cells().reserve(8 * pts.size() + 64);
    rt.tds().vertices().reserve(pts.size() + 1);
    build_in(rt, a, pts);
}

int check_input(size_t n, const double *xyz, const double *r, mm_err *err)
{
    if (n >= NONE32)
        return mm_err_set(err, MM_EINVAL, "alpha shape: %zu spheres is more "
                          "than this build handles", n);
    if (n > 0 && (!xyz || !r))
        return mm_err_set(err, MM_EINVAL, "alpha shape: %zu spheres but no "
                                          "coordinates or radii", n);
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            if (!std::isfinite(xyz[3 * i + k] * xyz[3 * i + k]))
                return mm_err_set(err, MM_EINVAL, "alpha shape: sphere %zu: "
                                  "coordinate %d is not finite or too large "
                                  "to square", i, k);
        /* The weight is r²: a finite radius whose square is not would
         * reach GMP as infinity (SIGFPE). */
        if (!std::isfinite(r[i] * r[i]) || r[i] < 0)
            return mm_err_set(err, MM_EINVAL, "alpha shape: sphere %zu: "
                              "radius %g is negative or its square is not "
                              "finite", i, r[i]);
    }
    return MM_OK;
}

template <size_t N>
const size_t *flat(const std::vector<std::array<size_t, N>> &v)
{
    return v.empty() ? nullptr : v[0].data();
}

} // namespace

extern "C" int mm_alpha_create(size_t n, const double *xyz, const double *r,
                               mm_alpha **out, mm_err *err)
{
    return mm_alpha_create_flags(n, xyz, r, 0, out, err);
}

extern "C" int mm_alpha_create_flags(size_t n, const double *xyz,
                                     const double *r, unsigned flags,
                                     mm_alpha **out, mm_err *err)
{
    int rc = check_input(n, xyz, r, err);
    if (rc != MM_OK)
        return rc;
    char what[64];
    snprintf(what, sizeof what, "alpha shape of %zu spheres", n);
    return mm_core::guarded(err, what, [&]() -> int {
        std::unique_ptr<mm_alpha> a(new mm_alpha);
        a->lean = (flags & MM_ALPHA_LEAN) != 0;
        a->edges_only = !a->lean && (flags & MM_ALPHA_EDGES) != 0;
        a->xyz = xyz;
        a->r = r;
        a->n = n;
        a->status.assign(n, MM_ALPHA_HIDDEN);
        build(*a);
        *out = a.release();
        return MM_OK;
    });
}

/* The CPU time of this process, in seconds. */
static double cpu_seconds()
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

extern "C" int mm_alpha_bench_triangulate(size_t n, const double *xyz,
                                          const double *r, double *seconds,
                                          mm_err *err)
{
    int rc = check_input(n, xyz, r, err);
    if (rc != MM_OK)
        return rc;
    char what[64];
    snprintf(what, sizeof what, "triangulation of %zu spheres", n);
    return mm_core::guarded(err, what, [&]() -> int {
        /* what any CGAL user writes: the weighted points, then insertion */
        double t0 = cpu_seconds();
        {
            Points pts;
            pts.reserve(n);
            for (size_t i = 0; i < n; i++)
                pts.push_back(std::make_pair(
                    Wpoint(K::Point_3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]),
                           r[i] * r[i]),
                    (uint32_t)i));
            Rt rt;
            rt.insert(pts.begin(), pts.end());
        }
        *seconds = cpu_seconds() - t0;
        return MM_OK;
    });
}

extern "C" void mm_alpha_get_view(const mm_alpha *a, mm_alpha_view *v)
{
    v->n_spheres = a->n;
    v->xyz = a->n ? a->xyz : nullptr;
    v->r = a->n ? a->r : nullptr;
    v->dim = a->dim;
    v->status = a->status.empty() ? nullptr : a->status.data();
    v->n_hidden = a->n_hidden;
    v->n_vertices = a->vertices.size();
    v->vertices = a->vertices.empty() ? nullptr : a->vertices.data();
    v->n_edges = a->edges.size();
    v->edges = flat(a->edges);
    v->n_shape_edges = a->n_shape_edges;
    v->n_triangles = a->lean ? a->n_triangles : a->triangles.size();
    v->triangles = flat(a->triangles);
    v->n_tetrahedra = a->lean ? a->n_tets : a->tets.size();
    v->tetrahedra = flat(a->tets);
    v->n_tri_edges = a->tri_edges.size();
    v->tri_edges = flat(a->tri_edges);
    v->n_cells = a->cells.size();
    v->cells = flat(a->cells);
    v->cell_neighbors = flat(a->neighbors);
    v->cell_in_shape = a->cell_in.empty() ? nullptr : a->cell_in.data();
    v->facet_in_shape = a->facet_in.empty() ? nullptr : a->facet_in.data();
    v->cell_edge_in = a->edge_in.empty() ? nullptr : a->edge_in.data();
}

extern "C" void mm_alpha_free(mm_alpha *a)
{
    delete a;
}
#endif /* MM_ALPHA_PARALLEL_TU */
