/* core/alpha_par.cpp — the parallel build of core/alpha.cpp: the same
 * adapter compiled on CGAL's concurrent triangulation data structure
 * (Parallel_tag, TBB), defining only mm_alpha_build_parallel, which the
 * serial copy calls for large inputs.  See HACKING.md, "Parallel
 * triangulation". */
#define MM_ALPHA_PARALLEL_TU 1
#ifndef CGAL_LINKED_WITH_TBB
#define CGAL_LINKED_WITH_TBB 1
#endif
#include "core/alpha.cpp"
