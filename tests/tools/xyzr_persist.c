/* tests/tools/xyzr_persist.c — reads an xyzr file ("x y z r" per line,
 * '#' comments) and prints the persistence pairs of the weighted alpha
 * filtration (core/persist.h), one per line, "DIM BIRTH DEATH" with 17
 * significant digits, then "essential N0 N1 N2".  Used by
 * tests/test_persist_gudhi.py.
 * With --simplices it prints instead every simplex, "V0 [V1 ..] VALUE".
 *   xyzr_persist FILE [--simplices]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alpha.h"
#include "core/persist.h"

static int read_xyzr(const char *path, size_t *n, double **xyz, double **r)
{
    FILE *f = fopen(path, "r");
    char line[512];
    size_t cap = 0;
    if (!f)
        return -1;
    *n = 0;
    while (fgets(line, sizeof line, f)) {
        double s[4];
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf", &s[0], &s[1], &s[2], &s[3]) != 4)
            continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 1024;
            double *x = realloc(*xyz, 3 * cap * sizeof *x), *y;
            if (x)
                *xyz = x;
            y = realloc(*r, cap * sizeof *y);
            if (y)
                *r = y;
            if (!x || !y) {
                fclose(f);
                return -1;
            }
        }
        memcpy(*xyz + 3 * *n, s, 3 * sizeof *s);
        (*r)[(*n)++] = s[3];
    }
    fclose(f);
    return 0;
}

int main(int argc, char **argv)
{
    size_t n = 0;
    double *xyz = NULL, *r = NULL;
    mm_alpha *a = NULL;
    mm_persist *p = NULL;
    mm_err err;
    int simplices = argc == 3 && strcmp(argv[2], "--simplices") == 0;
    if (argc != 2 + simplices || read_xyzr(argv[1], &n, &xyz, &r)) {
        fprintf(stderr, "usage: xyzr_persist FILE [--simplices] (a readable xyzr file)\n");
        return 2;
    }
    int rc = mm_alpha_create(n, xyz, r, &a, &err);
    if (!rc)
        rc = mm_persist_compute(a, &p, &err);
    if (rc) {
        fprintf(stderr, "xyzr_persist: %s\n", err.msg);
    } else if (simplices) {
        for (size_t i = 0; i < p->n_simplices; i++) {
            size_t v[4];
            int d = mm_persist_simplex(p, a, i, v);
            for (int j = 0; j <= d; j++)
                printf("%zu ", v[j]);
            printf("%.17g\n", p->value[i]);
        }
    } else {
        for (size_t i = 0; i < p->n_pairs; i++)
            printf("%d %.17g %.17g\n", p->pairs[i].dim, p->pairs[i].birth, p->pairs[i].death);
        printf("essential %ld %ld %ld\n", p->n_essential[0], p->n_essential[1],
               p->n_essential[2]);
    }
    mm_persist_free(p);
    mm_alpha_free(a);
    free(xyz);
    free(r);
    return rc ? 1 : 0;
}
