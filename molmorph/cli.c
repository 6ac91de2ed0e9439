#define _GNU_SOURCE /* fopencookie */
#include "molmorph/cli.h"

#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/elements.h"
#include "formats/read.h"
#include "formats/source.h"

int mm_cli_exit_code(int status)
{
    switch (status) {
    case MM_OK:
        return MM_EXIT_OK;
    case MM_EIO:
    case MM_EPARSE:
    case MM_EEMPTY:
    case MM_EINVAL:
    case MM_EUNSUP:
        return MM_EXIT_INPUT;
    default:
        return MM_EXIT_INTERNAL;
    }
}

int mm_cli_fail(const char *cmd, const mm_err *err)
{
    fprintf(stderr, "molmorph %s: %s\n", cmd, err->msg[0] ? err->msg : mm_err_name(err->code));
    return mm_cli_exit_code(err->code ? err->code : MM_EINTERNAL);
}

int mm_cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "molmorph %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'molmorph %s --help')\n", cmd);
    return MM_EXIT_USAGE;
}

int mm_cli_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

int mm_cli_int(const char *s, long lo, long hi, int *v)
{
    char *end;
    errno = 0;
    long d = strtol(s, &end, 10);
    if (end == s || *end || errno || d < lo || d > hi)
        return -1;
    *v = (int)d;
    return 0;
}

void mm_input_opts_default(mm_input_opts *o)
{
    memset(o, 0, sizeof *o);
    mm_policy_default(&o->policy);
}

int mm_input_option(const char *cmd, int opt, const char *arg, mm_input_opts *o)
{
    switch (opt) {
    case 'P':
        if (mm_cli_double(arg, &o->policy.probe) || o->policy.probe < 0 || o->policy.probe > 10)
            return mm_cli_usage(cmd, "--probe needs a radius in Å from 0 to 10, not '%s'", arg), -1;
        return 1;
    case 'M':
        if (mm_cli_int(arg, 1, 1000000, &o->policy.model))
            return mm_cli_usage(cmd, "--model needs a model number from 1, not '%s'", arg), -1;
        return 1;
    case 'C':
        o->policy.chains = arg;
        return 1;
    case 'W':
        o->policy.keep_water = 1;
        return 1;
    case 'H':
        o->policy.keep_hydrogens = 1;
        return 1;
    case 'F':
        if (strcmp(arg, "pdb") && strcmp(arg, "xyz") && strcmp(arg, "xyzr"))
            return mm_cli_usage(cmd, "--format is pdb, xyz or xyzr, not '%s'", arg), -1;
        o->format = arg;
        return 1;
    case 'q':
        o->quiet = 1;
        return 1;
    case 'T':
        o->top = arg;
        return 1;
    case 'K':
        if (mm_cli_int(arg, 1, 100000000, &o->frame))
            return mm_cli_usage(cmd, "--frame needs a frame number from 1, not '%s'", arg), -1;
        return 1;
    default:
        return 0;
    }
}

int mm_cli_source_open(const char *cmd, const char *const *paths, size_t npaths,
                       const mm_input_opts *o, mm_source **src, mm_err *err)
{
    int rc = mm_source_open(paths, npaths, o->top, o->format, src, err);
    const char *w = rc ? NULL : mm_source_warning(*src);
    if (w && !o->quiet)
        fprintf(stderr, "molmorph %s: warning: %s: %s\n", cmd, paths[0], w);
    return rc;
}

/* The molecule to use: the file itself, or one frame of it when --frame or
 * a DCD asks for that; *model is then the frame's model. */
static int load_frame(const char *cmd, const char *path, const mm_input_opts *o, mm_mol **m,
                      int *model, mm_err *err)
{
    if (!o->frame && !mm_source_is_dcd(path))
        return mm_read(path, o->format, m, err);
    mm_source *src;
    mm_frame f;
    int rc = mm_cli_source_open(cmd, &path, 1, o, &src, err);
    if (rc)
        return rc;
    rc = mm_source_frame(src, (size_t)(o->frame ? o->frame - 1 : 0), &f, err);
    if (!rc && !f.owned)
        rc = mm_mol_copy_model(f.mol, f.model, m, err);
    else if (!rc) {
        *m = f.owned;
        f.owned = NULL;
    }
    *model = 1;
    mm_frame_release(&f);
    mm_source_free(src);
    return rc;
}

int mm_cli_load(const char *cmd, const char *path, const mm_input_opts *o, mm_mol **mol,
                mm_selection **sel, mm_spheres **sph)
{
    mm_err err;
    mm_mol *m = NULL;
    mm_selection *s = NULL;
    mm_spheres *sp = NULL;
    char missing[256];
    mm_policy policy = o->policy;
    mm_err_clear(&err);
    int rc = load_frame(cmd, path, o, &m, &policy.model, &err);
    if (!rc)
        rc = mm_select(m, &policy, &s, &err);
    if (!rc && sph)
        rc = mm_select_spheres(m, s, o->policy.probe, &sp, missing, sizeof missing, &err);
    if (rc) {
        mm_selection_free(s);
        mm_mol_free(m);
        return mm_cli_fail(cmd, &err);
    }
    if (sph && missing[0] && !o->quiet)
        fprintf(stderr, "molmorph %s: warning: %s: no Bondi radius for %s; using %.2f Å\n", cmd,
                path, missing, MM_DEFAULT_RADIUS);
    *mol = m;
    if (sel)
        *sel = s;
    else
        mm_selection_free(s);
    if (sph)
        *sph = sp;
    return MM_EXIT_OK;
}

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

static void on_signal(int sig)
{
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
    sigset_t block, saved;
    mm_outfile_signals(&block);
    pthread_sigmask(SIG_BLOCK, &block, &saved);
    tmp_slot *s;
    while (code == MM_EXIT_OK && (s = next_ready())) {
        if (rename(s->tmp, s->target) != 0) {
            fprintf(stderr, "molmorph %s: %s: write error: %s\n", cmd, s->target,
                    strerror(errno));
            code = MM_EXIT_INPUT;
        } else
            __atomic_store_n(&s->used, 0, __ATOMIC_SEQ_CST);
    }
    remove_all();
    pthread_sigmask(SIG_SETMASK, &saved, NULL);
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
    sigset_t block, saved;
    mm_outfile_signals(&block);
    pthread_sigmask(SIG_BLOCK, &block, &saved);
#pragma omp parallel num_threads(want)
    {
    }
    pthread_sigmask(SIG_SETMASK, &saved, NULL);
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

int mm_out_open(const char *path, mm_out *o, mm_err *err)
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
static void close_stream(mm_out *o)
{
    int bad = ferror(o->f) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad && !o->file.werr)
        o->file.werr = EIO;
}

int mm_out_commit(mm_out *o, mm_err *err)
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

void mm_out_abort(mm_out *o)
{
    if (o->f && o->f != stdout)
        fclose(o->f);
    o->f = NULL;
    mm_outfile_discard(&o->file);
}

int mm_out_done(mm_out *o, int rc, mm_err *err)
{
    if (!rc)
        return mm_out_commit(o, err);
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
    mm_out_abort(o);
    return rc;
}
