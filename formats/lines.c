#include "formats/lines.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "core/alloc.h"

struct mm_lines {
    gzFile gz;
    char *name;
    char *buf;
    size_t cap;
    size_t lineno;
    size_t bpos, blen;
    int started;        /* the first block has been read (and a BOM skipped) */
    char blk[1 << 15];
};

static int open_fd(const char *path, int *fd, mm_err *err)
{
    struct stat st;
    if (strcmp(path, "-") == 0) {
        *fd = dup(STDIN_FILENO);
    } else {
        *fd = open(path, O_RDONLY);
    }
    if (*fd < 0)
        return mm_err_set(err, MM_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (fstat(*fd, &st) == 0 && S_ISDIR(st.st_mode)) {
        close(*fd);
        return mm_err_set(err, MM_EIO, "%s: is a directory, not a structure file", path);
    }
    return MM_OK;
}

int mm_lines_open(const char *path, mm_lines **out, mm_err *err)
{
    int fd = -1;
    mm_lines *r = calloc(1, sizeof *r);
    if (!r)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int rc = open_fd(path, &fd, err);
    if (rc)
        goto fail;
    r->name = strdup(path);
    r->cap = 4096;
    r->buf = mm_alloc_array(r->cap, 1);
    if (!r->name || !r->buf) {
        close(fd);
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    r->gz = gzdopen(fd, "rb");
    if (!r->gz) {
        close(fd);
        rc = mm_err_set(err, MM_EIO, "%s: cannot open for reading", path);
        goto fail;
    }
    gzbuffer(r->gz, 1 << 15);
    *out = r;
    return MM_OK;
fail:
    mm_lines_close(r);
    return rc;
}

/* Refills the block buffer; returns bytes read, 0 at the end, -1 on a
 * stream error.  gzread waits for a whole block (or the end), so a UTF-8
 * byte-order mark at the start of the input is always in the first block;
 * it is skipped there, so no reader sees it glued to its first record. */
static int refill(mm_lines *r)
{
    int n = gzread(r->gz, r->blk, (unsigned)sizeof r->blk);
    r->bpos = 0;
    r->blen = n > 0 ? (size_t)n : 0;
    if (!r->started && r->blen >= 3 && memcmp(r->blk, "\xEF\xBB\xBF", 3) == 0)
        r->bpos = 3;
    r->started = 1;
    if (n > 0 && r->bpos == r->blen)
        return refill(r);
    if (n == 0) {
        /* zlib reports a gzip stream cut short only through gzerror. */
        int zerr = Z_OK;
        gzerror(r->gz, &zerr);
        if (zerr != Z_OK)
            return -1;
    }
    return n;
}

int mm_lines_peek(mm_lines *r, const char **data, size_t *len, mm_err *err)
{
    if (!r->started && refill(r) < 0) {
        int zerr;
        const char *msg = gzerror(r->gz, &zerr);
        return mm_err_set(err, MM_EPARSE, "%s:1: corrupt or truncated compressed data (%s)",
                          r->name, msg);
    }
    *data = r->blk + r->bpos;
    *len = r->blen - r->bpos;
    return MM_OK;
}

/* Copies the next raw line (without '\n') into r->buf.  Returns its length,
 * or RAW_END, RAW_ZERR, RAW_NOMEM, RAW_NUL, RAW_LONG. */
enum { RAW_END = -1, RAW_ZERR = -2, RAW_NOMEM = -3, RAW_NUL = -4, RAW_LONG = -5 };

static long read_raw(mm_lines *r)
{
    size_t len = 0;
    int any = 0;
    for (;;) {
        if (r->bpos == r->blen) {
            int n = refill(r);
            if (n < 0)
                return RAW_ZERR;
            if (n == 0)
                return any ? (long)len : RAW_END;
        }
        any = 1;
        const char *start = r->blk + r->bpos;
        size_t avail = r->blen - r->bpos;
        const char *nl = memchr(start, '\n', avail);
        size_t take = nl ? (size_t)(nl - start) : avail;
        if (memchr(start, '\0', take))
            return RAW_NUL;
        if (len + take > MM_LINES_MAX)
            return RAW_LONG;
        if (len + take + 1 > r->cap) {
            size_t nc = r->cap;
            while (len + take + 1 > nc)
                nc *= 2;
            char *nb = mm_realloc_array(r->buf, nc, 1);
            if (!nb)
                return RAW_NOMEM;
            r->buf = nb;
            r->cap = nc;
        }
        memcpy(r->buf + len, start, take);
        len += take;
        r->bpos += take + (nl ? 1 : 0);
        if (nl)
            return (long)len;
    }
}

int mm_lines_next(mm_lines *r, const char **line, size_t *len, mm_err *err)
{
    long n = read_raw(r);
    if (n == RAW_ZERR) {
        int zerr;
        const char *msg = gzerror(r->gz, &zerr);
        return mm_err_set(err, MM_EPARSE, "%s:%zu: corrupt or truncated compressed data (%s)",
                          r->name, r->lineno + 1, msg);
    }
    if (n == RAW_NOMEM)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (n == RAW_NUL)
        return mm_err_set(err, MM_EPARSE, "%s:%zu: binary data (NUL byte) in a text file",
                          r->name, r->lineno + 1);
    if (n == RAW_LONG)
        return mm_err_set(err, MM_EPARSE, "%s:%zu: line longer than %d bytes (1 MiB); not a "
                          "text structure file", r->name, r->lineno + 1, MM_LINES_MAX);
    if (n == RAW_END)
        return MM_EEMPTY;
    r->lineno++;
    size_t m = (size_t)n;
    if (m && r->buf[m - 1] == '\r')
        m--;
    r->buf[m] = '\0';
    *line = r->buf;
    *len = m;
    return MM_OK;
}

size_t mm_lines_number(const mm_lines *r)
{
    return r->lineno;
}

const char *mm_lines_name(const mm_lines *r)
{
    return r->name;
}

void mm_lines_close(mm_lines *r)
{
    if (!r)
        return;
    if (r->gz)
        gzclose(r->gz);
    free(r->name);
    free(r->buf);
    free(r);
}
