/* User pairs: "A:chain/resseq/name=B:chain/resseq/name" to sphere indices. */
#include "core/match.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* "chain/resseq/name" → the sphere of the selected atom it names. */
static long find_atom(const mm_match_input *s, const char *spec)
{
    char chain[8], name[8];
    int resseq;
    const char *a = strchr(spec, '/'), *b = a ? strchr(a + 1, '/') : NULL;
    if (!a || !b || (size_t)(a - spec) >= sizeof chain || strlen(b + 1) >= sizeof name)
        return -2;
    snprintf(chain, sizeof chain, "%.*s", (int)(a - spec), spec);
    char *end;
    resseq = (int)strtol(a + 1, &end, 10);
    if (end != b)
        return -2;
    snprintf(name, sizeof name, "%s", b + 1);
    for (size_t i = 0; i < s->sel->n; i++) {
        const mm_atom *at = &s->mol->atoms[s->sel->atom[i]];
        if (!strcmp(at->chain, chain) && at->resseq == resseq && !strcmp(at->name, name))
            return (long)i;
    }
    return -1;
}

int mm_match_parse_pair(const char *text, const mm_match_input *a, const mm_match_input *b,
                        size_t out[2], mm_err *err)
{
    char left[128];
    const char *eq = strchr(text, '=');
    if (!eq || strncmp(text, "A:", 2) || strncmp(eq + 1, "B:", 2) || (size_t)(eq - text) >= sizeof left)
        return mm_err_set(err, MM_EINVAL, "pair '%s' is not 'A:chain/resseq/name=B:chain/resseq/name'",
                          text);
    snprintf(left, sizeof left, "%.*s", (int)(eq - text - 2), text + 2);
    long ia = find_atom(a, left), ib = find_atom(b, eq + 3);
    if (ia == -2 || ib == -2)
        return mm_err_set(err, MM_EINVAL, "pair '%s' is not 'A:chain/resseq/name=B:chain/resseq/name'",
                          text);
    if (ia < 0 || ib < 0)
        return mm_err_set(err, MM_EINVAL, "pair '%s': no such atom in %s", text,
                          ia < 0 ? "A" : "B");
    out[0] = (size_t)ia;
    out[1] = (size_t)ib;
    return MM_OK;
}
