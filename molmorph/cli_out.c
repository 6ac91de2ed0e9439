/* molmorph/cli_out.c — the CLI's output files: the registry of temporaries
 * that the signal handler removes, the deferred commits, the OpenMP start-up
 * check and mm_cli_out.  Linked into the executable only: the rendering plugin
 * gets these hooks from the executable through its command table, so that
 * one registry sees every temporary of the process. */
#define _GNU_SOURCE /* fopencookie */
#include "molmorph/cli.h"

#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* The temporary files of this process, for the signal handler to remove.
 * This is the one mutable global of the CLI, and it has to be: a signal
 * handler sees nothing else.  A slot is filled before `used` is set and
 * emptied after it is cleared, so the handler only reads complete names;
 * temporaries are registered with the signals blocked (formats/outfile.c),
 * and the OpenMP threads block them for good (mm_cli_init), so the handler
 * always runs on the main thread. */
#define MM_CLI_SLOTS 64
typedef struct tmp_slot {
    volatile sig_atomic_t used;
    int ready;              /* finished, waiting to be renamed */
    unsigned long seq;      /* creation order */
    char tmp[PATH_MAX], target[PATH_MAX];
} tmp_slot;

static tmp_slot slots[MM_CLI_SLOTS];
static unsigned long slot_seq;

/* Set while mm_cli_outputs_finish renames: a signal that reaches another
 * thread then (one libgomp started after mm_cli_init, with the signals
 * open) is kept for later instead of removing the outputs not yet renamed,
 * which would leave a new file beside an old one. */
static volatile sig_atomic_t committing, pending_signal;

static void on_signal(int sig)
{
    if (committing) {
        pending_signal = sig;
        return;
    }
    for (int i = 0; i < MM_CLI_SLOTS; i++)
        if (slots[i].used)
            unlink(slots[i].tmp);
    /* The handler was installed with SA_RESETHAND: once it returns, the
     * signal raised here takes its default action and the exit status says
     * which signal ended the process. */
    raise(sig);
}

static tmp_slot *find_slot(const char *tmp)
{
    for (int i = 0; i < MM_CLI_SLOTS; i++)
        if (slots[i].used && !strcmp(slots[i].tmp, tmp))
            return &slots[i];
    return NULL;
}

static void hook_created(void *ctx, const char *tmp, const char *target)
{
    (void)ctx;
    for (int i = 0; i < MM_CLI_SLOTS; i++)
        if (!slots[i].used && strlen(tmp) < PATH_MAX && strlen(target) < PATH_MAX) {
            strcpy(slots[i].tmp, tmp);
            strcpy(slots[i].target, target);
            slots[i].ready = 0;
            slots[i].seq = ++slot_seq;
            __atomic_store_n(&slots[i].used, 1, __ATOMIC_SEQ_CST);
            return;
        }
}

static void hook_removed(void *ctx, const char *tmp)
{
    (void)ctx;
    tmp_slot *s = find_slot(tmp);
    if (s)
        __atomic_store_n(&s->used, 0, __ATOMIC_SEQ_CST);
}

/* Finished: wait for mm_cli_outputs_finish.  A temporary that found no slot
 * is renamed at once. */
static int hook_commit(void *ctx, const char *tmp, const char *target, mm_err *err)
{
    (void)ctx;
    tmp_slot *s = find_slot(tmp);
    if (s) {
        s->ready = 1;
        return MM_OK;
    }
    if (rename(tmp, target) != 0)
        return mm_err_set(err, MM_EIO, "%s: write error: %s", target, strerror(errno));
    return MM_OK;
}

static const mm_outfile_hooks cli_hooks = {hook_created, hook_commit, hook_removed, NULL};

const mm_outfile_hooks *mm_cli_out_hooks(void)
{
    return &cli_hooks;
}

/* The ready slot created first, or NULL. */
static tmp_slot *next_ready(void)
{
    tmp_slot *best = NULL;
    for (int i = 0; i < MM_CLI_SLOTS; i++)
        if (slots[i].used && slots[i].ready && (!best || slots[i].seq < best->seq))
            best = &slots[i];
    return best;
}

/* For an exit() we do not control (Xlib's I/O error handler, libgomp's
 * fatal errors): nothing half-written stays behind either. */
static void remove_all(void)
{
    for (int i = 0; i < MM_CLI_SLOTS; i++)
        if (slots[i].used) {
            unlink(slots[i].tmp);
            __atomic_store_n(&slots[i].used, 0, __ATOMIC_SEQ_CST);
        }
}

int mm_cli_outputs_finish(const char *cmd, int code)
{
    sigset_t saved;
    mm_outfile_hold_signals(1, &saved);
    committing = 1;
    tmp_slot *s;
    while (code == MM_CLI_EXIT_OK && (s = next_ready())) {
        if (rename(s->tmp, s->target) != 0) {
            fprintf(stderr, "molmorph %s: %s: write error: %s\n", cmd, s->target,
                    strerror(errno));
            code = MM_CLI_EXIT_INPUT;
        } else
            __atomic_store_n(&s->used, 0, __ATOMIC_SEQ_CST);
    }
    remove_all();
    committing = 0;
    if (pending_signal)
        raise(pending_signal);  /* its handler was reset: the default action */
    mm_outfile_hold_signals(0, &saved);
    return code;
}

static void *no_work(void *arg)
{
    return arg;
}

/* libgomp exits with status 1 when it cannot create a thread (a low
 * `ulimit -v` with a large stack limit, or `ulimit -u`).  Starting the
 * threads ourselves first tells whether it would; if not, one thread. */
static void check_threads(void)
{
#ifdef _OPENMP
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int want = omp_get_max_threads();
    if (!getenv("OMP_NUM_THREADS") && cores > want)
        want = (int)cores;
    pthread_t th[256];
    int made = 0, e = 0;
    while (made < want - 1 && made < 256 && !(e = pthread_create(&th[made], NULL, no_work, NULL)))
        made++;
    for (int i = 0; i < made; i++)
        pthread_join(th[i], NULL);
    if (made < want - 1 && made < 256) {
        fprintf(stderr, "molmorph: warning: cannot start %d threads (%s); using one\n", want,
                strerror(e));
        omp_set_num_threads(1);
        setenv("OMP_NUM_THREADS", "1", 1);
        return;
    }
    /* The thread pool is made now, with the cleanup signals blocked, so
     * that its threads inherit that mask and never run the handler. */
    sigset_t saved;
    mm_outfile_hold_signals(1, &saved);
#pragma omp parallel num_threads(want)
    {
    }
    mm_outfile_hold_signals(0, &saved);
#endif
}

void mm_cli_init(void)
{
    atexit(remove_all);
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++) {
        struct sigaction sa, old;
        /* A signal the caller ignores (nohup, a background job) stays
         * ignored. */
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sa.sa_flags = SA_RESETHAND;
        sigemptyset(&sa.sa_mask);
        sigaction(sigs[i], &sa, NULL);
    }
    check_threads();
}

static ssize_t cookie_write(void *cookie, const char *buf, size_t n)
{
    mm_err e;
    return mm_outfile_write(cookie, buf, n, &e) == MM_OK ? (ssize_t)n : 0;
}

int mm_cli_out_open(const char *path, mm_cli_out *o, mm_err *err)
{
    memset(o, 0, sizeof *o);
    o->file.fd = -1;
    if (!path || strcmp(path, "-") == 0) {
        o->f = stdout;
        return MM_OK;
    }
    int rc = mm_outfile_open(path, 0, &cli_hooks, &o->file, err);
    if (rc)
        return rc;
    cookie_io_functions_t io = {NULL, cookie_write, NULL, NULL};
    if (!(o->f = fopencookie(&o->file, "w", io))) {
        mm_outfile_discard(&o->file);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    setvbuf(o->f, NULL, _IOFBF, 1 << 16);
    return MM_OK;
}

/* Closes the stream; the first write error (with its reason) is in
 * o->file.werr afterwards. */
static void close_stream(mm_cli_out *o)
{
    int bad = ferror(o->f) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad && !o->file.werr)
        o->file.werr = EIO;
}

int mm_cli_out_commit(mm_cli_out *o, mm_err *err)
{
    if (o->f == stdout) {
        o->f = NULL;
        if (fflush(stdout) != 0 || ferror(stdout))
            return mm_err_set(err, MM_EIO, "-: write error: %s", strerror(errno));
        return MM_OK;
    }
    if (!o->f)
        return mm_err_set(err, MM_EINTERNAL, "output committed twice");
    close_stream(o);
    return mm_outfile_commit(&o->file, err);
}

void mm_cli_out_abort(mm_cli_out *o)
{
    if (o->f && o->f != stdout)
        fclose(o->f);
    o->f = NULL;
    mm_outfile_discard(&o->file);
}

int mm_cli_out_done(mm_cli_out *o, int rc, mm_err *err)
{
    if (!rc)
        return mm_cli_out_commit(o, err);
    if (o->f == stdout) {
        if (ferror(stdout))
            rc = mm_err_set(err, MM_EIO, "-: write error: %s", strerror(errno));
        o->f = NULL;
        return rc;
    }
    if (o->f)
        close_stream(o);
    if (o->file.werr && o->file.name)
        rc = mm_err_set(err, MM_EIO, "%s: write error: %s", o->file.name, strerror(o->file.werr));
    mm_cli_out_abort(o);
    return rc;
}
