#include "formats/outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

const int *mm_outfile_signals(size_t *n)
{
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
    *n = sizeof sigs / sizeof sigs[0];
    return sigs;
}

void mm_outfile_hold_signals(int hold, void *saved)
{
    if (!hold) {
        pthread_sigmask(SIG_SETMASK, (const sigset_t *)saved, NULL);
        return;
    }
    size_t n;
    const int *sigs = mm_outfile_signals(&n);
    sigset_t set;
    sigemptyset(&set);
    for (size_t i = 0; i < n; i++)
        sigaddset(&set, sigs[i]);
    pthread_sigmask(SIG_BLOCK, &set, (sigset_t *)saved);
}

/* Follows symbolic links from path to the file they name (which need not
 * exist); *st is that file's status when *exists. */
static int resolve(const char *path, char **out, struct stat *st, int *exists, mm_err *err)
{
    char cur[PATH_MAX], link[PATH_MAX];
    if (snprintf(cur, sizeof cur, "%s", path) >= (int)sizeof cur)
        return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(ENAMETOOLONG));
    for (int hops = 0; hops < 40; hops++) {
        if (lstat(cur, st) != 0) {
            if (errno != ENOENT)
                return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(errno));
            *exists = 0;
            return (*out = strdup(cur)) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
        }
        if (!S_ISLNK(st->st_mode)) {
            *exists = 1;
            return (*out = strdup(cur)) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
        }
        ssize_t n = readlink(cur, link, sizeof link - 1);
        if (n < 0)
            return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(errno));
        link[n] = '\0';
        /* A relative link is relative to the folder holding the link. */
        char *slash = strrchr(cur, '/');
        if (link[0] != '/' && slash) {
            slash[1] = '\0';
            if (strlen(cur) + strlen(link) >= sizeof cur)
                return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path,
                                  strerror(ENAMETOOLONG));
            strcat(cur, link);
        } else
            memcpy(cur, link, (size_t)n + 1);
    }
    return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(ELOOP));
}

/* The temporary's template beside target; *suffix gets the length of what
 * follows the XXXXXX. */
static char *tmp_template(const char *target, int hidden, int *suffix)
{
    size_t n = strlen(target) + 32;
    char *t = malloc(n);
    if (!t)
        return NULL;
    *suffix = 0;
    if (!hidden) {
        snprintf(t, n, "%s.tmpXXXXXX", target);
        return t;
    }
    const char *slash = strrchr(target, '/');
    const char *base = slash ? slash + 1 : target;
    const char *dot = strrchr(base, '.');
    const char *ext = dot && dot != base ? dot : "";
    *suffix = (int)strlen(ext);
    snprintf(t, n, "%.*s.%s.tmp-XXXXXX%s", (int)(base - target), target, base, ext);
    return t;
}

/* Creates the temporary with the mode (and owner) the file it replaces has,
 * or the mode a new file gets; hooks hear of it before any signal can. */
static int make_tmp(mm_outfile *o, int hidden, const struct stat *old, int exists, mm_err *err)
{
    int suffix;
    if (!(o->tmp = tmp_template(o->target, hidden, &suffix)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    sigset_t saved;
    mm_outfile_hold_signals(1, &saved);
    o->fd = mkstemps(o->tmp, suffix);
    int e = errno;
    if (o->fd >= 0 && o->hooks && o->hooks->created)
        o->hooks->created(o->hooks->ctx, o->tmp, o->target);
    mm_outfile_hold_signals(0, &saved);
    if (o->fd < 0) {
        free(o->tmp);
        o->tmp = NULL;
        return mm_err_set(err, MM_EIO, "%s: cannot create: %s", o->name, strerror(e));
    }
    if (exists) {
        if (old->st_uid != geteuid() || old->st_gid != getegid())
            (void)!fchown(o->fd, old->st_uid, old->st_gid);
        fchmod(o->fd, old->st_mode & 07777);
    } else {
        mode_t mask = umask(0);
        umask(mask);
        fchmod(o->fd, 0666 & ~mask);
    }
    return MM_OK;
}

int mm_outfile_open(const char *path, int hidden, const mm_outfile_hooks *hooks,
                    mm_outfile *o, mm_err *err)
{
    struct stat st;
    int exists = 0;
    memset(o, 0, sizeof *o);
    o->fd = -1;
    o->hooks = hooks;
    if (!(o->name = strdup(path)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int rc = resolve(path, &o->target, &st, &exists, err);
    if (!rc && exists && S_ISDIR(st.st_mode))
        rc = mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(EISDIR));
    else if (!rc && exists && !S_ISREG(st.st_mode)) {
        /* A device, FIFO or socket: the user wants the bytes to go there. */
        o->fd = open(o->target, O_WRONLY | O_NOCTTY | O_CLOEXEC);
        if (o->fd < 0)
            rc = mm_err_set(err, MM_EIO, "%s: cannot open: %s", path, strerror(errno));
    } else if (!rc)
        rc = make_tmp(o, hidden, &st, exists, err);
    if (rc)
        mm_outfile_discard(o);
    return rc;
}

const char *mm_outfile_path(const mm_outfile *o)
{
    return o->tmp ? o->tmp : o->target;
}

int mm_outfile_write(mm_outfile *o, const void *buf, size_t n, mm_err *err)
{
    const char *p = buf;
    while (n && !o->werr) {
        ssize_t k = write(o->fd, p, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            o->werr = k < 0 ? errno : EIO;
        else {
            p += k;
            n -= (size_t)k;
        }
    }
    return o->werr ? mm_err_set(err, MM_EIO, "%s: write error: %s", o->name, strerror(o->werr))
                   : MM_OK;
}

/* fsync of a regular file, so the rename never exposes a name whose data is
 * not on disk; devices and FIFOs may refuse it, which is no error. */
static int flush_close(mm_outfile *o)
{
    struct stat st;
    if (!o->werr && fstat(o->fd, &st) == 0 && S_ISREG(st.st_mode) && fsync(o->fd) != 0)
        o->werr = errno;
    if (close(o->fd) != 0 && !o->werr && errno != EINTR)
        o->werr = errno;
    o->fd = -1;
    return o->werr;
}

static void release(mm_outfile *o)
{
    free(o->name);
    free(o->target);
    free(o->tmp);
    memset(o, 0, sizeof *o);
    o->fd = -1;
}

int mm_outfile_commit(mm_outfile *o, mm_err *err)
{
    if (o->fd >= 0 && flush_close(o)) {
        int rc = mm_err_set(err, MM_EIO, "%s: write error: %s", o->name, strerror(o->werr));
        mm_outfile_discard(o);
        return rc;
    }
    int rc = MM_OK;
    if (o->tmp && o->hooks && o->hooks->commit)
        rc = o->hooks->commit(o->hooks->ctx, o->tmp, o->target, err);
    else if (o->tmp && rename(o->tmp, o->target) != 0)
        rc = mm_err_set(err, MM_EIO, "%s: write error: %s", o->name, strerror(errno));
    if (rc) {
        mm_outfile_discard(o);
        return rc;
    }
    release(o);
    return MM_OK;
}

void mm_outfile_discard(mm_outfile *o)
{
    if (o->fd >= 0)
        close(o->fd);
    if (o->tmp) {
        unlink(o->tmp);
        if (o->hooks && o->hooks->removed)
            o->hooks->removed(o->hooks->ctx, o->tmp);
    }
    release(o);
}
