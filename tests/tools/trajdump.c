/* trajdump FILE [-q] [-f K] — reads an XTC or TRR (by extension) with the
 * library's readers.  Prints "natoms nframes", then per frame a line
 * "frame K step S time T cell a b c alpha beta gamma" and its coordinates
 * (Å, one atom a line), for tests/test_xtc_mda.py.  -f K prints only frame
 * K (0-based, seeking to it); -q reads every frame and prints only the
 * seconds taken (wall clock, then CPU), the counts and a checksum, for tests/bench/xtc.sh; -w OUT.xtc writes
 * every frame (with its step, time and box) to OUT.xtc with our writer at
 * precision 1000. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/alloc.h"
#include "formats/trr.h"
#include "formats/xtc.h"

typedef struct {
    mm_xtc *x;
    mm_trr *t;
} traj;

static int traj_open(const char *path, traj *tr, size_t *natoms, size_t *nframes, mm_err *err)
{
    size_t n = strlen(path);
    memset(tr, 0, sizeof *tr);
    if (n > 4 && strcmp(path + n - 4, ".trr") == 0) {
        int rc = mm_trr_open(path, &tr->t, err);
        if (!rc) {
            *natoms = mm_trr_natoms(tr->t);
            *nframes = mm_trr_nframes(tr->t);
        }
        return rc;
    }
    int rc = mm_xtc_open(path, &tr->x, err);
    if (!rc) {
        *natoms = mm_xtc_natoms(tr->x);
        *nframes = mm_xtc_nframes(tr->x);
    }
    return rc;
}

static int traj_read(traj *tr, size_t k, double *xyz, mm_traj_meta *meta, mm_err *err)
{
    return tr->x ? mm_xtc_read_frame(tr->x, k, xyz, meta, err)
                 : mm_trr_read_frame(tr->t, k, xyz, NULL, NULL, meta, err);
}

static void print_frame(size_t k, const double *xyz, size_t natoms, const mm_traj_meta *m)
{
    printf("frame %zu step %ld time %.6f cell %.6f %.6f %.6f %.6f %.6f %.6f\n", k, m->step,
           m->time_ps, m->cell[0], m->cell[1], m->cell[2], m->cell[3], m->cell[4], m->cell[5]);
    for (size_t i = 0; i < natoms; i++)
        printf("%.6f %.6f %.6f\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return 1;
    int quiet = argc > 2 && strcmp(argv[2], "-q") == 0;
    long only = argc > 3 && strcmp(argv[2], "-f") == 0 ? atol(argv[3]) : -1;
    const char *wpath = argc > 3 && strcmp(argv[2], "-w") == 0 ? argv[3] : NULL;
    mm_xtc_writer *w = NULL;
    struct timespec t0, t1, c0, c1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
    traj tr;
    size_t natoms = 0, nframes = 0;
    mm_err err;
    if (traj_open(argv[1], &tr, &natoms, &nframes, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    double *xyz = mm_alloc_array(natoms, 3 * sizeof *xyz), sum = 0.0;
    int rc = 0;
    if (wpath && (rc = mm_xtc_writer_open(wpath, natoms, 1000.0, &w, &err)) != 0)
        fprintf(stderr, "%s\n", err.msg);
    if (!quiet && !wpath)
        printf("%zu %zu\n", natoms, nframes);
    for (size_t k = 0; xyz && k < nframes && !rc; k++) {
        mm_traj_meta m;
        if (only >= 0 && k != (size_t)only)
            continue;
        if ((rc = traj_read(&tr, k, xyz, &m, &err)) != 0)
            fprintf(stderr, "%s\n", err.msg);
        else if (w && (rc = mm_xtc_writer_frame(w, xyz, &m, &err)) != 0)
            fprintf(stderr, "%s\n", err.msg);
        else if (quiet)
            sum += xyz[0] + xyz[3 * natoms - 1];
        else if (w)
            continue;
        else
            print_frame(k, xyz, natoms, &m);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    if (quiet)
        printf("%.6f %.6f %zu %zu %.3f\n", (double)(t1.tv_sec - t0.tv_sec)
               + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), (double)(c1.tv_sec - c0.tv_sec)
               + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec), nframes, natoms, sum);
    if (w && mm_xtc_writer_close(w, &err) != 0 && !rc) {
        fprintf(stderr, "%s\n", err.msg);
        rc = 2;
    }
    free(xyz);
    mm_xtc_close(tr.x);
    mm_trr_close(tr.t);
    return rc ? 2 : 0;
}
