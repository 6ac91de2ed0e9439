/* tests/test_morph_chain.c — waypoint morphs (core/morph_chain.h): the
 * frame split, the path's frame numbering, each waypoint reached exactly
 * at its frame, straight-line midpoints of pure translations (analytic),
 * and errors, including a callback's, which stop the stream. */
#include "check.h"
#include "core/align.h"
#include "core/interp.h"
#include "core/morph.h"
#include "core/morph_chain.h"

#define N 4

typedef struct path {
    size_t next, bad;         /* the frame expected next; frames out of order */
    double xyz[64][3 * N];
} path;

static int keep_frame(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    path *p = user;
    (void)r;
    (void)err;
    if (f != p->next++ || f >= 64)
        p->bad++;
    else
        memcpy(p->xyz[f], xyz, sizeof p->xyz[f]);
    return MM_OK;
}

static int stop_at_15(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    (void)user;
    (void)xyz;
    (void)r;
    return f == 15 ? mm_err_set(err, MM_EIO, "stop") : MM_OK;
}

static double max_diff(const double *a, const double *b)
{
    double d = 0;
    for (int k = 0; k < 3 * N; k++)
        d = fmax(d, fabs(a[k] - b[k]));
    return d;
}

static void test_frames_split(void)
{
    /* every frame of the path counted once: the segments' frames less the
     * shared ones add up to the total, earlier segments taking the rest */
    CHECK_INT(mm_morph_chain_frames(21, 2, 0), 11);
    CHECK_INT(mm_morph_chain_frames(21, 2, 1), 11);
    CHECK_INT(mm_morph_chain_frames(11, 3, 0), 5);
    CHECK_INT(mm_morph_chain_frames(11, 3, 2), 4);
    for (size_t F = 4; F < 40; F++)
        for (size_t ns = 1; ns < 4 && ns + 1 <= F; ns++) {
            size_t sum = 1;
            for (size_t s = 0; s < ns; s++)
                sum += mm_morph_chain_frames(F, ns, s) - 1;
            CHECK_INT(sum, F);
        }
}

/* Three waypoints of 4 far-apart particles: W1 is W0 moved by (6, 0, 0),
 * W2 is W1 moved by (0, 0, -4). */
static void waypoints(double w[3][3 * N])
{
    static const double w0[3 * N] = {0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 10};
    for (int k = 0; k < 3 * N; k++) {
        w[0][k] = w0[k];
        w[1][k] = w0[k] + (k % 3 == 0 ? 6 : 0);
        w[2][k] = w[1][k] + (k % 3 == 2 ? -4 : 0);
    }
}

static void test_path(void)
{
    double w[3][3 * N], mid[3 * N];
    waypoints(w);
    const double *xyz[3] = {w[0], w[1], w[2]};
    mm_xform xf[2];
    mm_xform_identity(&xf[0]);
    mm_xform_identity(&xf[1]);
    mm_morph_chain_input in = {N, 2, xyz, xf, NULL, NULL, 0, NULL};
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 21;
    o.method = MM_INTERP_LINEAR;
    static path p;
    memset(&p, 0, sizeof p);
    mm_morph_result *seg[2] = {NULL, NULL}, *all = NULL;
    mm_err err;
    CHECK(mm_morph_chain_stream(&in, &o, keep_frame, &p, seg, &all, &err) == MM_OK);
    CHECK_INT(p.next, 21);
    CHECK_INT(p.bad, 0);
    CHECK(all && all->frames == 21 && all->xyz == NULL);
    CHECK(seg[0] && seg[0]->frames == 11 && seg[1] && seg[1]->frames == 11);
    CHECK_NEAR(max_diff(p.xyz[0], w[0]), 0, 1e-12);
    CHECK_NEAR(max_diff(p.xyz[10], w[1]), 0, 1e-9);
    CHECK_NEAR(max_diff(p.xyz[20], w[2]), 0, 1e-9);
    for (int k = 0; k < 3 * N; k++)
        mid[k] = 0.5 * (w[1][k] + w[2][k]);
    CHECK_NEAR(max_diff(p.xyz[15], mid), 0, 1e-6);
    mm_morph_result_free(seg[0]);
    mm_morph_result_free(seg[1]);
    mm_morph_result_free(all);
}

static void test_errors(void)
{
    double w[3][3 * N];
    waypoints(w);
    const double *xyz[3] = {w[0], w[1], w[2]};
    mm_xform xf[2];
    mm_xform_identity(&xf[0]);
    mm_xform_identity(&xf[1]);
    mm_morph_chain_input in = {N, 2, xyz, xf, NULL, NULL, 0, NULL};
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    mm_morph_result *seg[2] = {NULL, NULL}, *all = NULL;
    mm_err err;
    o.frames = 2; /* fewer than the waypoints */
    CHECK(mm_morph_chain_stream(&in, &o, stop_at_15, NULL, seg, &all, &err) == MM_EINVAL);
    o.frames = 21; /* frame 15 is in the second segment */
    CHECK(mm_morph_chain_stream(&in, &o, stop_at_15, NULL, seg, &all, &err) == MM_EIO);
    CHECK(!strcmp(err.msg, "stop"));
    CHECK(seg[0] == NULL && seg[1] == NULL && all == NULL);
}

int main(void)
{
    RUN(test_frames_split);
    RUN(test_path);
    RUN(test_errors);
    return check_report();
}
