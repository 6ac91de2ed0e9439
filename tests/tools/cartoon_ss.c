/* tests/tools/cartoon_ss.c — viz/cartoon's secondary structure, for the
 * DSSP comparison in tests/test_cartoon.py.
 *
 *   cartoon_ss < TRACE
 *
 * Input: N, then N lines "cax cay caz ox oy oz has_o breaks" (one residue
 * each, in chain order).  Output: one line of N letters H, E or C.
 */
#include "viz/cartoon.h"

#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    size_t n;
    if (scanf("%zu", &n) != 1 || n == 0)
        return 2;
    mm_cartoon_residue *res = calloc(n, sizeof *res);
    char *ss = malloc(n + 1);
    if (!res || !ss)
        return 1;
    for (size_t i = 0; i < n; i++) {
        mm_cartoon_residue *q = &res[i];
        if (scanf("%lf %lf %lf %lf %lf %lf %d %d", &q->ca[0], &q->ca[1], &q->ca[2], &q->o[0],
                  &q->o[1], &q->o[2], &q->has_o, &q->breaks) != 8)
            return 2;
    }
    mm_cartoon_assign(n, res, ss);
    ss[n] = '\0';
    puts(ss);
    free(res);
    free(ss);
    return 0;
}
