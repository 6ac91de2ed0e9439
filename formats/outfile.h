/* formats/outfile.h — where an output file's bytes go, shared by the text
 * writers of the CLI (molmorph/cli.c) and the image writers (viz/image.cpp).
 *
 * The rules, for a path the user names:
 *  - nothing there, or a regular file: the bytes go to a temporary file
 *    beside it, renamed onto it once complete, so a failed run leaves the old
 *    file (or nothing).  A replaced file keeps its mode (and, as far as we
 *    may, its owner); a new one gets 0666 less the umask.
 *  - a symbolic link: the same, applied to the file it points to (a dangling
 *    link's target is created); the link stays.
 *  - a character or block device, a FIFO or a socket: the bytes are written
 *    to it directly (no temporary, no rename), and every write error comes
 *    back (a full device gives ENOSPC).
 *  - a directory: an error.
 * Messages name the path as given: "PATH: write error: REASON".
 *
 * Hooks let the caller hear of every temporary file (a signal handler can
 * then remove it) and take over the rename (several outputs renamed together
 * at the end).  This module keeps no state of its own and never prints.
 *
 * Ownership: mm_outfile_open fills a caller-owned mm_outfile; exactly one of
 * mm_outfile_commit or mm_outfile_discard releases what it holds.
 */
#ifndef MM_FORMATS_OUTFILE_H
#define MM_FORMATS_OUTFILE_H

#include "core/api.h"

#include <signal.h>
#include <stddef.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_outfile_hooks {
    /* A temporary file now exists (called with the signals of
     * mm_outfile_signals blocked, so none can come between). */
    void (*created)(void *ctx, const char *tmp, const char *target);
    /* The finished temporary is ready: rename it onto target now or later.
     * NULL: mm_outfile_commit renames it itself. */
    int (*commit)(void *ctx, const char *tmp, const char *target, mm_err *err);
    /* The temporary was removed (discarded). */
    void (*removed)(void *ctx, const char *tmp);
    void *ctx;
} mm_outfile_hooks;

typedef struct mm_outfile {
    char *name;     /* the path as given, for messages */
    char *target;   /* the file written in the end (symbolic links resolved) */
    char *tmp;      /* the temporary beside target; NULL when writing directly */
    int fd;         /* open for writing on tmp or on the target; -1 once closed */
    int werr;       /* the first write error (errno), 0 if none */
    const mm_outfile_hooks *hooks;
} mm_outfile;

/* Opens path for writing by the rules above.  hidden: the temporary is
 * ".NAME.tmp-XXXXXX.EXT" (image writers look at the extension), else
 * "NAME.tmpXXXXXX".  hooks may be NULL.  A FIFO blocks until a reader opens
 * it, as for any writer. */
MM_API int mm_outfile_open(const char *path, int hidden, const mm_outfile_hooks *hooks,
                    mm_outfile *o, mm_err *err);

/* The name to write to by name (the temporary, or the target itself). */
MM_API const char *mm_outfile_path(const mm_outfile *o);

/* Writes all n bytes at the current position, retrying short writes.  The
 * first error is kept in o->werr and reported as "PATH: write error: ...". */
MM_API int mm_outfile_write(mm_outfile *o, const void *buf, size_t n, mm_err *err);

/* Flushes (fsync for a regular file) and closes, then renames the temporary
 * onto the target (or hands it to hooks->commit).  Any error so far (o->werr,
 * fsync, close, rename) fails it, removes the temporary and reports
 * "PATH: write error: REASON".  o is released in every case. */
MM_API int mm_outfile_commit(mm_outfile *o, mm_err *err);

/* Closes and removes the temporary (nothing is renamed); accepts a zeroed or
 * released o. */
MM_API void mm_outfile_discard(mm_outfile *o);

/* The signals the CLI cleans up after (SIGINT, SIGTERM, SIGHUP, SIGPIPE):
 * a static array of *n signal numbers, so that this header needs no POSIX
 * types. */
MM_API const int *mm_outfile_signals(size_t *n);

/* Holds those signals off for the calling thread (hold = 1), keeping the old
 * mask in *saved, or puts *saved back (hold = 0).  saved points to a
 * sigset_t the caller owns (void * keeps POSIX types out of this header). */
MM_API void mm_outfile_hold_signals(int hold, void *saved);

#ifdef __cplusplus
}
#endif

#endif
