/* core/ballvol.h — exact volumes and areas of intersections of two and three
 * balls, and the part of a tetrahedron of the regular triangulation that the
 * union of balls leaves empty, by the inclusion–exclusion formula over the
 * zero alpha-shape (Edelsbrunner 1995, "The union of balls and its dual
 * shape"; Liang, Edelsbrunner et al. 1998 for its restriction to voids).
 *
 * The union's volume is exactly Σ over the shape's simplices σ of
 * (−1)^dim σ · vol(∩ of σ's balls), and the same holds for its surface
 * area.  Split each term among the tetrahedra around σ in proportion to the
 * angle σ's star takes in each — the solid angle at a vertex, the dihedral
 * angle at an edge, one half on either side of a triangle — and the pieces
 * are exact pieces of the term, because a ball is symmetric about its
 * centre, the lens of two balls about their axis and the intersection of
 * three balls about the plane of their centres.  Summed over the cells of
 * one void they give the void's share of the union; the void's empty volume
 * is its cells' volume less that share.
 *
 * Everything here is plain geometry on caller-owned arrays; nothing is
 * allocated.
 */
#ifndef MM_CORE_BALLVOL_H
#define MM_CORE_BALLVOL_H

#ifdef __cplusplus
extern "C" {
#endif

/* Volume of B1 ∩ B2 (radii r1, r2, centres d apart), and the areas of the
 * sphere S1 inside B2 (*a1) and of S2 inside B1 (*a2); either pointer may
 * be NULL. */
double mm_ballvol_lens(double r1, double r2, double d, double *a1,
                       double *a2);

/* Volume of B0 ∩ B1 ∩ B2 (centres c, 9 doubles; radii r), and in a[s] the
 * area of sphere s inside the two other balls (a may be NULL).  Exact in
 * every configuration: two common points of the three spheres (the
 * generic case, by the divergence theorem over the three spherical patches,
 * each bounded by two circular arcs), one ball inside another, a lens of
 * two inside the third, or empty. */
double mm_ballvol_triple(const double *c, const double *r, double *a);

/* The solid angle (steradians) at corner p0 of the tetrahedron p0 p1 p2 p3
 * (Van Oosterom & Strackee), and the dihedral angle (radians) of a
 * tetrahedron at its edge p-q, whose other corners are s and t. */
double mm_ballvol_solid_angle(const double *p0, const double *p1,
                              const double *p2, const double *p3);
double mm_ballvol_dihedral(const double *p, const double *q, const double *s,
                           const double *t);

/* One tetrahedron of the regular triangulation not in the shape: its
 * corners p (12 doubles) and radii r; in_v bit m set when vertex m is in
 * the shape, in_e bit e when edge e is — edges in the order 01 02 03 12 13
 * 23 — and in_f bit m when the triangle opposite vertex m is.  Sets *empty
 * to the tetrahedron's share of the void's empty volume and *area to its
 * share of the void's surface (either may be negative for one cell; the sum
 * over a void's cells is the void's). */
void mm_ballvol_cell(const double *p, const double *r, unsigned in_v,
                     unsigned in_e, unsigned in_f, double *empty,
                     double *area);

#ifdef __cplusplus
}
#endif

#endif
