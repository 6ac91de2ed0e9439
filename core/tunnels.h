/* core/tunnels.h — the tunnels a probe passes through a union of spheres:
 * one entity per independent β1 class of the probe-centre free space, with
 * its bottleneck, openings, centreline length and lining spheres.
 *
 * At probe p the spheres are inflated to r + p; the free space (where a
 * probe centre can be) is the complement of that union, and by Alexander
 * duality its β1 equals the union's β1 (mm_topology).  The free space is
 * read off the regular triangulation of the inflated spheres (core/alpha.h):
 * its graph has a node per cell not in the shape plus one node for the
 * outside, and an edge per facet not in the shape (the power-diagram edge
 * dual to the facet, all of it free); the rings of cells around the
 * triangulation edges not in the shape are the loops that bound.  Each
 * facet's width is the largest probe that passes along its power edge:
 * min over its spheres and the two apexes of (distance from the centre to
 * the edge segment or ray − r).  Tunnels are the widest basis of H1 of that
 * complex (greedy: a loop is kept when it is independent of every wider
 * one), so a tunnel's bottleneck is the largest probe that passes along any
 * loop of its class; see HACKING.md "Tunnels".  For equal radii the power
 * diagram is the Voronoi diagram and the bottleneck is exact; for unequal
 * radii it is exact along the power diagram's edges.
 *
 * Ownership: an mm_tunnels and every array it points to are owned by it
 * and released by mm_tunnels_free.  Sphere indices refer to the caller's
 * input arrays, which are not kept.
 */
#ifndef MM_CORE_TUNNELS_H
#define MM_CORE_TUNNELS_H

#include <stddef.h>

#include "core/alpha.h"
#include "core/api.h"
#include "core/err.h"
#include "core/spheres.h"
#include "core/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_tunnels_opts {
    double probe;      /* Å added to every radius (default 1.4, water) */
    double ring_tol;   /* Å: a sphere is in a bottleneck's ring when its
                          surface is within bottleneck + ring_tol of the
                          bottleneck centre (default 1.0) */
    double shell_radius; /* Å: the bulk solvent is the free space a probe
                          this wide (or wider than the tunnel's bottleneck,
                          if more) reaches from outside the convex hull; a
                          tunnel's openings are where it leaves the bulk
                          (default 3.0, CAVER's shell radius) */
} mm_tunnels_opts;

typedef struct mm_tunnel {
    double bottleneck;        /* Å: radius of the largest probe that passes */
    double bottleneck_xyz[3]; /* where that probe is tightest */
    double length;            /* Å: centreline length, opening to opening
                                 (the whole loop when it has no opening) */
    int n_openings;           /* 2, or 0 for a loop in a closed cavity */
    double opening_xyz[2][3]; /* the tightest points of the two facets by
                                 which the channel leaves the bulk */
    double opening_radius[2]; /* the widths of those facets */
    size_t n_path;            /* centreline points, opening to opening */
    double *path_xyz;         /* 3 * n_path */
    double *path_radius;      /* n_path: clearance (largest probe) there */
    size_t n_lining;          /* spheres of the cells the channel crosses */
    size_t *lining;           /* n_lining sphere indices, ascending */
    size_t n_ring;            /* spheres touching the bottleneck probe */
    size_t *ring;             /* n_ring sphere indices, ascending */
} mm_tunnel;

typedef struct mm_tunnels {
    double probe;
    long beta1;               /* β1 of the inflated union (mm_topology) */
    size_t n;                 /* tunnels identified (= beta1 unless the
                                 centres span less than 3 dimensions) */
    mm_tunnel *t;             /* n, widest bottleneck first, then shortest */
} mm_tunnels;

/* Fills *o with the defaults above. */
MM_API void mm_tunnels_opts_default(mm_tunnels_opts *o);

/* Finds the tunnels of the n spheres (xyz: 3n, r: n atom radii >= 0, both
 * finite) at o->probe (NULL: defaults).  *out is the caller's, set only on
 * success.  Errors: MM_EINVAL, MM_ENOMEM, MM_EINTERNAL. */
MM_API int mm_tunnels_find(size_t n, const double *xyz, const double *r,
                           const mm_tunnels_opts *o, mm_tunnels **out, mm_err *err);

/* mm_tunnels_find on spheres whose radii already include o->probe (what the
 * atom policy gives with --probe, core/select.h), e.g. for a command that
 * also reports voids on the same spheres; radii below the probe count as 0.
 * Same ownership and errors. */
MM_API int mm_tunnels_find_inflated(const mm_spheres *s, const mm_tunnels_opts *o,
                                    mm_tunnels **out, mm_err *err);

/* mm_tunnels_find_inflated on the triangulation a caller already has: a
 * is the full-mode (not MM_ALPHA_LEAN) mm_alpha of exactly s's arrays
 * (mm_alpha_create(s->n, s->xyz, s->r, ...)) and topo its mm_topology, as
 * a command that also reports voids and persistence on s builds them; both
 * are only read.  The result is mm_tunnels_find_inflated's bit for bit:
 * when some radius does not come back exactly from (r − probe) + probe,
 * the triangulation mm_tunnels_find would build is not a's and is built
 * here.  Same ownership; errors as mm_tunnels_find, and MM_EINVAL when a
 * is lean or not built on s's arrays. */
MM_API int mm_tunnels_find_alpha(const mm_spheres *s, const mm_alpha *a,
                                 const mm_topology *topo, const mm_tunnels_opts *o,
                                 mm_tunnels **out, mm_err *err);

/* Releases t and its arrays; accepts NULL. */
MM_API void mm_tunnels_free(mm_tunnels *t);

#ifdef __cplusplus
}
#endif

#endif
