/* tests/tools/topo_time.c — times the topology engine on an xyzr file.
 *
 *   topo_time FILE
 * prints, best of 5 runs in this process (CPU seconds),
 *   triangulation T adapter A betti B voids C full F
 * (CGAL's bare regular triangulation, mm_alpha_bench_triangulate; the
 * CGAL adapter in the lean mode topology, voids and track use,
 * mm_alpha_create_flags(MM_ALPHA_LEAN), which includes it;
 * mm_topology_compute; mm_voids_compute; the adapter's full mode,
 * mm_alpha_create, as render and hierarchy use it).
 *
 *   topo_time FILE once triangulation|engine
 * runs one stage once, first thing after reading, and prints its CPU
 * seconds: the bare triangulation, or everything `molmorph voids` computes
 * (adapter, Betti numbers, voids).  Run in fresh processes, both pay the
 * same first-touch page faults — what a user's one run pays.  Used by
 * tests/bench/topology.sh.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/alpha.h"
#include "core/topology.h"
#include "core/voids.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int read_xyzr(const char *path, size_t *n, double **xyz, double **r)
{
    FILE *f = fopen(path, "r");
    size_t cap = 0;
    double s[4];
    *n = 0;
    *xyz = *r = NULL;
    if (!f)
        return -1;
    while (fscanf(f, "%lf %lf %lf %lf", &s[0], &s[1], &s[2], &s[3]) == 4) {
        if (*n == cap) {
            cap = cap ? 2 * cap : 4096;
            double *a = realloc(*xyz, 3 * cap * sizeof *a);
            if (a)
                *xyz = a;
            double *b = realloc(*r, cap * sizeof *b);
            if (b)
                *r = b;
            if (!a || !b) {
                fclose(f);
                return -1;
            }
        }
        for (int k = 0; k < 3; k++)
            (*xyz)[3 * *n + (size_t)k] = s[k];
        (*r)[(*n)++] = s[3];
    }
    fclose(f);
    return 0;
}

/* One run of the full adapter, the bare triangulation and the three
 * stages (the last two back to back, so that they find memory in the same
 * state); t[0..4] get their CPU times. */
static int run_once(size_t n, const double *xyz, const double *r, double *t)
{
    mm_alpha *a = NULL;
    mm_topology *topo = NULL;
    mm_voids *v = NULL;
    mm_alpha *full = NULL;
    mm_err err;
    double tf = cpu_now();
    int rc = mm_alpha_create(n, xyz, r, &full, &err);
    mm_alpha_free(full);
    t[4] = cpu_now() - tf;
    if (rc == MM_OK)
        rc = mm_alpha_bench_triangulate(n, xyz, r, &t[3], &err);
    double t0 = cpu_now();
    if (rc == MM_OK)
        rc = mm_alpha_create_flags(n, xyz, r, MM_ALPHA_LEAN, &a, &err);
    double t1 = cpu_now();
    if (rc == MM_OK)
        rc = mm_topology_compute(a, &topo, &err);
    double t2 = cpu_now();
    if (rc == MM_OK)
        rc = mm_voids_compute(a, topo, &v, &err);
    double t3 = cpu_now();
    if (rc != MM_OK)
        fprintf(stderr, "topo_time: %s\n", err.msg);
    t[0] = t1 - t0;
    t[1] = t2 - t1;
    t[2] = t3 - t2;
    mm_voids_free(v);
    mm_topology_free(topo);
    mm_alpha_free(a);
    return rc;
}

/* One stage once (see the header); returns the exit status. */
static int run_stage(size_t n, const double *xyz, const double *r,
                     const char *stage)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    mm_err err;
    double secs, t0 = cpu_now();
    int rc;
    if (!strcmp(stage, "triangulation")) {
        rc = mm_alpha_bench_triangulate(n, xyz, r, &secs, &err);
    } else {
        rc = mm_alpha_create_flags(n, xyz, r, MM_ALPHA_LEAN, &a, &err);
        if (rc == MM_OK)
            rc = mm_topology_compute(a, &t, &err);
        if (rc == MM_OK)
            rc = mm_voids_compute(a, t, &v, &err);
        mm_voids_free(v);
        mm_topology_free(t);
        mm_alpha_free(a);
        secs = cpu_now() - t0;
    }
    if (rc != MM_OK) {
        fprintf(stderr, "topo_time: %s\n", err.msg);
        return 1;
    }
    printf("%.6f\n", secs);
    return 0;
}

int main(int argc, char **argv)
{
    size_t n;
    double *xyz, *r, best[5] = {1e30, 1e30, 1e30, 1e30, 1e30};
    if (argc != 2 && !(argc == 4 && !strcmp(argv[2], "once") &&
                       (!strcmp(argv[3], "triangulation") ||
                        !strcmp(argv[3], "engine")))) {
        fprintf(stderr, "usage: topo_time FILE [once triangulation|engine]\n");
        return 2;
    }
    if (read_xyzr(argv[1], &n, &xyz, &r) != 0) {
        fprintf(stderr, "topo_time: cannot read %s\n", argv[1]);
        free(xyz);
        free(r);
        return 1;
    }
    if (argc == 4) {
        int status = run_stage(n, xyz, r, argv[3]);
        free(xyz);
        free(r);
        return status;
    }
    for (int rep = 0; rep < 5; rep++) {
        double t[5];
        if (run_once(n, xyz, r, t) != MM_OK) {
            free(xyz);
            free(r);
            return 1;
        }
        for (int k = 0; k < 5; k++)
            if (t[k] < best[k])
                best[k] = t[k];
    }
    printf("triangulation %.4f adapter %.4f betti %.4f voids %.4f full %.4f\n",
           best[3], best[0], best[1], best[2], best[4]);
    free(xyz);
    free(r);
    return 0;
}
