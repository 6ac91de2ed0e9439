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

/* Splits 'A:left=B:right' (left copied out); 0 on success. */
static int split_pair(const char *text, char left[128], const char **right)
{
    const char *eq = strchr(text, '=');
    if (!eq || strncmp(text, "A:", 2) || strncmp(eq + 1, "B:", 2) || eq - text >= 128)
        return -1;
    snprintf(left, 128, "%.*s", (int)(eq - text - 2), text + 2);
    *right = eq + 3;
    return 0;
}

int mm_match_parse_pair(const char *text, const mm_match_input *a, const mm_match_input *b,
                        size_t out[2], mm_err *err)
{
    char left[128];
    const char *right;
    long ia = -2, ib = -2;
    if (!split_pair(text, left, &right)) {
        ia = find_atom(a, left);
        ib = find_atom(b, right);
    }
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

int mm_match_pair_wellformed(const char *text)
{
    mm_selection none;
    memset(&none, 0, sizeof none);
    mm_match_input empty = {NULL, &none, NULL, NULL};
    char left[128];
    const char *right;
    /* With no atoms to look at, find_atom tells only the form apart. */
    return !split_pair(text, left, &right) && find_atom(&empty, left) != -2 &&
           find_atom(&empty, right) != -2;
}
