/* core/lap.h — linear assignment (Jonker–Volgenant shortest augmenting path).
 *
 * Solves the rectangular linear assignment problem on a dense nr × nc cost
 * matrix: choose min(nr, nc) (row, column) pairs, no row or column twice,
 * minimising the summed cost (the algorithm, that of
 * scipy.optimize.linear_sum_assignment: HACKING.md, "Algorithms: linear
 * assignment").
 *
 * Forbidden edges.  A cost of +INFINITY means "no edge".  The solver then
 * works with lexicographic costs (number of forbidden edges used, finite
 * cost): it first MAXIMISES THE NUMBER OF ASSIGNED PAIRS over the feasible
 * edges (a maximum-cardinality matching), and among all matchings of that
 * size it minimises the total finite cost.  Rows left without a feasible
 * partner get -1.  This is exact (no big-M constant, no loss of precision).
 * When every row can be assigned the answer equals scipy's.
 *
 * Determinism.  Same input, same output: rows are augmented in index order
 * and, among equally short paths, an unassigned column wins, then the lowest
 * column index.  Ties between equal-cost optimal
 * assignments are therefore broken the same way every run (but not
 * necessarily as scipy breaks them).
 *
 * Costs may be negative; finite ones should stay far from DBL_MAX (sums of
 * a few costs must not overflow).  NaN and -INFINITY are rejected with
 * MM_EINVAL.
 */
#ifndef MM_CORE_LAP_H
#define MM_CORE_LAP_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Solves the assignment for cost (row-major, nr × nc, caller-owned, not
 * modified).  On success fills row_to_col[0..nr) (caller-owned, nr entries)
 * with the assigned column of each row or -1, and *total (may be NULL) with
 * the summed cost of the assigned pairs, and returns MM_OK.  nr or nc may be
 * 0 (every row gets -1, total 0).  On failure the outputs are untouched. */
MM_API int mm_lap_solve(size_t nr, size_t nc, const double *cost, long *row_to_col,
                 double *total, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
