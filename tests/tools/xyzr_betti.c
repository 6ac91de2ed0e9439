/* tests/tools/xyzr_betti.c — reads an xyzr file (one sphere per line,
 * "x y z r"; blank lines and lines starting with '#' are skipped) and prints
 * the Betti numbers of the union of its balls as "b0 b1 b2" on one line,
 * computed from the adapter's lean mode (as molmorph voids and track do) and
 * from its full mode (as render and hierarchy do); it fails when the two
 * disagree.  With --voids it then prints one line per void:
 * "void ID VOLUME AREA CX CY CZ CLEARANCE DX DY DZ NLINING" (C: the void's
 * centre, D: centre of the largest free ball — the same point today).
 * Used by tests/test_topology_gudhi.py and the benchmarks.
 *   xyzr_betti FILE [--voids]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alpha.h"
#include "core/topology.h"
#include "core/voids.h"

typedef struct {
    size_t n, cap;
    double *xyz, *r;
} sphere_buf;

static int push_sphere(sphere_buf *b, const double s[4])
{
    if (b->n == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 1024;
        double *xyz = realloc(b->xyz, 3 * cap * sizeof *xyz);
        if (!xyz)
            return -1;
        b->xyz = xyz;
        double *r = realloc(b->r, cap * sizeof *r);
        if (!r)
            return -1;
        b->r = r;
        b->cap = cap;
    }
    memcpy(b->xyz + 3 * b->n, s, 3 * sizeof *s);
    b->r[b->n++] = s[3];
    return 0;
}

static int read_xyzr(const char *path, sphere_buf *b)
{
    FILE *f = fopen(path, "r");
    char line[512];
    long lineno = 0;
    if (!f) {
        fprintf(stderr, "xyzr_betti: cannot open %s\n", path);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        double s[4];
        char *p = line;
        lineno++;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0')
            continue;
        if (sscanf(p, "%lf %lf %lf %lf", &s[0], &s[1], &s[2], &s[3]) != 4 ||
            push_sphere(b, s) != 0) {
            fprintf(stderr, "xyzr_betti: %s:%ld: bad line\n", path, lineno);
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    return 0;
}

static int print_voids(const mm_alpha *a, const mm_topology *t)
{
    mm_voids *vs = NULL;
    mm_err err;
    if (mm_voids_compute(a, t, &vs, &err) != MM_OK) {
        fprintf(stderr, "xyzr_betti: %s\n", err.msg);
        return -1;
    }
    for (size_t k = 0; k < vs->n; k++) {
        const mm_void *v = &vs->voids[k];
        printf("void %zu %.6f %.6f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %zu\n",
               k, v->volume, v->area, v->centre[0], v->centre[1],
               v->centre[2], v->clearance, v->deepest[0], v->deepest[1],
               v->deepest[2], v->n_lining);
    }
    mm_voids_free(vs);
    return 0;
}

int main(int argc, char **argv)
{
    sphere_buf b = {0, 0, NULL, NULL};
    mm_alpha *a = NULL, *full = NULL;
    mm_topology *t = NULL, *ft = NULL;
    mm_err err;
    int status = 1;
    if (argc < 2 || argc > 3 || (argc == 3 && strcmp(argv[2], "--voids"))) {
        fprintf(stderr, "usage: xyzr_betti FILE [--voids]\n");
        return 2;
    }
    if (read_xyzr(argv[1], &b) != 0)
        goto done;
    if (mm_alpha_create_flags(b.n, b.xyz, b.r, MM_ALPHA_LEAN, &a, &err) ||
        mm_topology_compute(a, &t, &err) ||
        mm_alpha_create(b.n, b.xyz, b.r, &full, &err) ||
        mm_topology_compute(full, &ft, &err)) {
        fprintf(stderr, "xyzr_betti: %s: %s\n", argv[1], err.msg);
        goto done;
    }
    if (t->beta0 != ft->beta0 || t->beta1 != ft->beta1 ||
        t->beta2 != ft->beta2) {
        fprintf(stderr, "xyzr_betti: %s: lean mode %ld %ld %ld, full mode "
                "%ld %ld %ld\n", argv[1], t->beta0, t->beta1, t->beta2,
                ft->beta0, ft->beta1, ft->beta2);
        goto done;
    }
    printf("%ld %ld %ld\n", t->beta0, t->beta1, t->beta2);
    if (argc == 3 && print_voids(a, t) != 0)
        goto done;
    status = 0;
done:
    mm_topology_free(t);
    mm_topology_free(ft);
    mm_alpha_free(a);
    mm_alpha_free(full);
    free(b.xyz);
    free(b.r);
    return status;
}
