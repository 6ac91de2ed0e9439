/* formats/pairs.h — a file of user pairs for the matcher, one
 * 'A:chain/resseq/name=B:chain/resseq/name' per line (blank lines and
 * '#' comments skipped; see mm_match_parse_pair). */
#ifndef MM_FORMATS_PAIRS_H
#define MM_FORMATS_PAIRS_H

#include "core/api.h"

#include <stddef.h>

#include "core/err.h"
#include "core/match.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Appends the pairs of path to *pairs (realloc'd; the caller frees it, also
 * on failure) and *n: sphere indices (0-based) of a and b.  Errors: MM_EIO,
 * MM_ENOMEM, MM_EPARSE ("path:line: ..." for a bad pair). */
MM_API int mm_pairs_read(const char *path, const mm_match_input *a, const mm_match_input *b,
                  size_t (**pairs)[2], size_t *n, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
