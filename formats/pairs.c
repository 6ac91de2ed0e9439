#include "formats/pairs.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/lines.h"

int mm_pairs_read(const char *path, const mm_match_input *a, const mm_match_input *b,
                  size_t (**pairs)[2], size_t *n, mm_err *err)
{
    mm_lines *r = NULL;
    const char *line;
    size_t len;
    int rc = mm_lines_open(path, &r, err);
    while (!rc && (rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", line);
        char *s = buf;
        while (*s == ' ' || *s == '\t')
            s++;
        for (size_t k = strlen(s); k && (s[k - 1] == ' ' || s[k - 1] == '\t');)
            s[--k] = '\0';
        if (!*s || *s == '#')
            continue;
        size_t (*np)[2] = mm_realloc_array(*pairs, *n + 1, sizeof *np);
        if (!np) {
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            break;
        }
        *pairs = np;
        mm_err e;
        if (mm_match_parse_pair(s, a, b, np[*n], &e)) {
            rc = mm_err_set(err, MM_EPARSE, "%s:%zu: %s", path, mm_lines_number(r), e.msg);
            break;
        }
        (*n)++;
    }
    if (rc == MM_EEMPTY)
        rc = MM_OK;
    mm_lines_close(r);
    return rc;
}
