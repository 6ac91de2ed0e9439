/* molmorph/mpi_track.c — molmorph/mpi_track.h with Open MPI (make MPI=1).
 *
 * Protocol (MPI_COMM_WORLD, rank 0 the linker):
 *  - rank 0 sends a worker a credit (tag CTRL, one long: a block index, or
 *    -1 to stop); the worker analyses that block and sends it (tag DATA,
 *    bytes: an int status, then the error message or the frames);
 *  - each worker holds up to WINDOW credits, so it works ahead while rank
 *    0 links, and at most WINDOW blocks per worker are in flight: memory
 *    at rank 0 stays one block plus MPI's buffers;
 *  - rank 0 takes the blocks in frame order (its own, b mod N == 0, it
 *    analyses itself), so the linker sees exactly the serial sequence.
 * The frames travel as their in-memory fields (same binary on every
 * rank: doubles, size_t and mm_atom records are copied as bytes). */
#include "molmorph/mpi_track.h"

#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/alloc.h"

enum { TAG_CTRL = 1, TAG_DATA = 2, WINDOW = 2 };

struct mm_cli_mpi {
    int rank, size;
    int started;       /* rank 0: credits sent */
    size_t nblocks;    /* rank 0: blocks of the source */
    size_t *pending;   /* rank 0: per rank, credits not yet answered */
    size_t bytes, frames; /* rank 0: what the other ranks sent */
    double last_exit;     /* rank 0: when the previous block was handed over */
    double t_link, t_recv, t_own; /* rank 0: seconds linking and writing,
                                     receiving and decoding, analysing */
};

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A growing byte buffer. */
typedef struct buf {
    unsigned char *p;
    size_t n, cap;
    int bad;
} buf;

static void put(buf *b, const void *src, size_t n)
{
    if (b->bad || !n)
        return;
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + n)
            cap *= 2;
        unsigned char *p = realloc(b->p, cap);
        if (!p) {
            b->bad = 1;
            return;
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, src, n);
    b->n += n;
}

static void put_size(buf *b, size_t v)
{
    put(b, &v, sizeof v);
}

/* One frame: label, time, Betti numbers, spheres, then each void with its
 * lining atoms. */
static void put_frame(buf *b, const mm_tracking_frame *f)
{
    const mm_frame_topo *t = f->topo;
    put(b, f->label, sizeof f->label);
    put(b, &f->time_ps, sizeof f->time_ps);
    put(b, &f->has_time, sizeof f->has_time);
    put(b, t->betti, sizeof t->betti);
    put_size(b, t->n_spheres);
    put_size(b, t->n_voids);
    put(b, t->xyz, 3 * t->n_spheres * sizeof *t->xyz);
    put(b, t->r, t->n_spheres * sizeof *t->r);
    put(b, t->keys, t->n_spheres * sizeof *t->keys);
    for (size_t v = 0; v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        put(b, s, sizeof *s); /* the scalars; the pointers are rewritten on arrival */
        put(b, s->lining, s->n_lining * sizeof *s->lining);
        put(b, s->keys, s->n_keys * sizeof *s->keys);
        put(b, s->tets, 12 * s->n_tets * sizeof *s->tets);
        put(b, f->lining[v], s->n_lining * sizeof **f->lining);
    }
}

/* A read cursor over a received buffer. */
typedef struct cur {
    const unsigned char *p;
    size_t n, at;
} cur;

static int get(cur *c, void *dst, size_t n)
{
    if (n > c->n - c->at)
        return -1;
    memcpy(dst, c->p + c->at, n);
    c->at += n;
    return 0;
}

/* n elements of size sz from c into a new array *out (never NULL). */
static int get_array(cur *c, size_t n, size_t sz, void *out)
{
    void *a = mm_alloc_array(n ? n : 1, sz);
    *(void **)out = a;
    if (!a || (n && n > (c->n - c->at) / sz))
        return -1;
    return get(c, a, n * sz);
}

static int get_void(cur *c, mm_void_summary *s, mm_atom **lining)
{
    if (get(c, s, sizeof *s))
        return -1;
    size_t nl = s->n_lining, nk = s->n_keys, nt = s->n_tets;
    s->lining = NULL, s->keys = NULL, s->tets = NULL;
    if (nt > SIZE_MAX / 12)
        return -1;
    return get_array(c, nl, sizeof *s->lining, &s->lining)
           || get_array(c, nk, sizeof *s->keys, &s->keys)
           || get_array(c, 12 * nt, sizeof *s->tets, &s->tets)
           || get_array(c, nl, sizeof **lining, lining) ? -1 : 0;
}

/* One frame from c into f (zeroed first; on failure f holds what
 * mm_tracking_frame_free releases). */
static int get_frame(cur *c, mm_tracking_frame *f)
{
    memset(f, 0, sizeof *f);
    mm_frame_topo *t = calloc(1, sizeof *t);
    if (!(f->topo = t) || get(c, f->label, sizeof f->label)
        || get(c, &f->time_ps, sizeof f->time_ps) || get(c, &f->has_time, sizeof f->has_time)
        || get(c, t->betti, sizeof t->betti) || get(c, &t->n_spheres, sizeof t->n_spheres))
        return -1;
    size_t nv, ns = t->n_spheres;
    f->label[sizeof f->label - 1] = 0;
    if (get(c, &nv, sizeof nv) || ns > SIZE_MAX / 3
        || get_array(c, 3 * ns, sizeof *t->xyz, &t->xyz)
        || get_array(c, ns, sizeof *t->r, &t->r) || get_array(c, ns, sizeof *t->keys, &t->keys)
        || nv > (c->n - c->at) / sizeof *t->voids)
        return -1;
    t->voids = mm_calloc_array(nv ? nv : 1, sizeof *t->voids);
    f->lining = mm_calloc_array(nv ? nv : 1, sizeof *f->lining);
    if (!t->voids || !f->lining)
        return -1;
    for (size_t v = 0; v < nv; v++) {
        t->n_voids = v + 1;
        if (get_void(c, &t->voids[v], &f->lining[v]))
            return -1;
    }
    return 0;
}

int mm_cli_mpi_start(mm_cli_mpi **out, mm_err *err)
{
    /* Only a process that mpirun started joins a job: the MPI=1 binary
     * run alone stays the serial binary (no singleton start-up). */
    *out = NULL;
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_RANK"))
        return MM_OK;
    mm_cli_mpi *m = calloc(1, sizeof *m);
    if (!m)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (MPI_Init(NULL, NULL) != MPI_SUCCESS) {
        free(m);
        return mm_err_set(err, MM_EIO, "MPI_Init failed");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &m->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m->size);
    if (!(m->pending = calloc((size_t)m->size, sizeof *m->pending))) {
        MPI_Finalize();
        free(m);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    *out = m;
    return MM_OK;
}

int mm_cli_mpi_rank(const mm_cli_mpi *m)
{
    return m ? m->rank : 0;
}

int mm_cli_mpi_size(const mm_cli_mpi *m)
{
    return m ? m->size : 1;
}

/* Waiting without spinning: Open MPI's blocking calls poll at full speed,
 * which on a node whose cores the ranks share (or oversubscribe) takes
 * the CPU from the ranks doing the work.  A request is tested every
 * 200 µs instead, small against a block's analysis (tens of ms). */
static void nap(void)
{
    struct timespec ts = {0, 200000};
    nanosleep(&ts, NULL);
}

static void wait_req(MPI_Request *req)
{
    int done = 0;
    while (MPI_Test(req, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done)
        nap();
}

/* The size of the next DATA message from rank `from`. */
static int probe(int from)
{
    MPI_Status st;
    int ready = 0, count = 0;
    while (MPI_Iprobe(from, TAG_DATA, MPI_COMM_WORLD, &ready, &st) == MPI_SUCCESS && !ready)
        nap();
    MPI_Get_count(&st, MPI_BYTE, &count);
    return count;
}

static void credit(mm_cli_mpi *m, int to, long block)
{
    MPI_Send(&block, 1, MPI_LONG, to, TAG_CTRL, MPI_COMM_WORLD);
    if (block >= 0)
        m->pending[to]++;
}

/* Rank 0's first call: WINDOW credits to every worker, in its blocks'
 * order (block b belongs to rank b mod size). */
static void start(mm_cli_mpi *m, mm_source *src)
{
    size_t bs = MM_SOURCE_TRACK_CHUNK, nf = mm_source_nframes(src);
    m->nblocks = (nf + bs - 1) / bs;
    m->started = 1;
    for (size_t b = 0; b < m->nblocks && b < (size_t)WINDOW * (size_t)m->size; b++)
        if (b % (size_t)m->size)
            credit(m, (int)(b % (size_t)m->size), (long)b);
}

/* Block from rank `from` into out[0..n): its status, then its frames. */
static int receive(mm_cli_mpi *m, mm_source *src, int from, size_t n, mm_tracking_frame *out,
                   mm_err *err)
{
    mm_pbc_stats pbc;
    int count = probe(from), status = MM_OK;
    unsigned char *p = malloc(count > 0 ? (size_t)count : 1);
    if (!p)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    MPI_Recv(p, count, MPI_BYTE, from, TAG_DATA, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    m->pending[from]--;
    m->bytes += (size_t)count;
    m->frames += n;
    cur c = {p, (size_t)count, 0};
    int rc = get(&c, &status, sizeof status) || get(&c, &pbc, sizeof pbc)
                 ? mm_err_set(err, MM_EIO, "rank %d: short message", from)
                 : MM_OK;
    if (!rc)
        mm_source_pbc_add(src, &pbc); /* the unwrapping the report counts */
    if (!rc && status) {
        mm_err e = {0};
        get(&c, e.msg, c.n - c.at < sizeof e.msg ? c.n - c.at : sizeof e.msg - 1);
        rc = mm_err_set(err, status, "%s", e.msg);
    }
    for (size_t i = 0; !rc && i < n; i++)
        if (get_frame(&c, &out[i]))
            rc = mm_err_set(err, MM_EIO, "rank %d: bad block (frame %zu)", from, i + 1);
    free(p);
    return rc;
}

int mm_cli_mpi_chunk(void *ctx, mm_source *src, size_t k0, size_t n, const mm_policy *policy,
                     mm_tracking_frame *out, mm_err *err)
{
    mm_cli_mpi *m = ctx;
    size_t size = (size_t)m->size, b = k0 / MM_SOURCE_TRACK_CHUNK;
    double t = seconds();
    if (!m->started)
        start(m, src);
    else
        m->t_link += t - m->last_exit; /* the caller linked and wrote the last block */
    int rc;
    if (b % size == 0) {
        rc = mm_source_track_chunk(NULL, src, k0, n, policy, out, err);
        m->t_own += seconds() - t;
    } else {
        int from = (int)(b % size);
        rc = receive(m, src, from, n, out, err);
        if (b + WINDOW * size < m->nblocks)
            credit(m, from, (long)(b + WINDOW * size));
        m->t_recv += seconds() - t;
    }
    m->last_exit = seconds();
    return rc;
}

/* A worker's answer for block b: the frames, or the error. */
static int answer(mm_source *src, long b, const mm_policy *policy, const mm_err *open_err,
                  buf *out)
{
    enum { BS = MM_SOURCE_TRACK_CHUNK };
    mm_tracking_frame fr[BS];
    mm_err e = {0};
    memset(fr, 0, sizeof fr);
    size_t k0 = (size_t)b * BS, nf = src ? mm_source_nframes(src) : 0;
    size_t n = k0 < nf ? (nf - k0 < BS ? nf - k0 : BS) : 0;
    mm_pbc_stats before = {0}, after = {0};
    if (src)
        mm_source_pbc_stats(src, &before);
    int rc = !src ? mm_err_set(&e, open_err->code, "%s", open_err->msg)
                  : mm_source_track_chunk(NULL, src, k0, n, policy, fr, &e);
    if (src)
        mm_source_pbc_stats(src, &after);
    after.molecules -= before.molecules, after.atoms -= before.atoms;
    after.frames -= before.frames;
    out->n = 0;
    put(out, &rc, sizeof rc);
    put(out, &after, sizeof after);
    if (rc)
        put(out, e.msg, strlen(e.msg));
    for (size_t i = 0; !rc && i < n; i++)
        put_frame(out, &fr[i]);
    for (size_t i = 0; i < n; i++)
        mm_tracking_frame_free(&fr[i]);
    return out->bad ? MM_ENOMEM : MM_OK;
}

int mm_cli_mpi_work(mm_cli_mpi *m, mm_source *src, const mm_policy *policy,
                    const mm_err *open_err, mm_err *err)
{
    buf b = {0};
    int rc = MM_OK;
    (void)m;
    for (;;) {
        long block;
        MPI_Request req;
        MPI_Irecv(&block, 1, MPI_LONG, 0, TAG_CTRL, MPI_COMM_WORLD, &req);
        wait_req(&req);
        if (block < 0)
            break;
        if (answer(src, block, policy, open_err, &b)) {
            /* Out of memory for the message: say so in a short one. */
            int st = MM_ENOMEM;
            b.bad = 0, b.n = 0;
            put(&b, &st, sizeof st);
            put(&b, "out of memory", 13);
            if (b.bad)
                MPI_Abort(MPI_COMM_WORLD, 1);
        }
        if (MPI_Isend(b.p, (int)b.n, MPI_BYTE, 0, TAG_DATA, MPI_COMM_WORLD, &req) != MPI_SUCCESS)
            rc = mm_err_set(err, MM_EIO, "MPI_Isend failed");
        else
            wait_req(&req);
    }
    free(b.p);
    return rc;
}

void mm_cli_mpi_end(mm_cli_mpi *m)
{
    if (!m)
        return;
    /* Rank 0: stop every worker, then take the blocks still in flight (a
     * run that failed early leaves some), so no rank waits in a send. */
    for (int r = 1; m->rank == 0 && r < m->size; r++) {
        credit(m, r, -1);
        while (m->pending[r]) {
            int count = probe(r);
            void *p = malloc(count > 0 ? (size_t)count : 1);
            if (!p)
                MPI_Abort(MPI_COMM_WORLD, 1);
            MPI_Recv(p, count, MPI_BYTE, r, TAG_DATA, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            free(p);
            m->pending[r]--;
        }
    }
    /* What crossed the network, for tests/bench/mpi.sh and the cost
     * model of HACKING.md. */
    if (m->rank == 0 && getenv("MM_MPI_STATS"))
        fprintf(stderr,
                "molmorph track: mpi: %d ranks; %zu frames from ranks > 0 in %zu bytes "
                "(%.0f bytes per frame); rank 0: %.3f s analysing its frames, %.3f s waiting "
                "for and decoding the others', %.3f s linking and writing\n",
                m->size, m->frames, m->bytes,
                m->frames ? (double)m->bytes / (double)m->frames : 0.0, m->t_own, m->t_recv,
                m->t_link);
    MPI_Finalize();
    free(m->pending);
    free(m);
}
