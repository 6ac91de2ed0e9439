/* tests/topology_shapes.h — analytic sphere sets shared by test_topology.c
 * and test_voids.c (header-only, static).  Each builder writes n spheres
 * into caller arrays xyz (3n) and r (n) and returns n. */
#ifndef MM_TESTS_TOPOLOGY_SHAPES_H
#define MM_TESTS_TOPOLOGY_SHAPES_H

#include <math.h>
#include <stddef.h>

#define SHAPES_PI 3.14159265358979323846

/* n points spread evenly over the sphere of radius rad centred at c
 * (Fibonacci lattice), written at xyz. */
static inline void shapes_fibonacci(size_t n, double rad, const double *c,
                                    double *xyz)
{
    double golden = SHAPES_PI * (3.0 - sqrt(5.0));
    for (size_t i = 0; i < n; i++) {
        double z = 1.0 - (2.0 * (double)i + 1.0) / (double)n;
        double rho = sqrt(1.0 - z * z), phi = golden * (double)i;
        xyz[3 * i] = c[0] + rad * rho * cos(phi);
        xyz[3 * i + 1] = c[1] + rad * rho * sin(phi);
        xyz[3 * i + 2] = c[2] + rad * z;
    }
}

/* The largest distance from a point of the sphere (c, rad) to the nearest
 * of the n centres, estimated on a fine Fibonacci sample: balls of a
 * larger radius at those centres cover that sphere. */
static inline double shapes_cover_radius(size_t n, const double *xyz,
                                         double rad, const double *c)
{
    enum { SAMPLES = 20000 };
    static double s[3 * SAMPLES];
    double worst = 0;
    shapes_fibonacci(SAMPLES, rad, c, s);
    for (size_t k = 0; k < SAMPLES; k++) {
        double best = HUGE_VAL;
        for (size_t i = 0; i < n; i++) {
            double dx = s[3 * k] - xyz[3 * i], dy = s[3 * k + 1] - xyz[3 * i + 1];
            double dz = s[3 * k + 2] - xyz[3 * i + 2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (d < best)
                best = d;
        }
        if (best > worst)
            worst = best;
    }
    return worst;
}

/* A closed hollow shell: n balls of one radius centred on the sphere
 * (c, rad), the radius 1.3 times what just covers that sphere.  Returns the
 * ball radius. */
static inline double shapes_shell(size_t n, double rad, const double *c,
                                  double *xyz, double *r)
{
    shapes_fibonacci(n, rad, c, xyz);
    double br = 1.3 * shapes_cover_radius(n, xyz, rad, c);
    for (size_t i = 0; i < n; i++)
        r[i] = br;
    return br;
}

/* n balls of radius br on a circle of radius rad in the plane z = c[2]
 * (a ring), lifted by +-lift in z alternately (0 keeps it planar). */
static inline void shapes_ring(size_t n, double rad, double br, double lift,
                               const double *c, double *xyz, double *r)
{
    for (size_t i = 0; i < n; i++) {
        double a = 2 * SHAPES_PI * (double)i / (double)n;
        xyz[3 * i] = c[0] + rad * cos(a);
        xyz[3 * i + 1] = c[1] + rad * sin(a);
        xyz[3 * i + 2] = c[2] + ((i % 2) ? lift : -lift);
        r[i] = br;
    }
}

/* A solid blob: the points of a cubic lattice of spacing h inside the
 * sphere (c, rad), balls of radius 0.9 h (neighbours overlap, and the
 * lattice's cube centres, at 0.87 h, are covered).  jitter (at most 0.01)
 * moves the points irregularly by that fraction of h; 0 keeps the exact,
 * highly degenerate lattice.  Returns n (at most max). */
static inline size_t shapes_blob(double rad, double h, double jitter,
                                 const double *c, size_t max, double *xyz,
                                 double *r)
{
    size_t n = 0;
    int m = (int)(rad / h) + 1;
    for (int i = -m; i <= m; i++)
        for (int j = -m; j <= m; j++)
            for (int k = -m; k <= m; k++) {
                double x = i * h + jitter * h * sin(3.1 * i + 1.7 * j + 0.3 * k);
                double y = j * h + jitter * h * sin(1.3 * i + 2.9 * k + 0.7);
                double z = k * h + jitter * h * cos(2.3 * j + 0.9 * k + 1.1 * i);
                if (x * x + y * y + z * z > rad * rad || n == max)
                    continue;
                xyz[3 * n] = c[0] + x;
                xyz[3 * n + 1] = c[1] + y;
                xyz[3 * n + 2] = c[2] + z;
                r[n++] = 0.9 * h;
            }
    return n;
}

/* Squared distance of two points. */
static inline double shapes_dist2(const double *a, const double *b)
{
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (a[k] - b[k]) * (a[k] - b[k]);
    return d;
}

/* Orientation determinant of four points (six times the signed volume). */
static inline double shapes_orient(const double *a, const double *b,
                                   const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) -
           u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

#endif
