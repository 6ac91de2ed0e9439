/* core/morph_chain.c — waypoint morphs streamed segment by segment
 * (core/morph_chain.h). */
#include "core/morph_chain.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

size_t mm_morph_chain_frames(size_t frames, size_t nsegments, size_t s)
{
    if (nsegments == 0 || frames < 1)
        return 0;
    return (frames - 1) / nsegments + (s < (frames - 1) % nsegments) + 1;
}

/* Renumbers a segment's frames along the path, dropping its first after
 * the first segment. */
typedef struct chain_relay {
    mm_morph_frame_fn fn;
    void *user;
    size_t first;             /* the path's number of this segment's first frame passed on */
    int skip_first;           /* 1 after the first segment: its frame 0 was the last one */
} chain_relay;

static int relay_frame(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    chain_relay *c = user;
    if (c->skip_first && f == 0)
        return MM_OK;
    return c->fn(c->user, c->first + f - (size_t)c->skip_first, xyz, r, err);
}

/* Segment s of the path, streamed through the relay. */
static int chain_segment(const mm_morph_chain_input *in, const mm_morph_opts *o, size_t s,
                         chain_relay *c, mm_morph_result **out, mm_err *err)
{
    size_t n = in->npairs;
    mm_morph_input mi;
    memset(&mi, 0, sizeof mi);
    const double *a = in->xyz[s];
    /* the centroid as the waypoint code always summed it, term by term */
    for (size_t k = 0; k < n; k++)
        for (int d = 0; d < 3; d++)
            mi.pivot[d] += a[3 * k + d] / (double)n;
    mi.npairs = n;
    mi.a = a;
    mi.b = in->xyz[s + 1];
    mi.group = in->group;
    mi.bonds = in->bonds;
    mi.nbonds = in->nbonds;
    mi.atoms = in->atoms;
    mi.xf = in->xf[s];
    mm_morph_opts so = *o;
    so.frames = mm_morph_chain_frames(o->frames, in->nsegments, s);
    return mm_morph_stream(&mi, &so, relay_frame, c, out, err);
}

int mm_morph_chain_stream(const mm_morph_chain_input *in, const mm_morph_opts *o,
                          mm_morph_frame_fn fn, void *user, mm_morph_result **segments,
                          mm_morph_result **out, mm_err *err)
{
    mm_morph_opts d;
    if (!o) {
        mm_morph_opts_default(&d);
        o = &d;
    }
    size_t ns = in->nsegments;
    if (ns < 1 || o->frames < ns + 1)
        return mm_err_set(err, MM_EINVAL, "a morph through %zu waypoints needs at least %zu "
                          "frames", ns + 1, ns + 1);
    mm_morph_result **seg = calloc(ns, sizeof *seg), *all = calloc(1, sizeof *all);
    int rc = seg && all ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    chain_relay c = {fn, user, 0, 0};
    for (size_t s = 0; !rc && s < ns; s++) {
        rc = chain_segment(in, o, s, &c, &seg[s], err);
        if (rc)
            break;
        c.first += seg[s]->frames - (size_t)c.skip_first;
        c.skip_first = 1;
        all->max_bond_dev = fmax(all->max_bond_dev, seg[s]->max_bond_dev);
        all->max_ca_dev = fmax(all->max_ca_dev, seg[s]->max_ca_dev);
        all->linear_max_bond_dev = fmax(all->linear_max_bond_dev, seg[s]->linear_max_bond_dev);
    }
    if (rc) {
        for (size_t s = 0; seg && s < ns; s++)
            mm_morph_result_free(seg[s]);
        free(seg);
        free(all);
        return rc;
    }
    all->frames = c.first;
    memcpy(segments, seg, ns * sizeof *seg);
    free(seg);
    *out = all;
    return MM_OK;
}
