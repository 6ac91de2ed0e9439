#define _GNU_SOURCE /* fopencookie */
#include "formats/write.h"

#include <ctype.h>
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#include "core/alloc.h"
#include "formats/cif.h"
#include "formats/dcd.h"
#include "formats/pdb.h"
#include "formats/xtc.h"
#include "formats/xyz.h"

/* Every extension molmorph writes.  Longer extensions come before their
 * tails (".pdb.gz" is matched before anything ending in ".gz" could be). */
static const mm_write_format formats[] = {
    {".pdb", MM_WRITE_PDB, 0, "PDB"},
    {".pdb.gz", MM_WRITE_PDB, 1, "PDB (gzip)"},
    {".cif", MM_WRITE_CIF, 0, "mmCIF"},
    {".cif.gz", MM_WRITE_CIF, 1, "mmCIF (gzip)"},
    {".mmcif", MM_WRITE_CIF, 0, "mmCIF"},
    {".mmcif.gz", MM_WRITE_CIF, 1, "mmCIF (gzip)"},
    {".xyz", MM_WRITE_XYZ, 0, "XYZ"},
    {".dcd", MM_WRITE_DCD, 0, "DCD"},
    {".xtc", MM_WRITE_XTC, 0, "XTC"},
    {".json", MM_WRITE_JSON, 0, "JSON"},
    {".csv", MM_WRITE_CSV, 0, "CSV"},
    {".txt", MM_WRITE_TEXT, 0, "text"},
    {".xyzr", MM_WRITE_XYZR, 0, "xyzr"},
};
#define NFORMATS (sizeof formats / sizeof *formats)

static int ends_with_ci(const char *s, size_t n, const char *ext)
{
    size_t k = strlen(ext);
    if (n <= k)
        return 0;
    for (size_t i = 0; i < k; i++)
        if (tolower((unsigned char)s[n - k + i]) != ext[i])
            return 0;
    return 1;
}

void mm_write_extensions(unsigned accept, char *buf, size_t size)
{
    size_t used = 0;
    if (size)
        buf[0] = '\0';
    for (size_t i = 0; i < NFORMATS && size; i++) {
        if (!(accept & MM_WRITE_BIT(formats[i].kind)))
            continue;
        int n = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", formats[i].ext);
        if (n < 0 || (size_t)n >= size - used)
            break;
        used += (size_t)n;
    }
}

int mm_write_format_of(const char *path, unsigned accept, mm_write_kind deflt,
                       const char *what, const mm_write_format **fmt, mm_err *err)
{
    const mm_write_format *best = NULL;
    size_t n = path ? strlen(path) : 0;
    for (size_t i = 0; i < NFORMATS; i++) {
        int hit = path && strcmp(path, "-") ? ends_with_ci(path, n, formats[i].ext)
                                            : formats[i].kind == deflt && !formats[i].gzip;
        if (hit && (!best || strlen(formats[i].ext) > strlen(best->ext)))
            best = &formats[i];
    }
    struct stat st;
    if (!best && path && stat(path, &st) == 0 && !S_ISREG(st.st_mode))
        for (size_t i = 0; i < NFORMATS && !best; i++)
            if (formats[i].kind == deflt && !formats[i].gzip)
                best = &formats[i];  /* a device, FIFO (or a directory, which
                                   * opening refuses): the command's format */
    if (best && (accept & MM_WRITE_BIT(best->kind))) {
        *fmt = best;
        return MM_OK;
    }
    char list[256];
    mm_write_extensions(accept, list, sizeof list);
    const char *dot = path ? strrchr(path, '.') : NULL;
    if (dot && strchr(dot, '/'))
        dot = NULL;
    return mm_err_set(err, MM_EINVAL, "%s: cannot write %s%s%s (%s writes %s)", path ? path : "-",
                      dot ? "'" : "a file without an extension", dot ? dot : "", dot ? "'" : "",
                      what, list);
}

int mm_write_topology_path(const char *path, char *buf, size_t size, mm_err *err)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - path) : strlen(path);
    if (stem + 5 > size)
        return mm_err_set(err, MM_EINVAL, "%s: name too long", path);
    memcpy(buf, path, stem);
    memcpy(buf + stem, ".pdb", 5);
    return MM_OK;
}

/* Where a writer's bytes go: a stdio stream over the output file
 * (formats/outfile.h), deflated on the way for gzip, or stdout. */
typedef struct sink {
    mm_outfile file;
    FILE *f;
    int to_stdout, gzip, zerr;
    z_stream z;
} sink;

/* Deflates n bytes (flush: Z_NO_FLUSH or Z_FINISH) into the file. */
static int deflate_out(sink *s, const char *buf, size_t n, int flush)
{
    unsigned char out[1 << 15];
    mm_err e;
    s->z.next_in = (unsigned char *)(uintptr_t)buf;
    s->z.avail_in = (uInt)n;
    int zr;
    do {
        s->z.next_out = out;
        s->z.avail_out = sizeof out;
        zr = deflate(&s->z, flush);
        if (zr == Z_STREAM_ERROR)
            return -1;
        size_t have = sizeof out - s->z.avail_out;
        if (have && mm_outfile_write(&s->file, out, have, &e))
            return -1;
    } while (s->z.avail_out == 0 || (flush == Z_FINISH && zr != Z_STREAM_END));
    return 0;
}

static ssize_t sink_write(void *cookie, const char *buf, size_t n)
{
    sink *s = cookie;
    mm_err e;
    if (s->gzip) {
        /* stdio hands over at most its buffer (64 KiB), which fits a uInt */
        if (deflate_out(s, buf, n, Z_NO_FLUSH))
            return s->zerr = 1, 0;
        return (ssize_t)n;
    }
    return mm_outfile_write(&s->file, buf, n, &e) == MM_OK ? (ssize_t)n : 0;
}

static int sink_open(const char *path, int gzip, const mm_outfile_hooks *hooks, sink *s,
                     mm_err *err)
{
    memset(s, 0, sizeof *s);
    s->file.fd = -1;
    if (!path || !strcmp(path, "-")) {
        if (gzip)
            return mm_err_set(err, MM_EINVAL, "-: gzip output needs a file name");
        s->f = stdout;
        s->to_stdout = 1;
        return MM_OK;
    }
    int rc = mm_outfile_open(path, 0, hooks, &s->file, err);
    if (rc)
        return rc;
    if (gzip && deflateInit2(&s->z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        mm_outfile_discard(&s->file);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    s->gzip = gzip;
    cookie_io_functions_t io = {NULL, sink_write, NULL, NULL};
    if (!(s->f = fopencookie(s, "w", io))) {
        if (gzip)
            deflateEnd(&s->z);
        mm_outfile_discard(&s->file);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    setvbuf(s->f, NULL, _IOFBF, 1 << 16);
    return MM_OK;
}

/* Flushes the stream without closing it (a DCD patches its header after). */
static int sink_flush(sink *s)
{
    return fflush(s->f) != 0 || ferror(s->f) || s->zerr ? -1 : 0;
}

/* Ends the stream; commits when rc is 0, else removes the file.  The
 * message of a write error names the path and its reason. */
static int sink_close(sink *s, int rc, mm_err *err)
{
    if (s->to_stdout) {
        if (!rc && (fflush(stdout) != 0 || ferror(stdout)))
            rc = mm_err_set(err, MM_EIO, "-: write error: %s", strerror(errno));
        return rc;
    }
    int bad = sink_flush(s);
    bad |= fclose(s->f) != 0;
    if (s->gzip) {
        if (!bad && !rc)
            bad |= deflate_out(s, NULL, 0, Z_FINISH);
        deflateEnd(&s->z);
    }
    /* A write error says where and why, whatever the writer said. */
    if ((bad && !rc) || s->file.werr) {
        int e = s->file.werr ? s->file.werr : EIO;
        rc = mm_err_set(err, MM_EIO, "%s: write error: %s", s->file.name, strerror(e));
    }
    if (rc) {
        mm_outfile_discard(&s->file);
        return rc;
    }
    return mm_outfile_commit(&s->file, err);
}

struct mm_write_file {
    sink s;
};

int mm_write_file_open(const char *path, const mm_write_format *fmt,
                       const mm_outfile_hooks *hooks, mm_write_file **out, FILE **f, mm_err *err)
{
    mm_write_file *w = calloc(1, sizeof *w);
    if (!w)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int rc = sink_open(path, fmt ? fmt->gzip : 0, hooks, &w->s, err);
    if (rc) {
        free(w);
        return rc;
    }
    *f = w->s.f;
    *out = w;
    return MM_OK;
}

int mm_write_file_close(mm_write_file *w, int rc, mm_err *err)
{
    if (!w)
        return rc;
    rc = sink_close(&w->s, rc, err);
    free(w);
    return rc;
}

struct mm_write_traj {
    const mm_write_format *fmt;
    const mm_atom *atoms;
    size_t natoms, frames, nframes_hint;
    mm_write_traj_opts opts;
    const mm_outfile_hooks *hooks;
    char *top_path;     /* DCD/XTC: the topology beside it */
    sink out, top;
    mm_cif_writer *cif; /* mmCIF: the atom_site loop, begun with the first frame */
    mm_xtc_writer *xtc; /* XTC: begun with the first frame */
    int top_open, failed;
};

static int topology_frame(mm_write_traj *w, const double *xyz, mm_err *err)
{
    int rc = sink_open(w->top_path, 0, w->hooks, &w->top, err);
    if (rc)
        return rc;
    w->top_open = 1;
    fprintf(w->top.f, "%-80s\n", "REMARK   topology of a molmorph trajectory (coordinates: "
                                 "frame 1)");
    rc = mm_pdb_write_frame(w->top.f, w->atoms, w->natoms, xyz, NULL, 0, err);
    return rc ? rc : mm_pdb_write_end(w->top.f, err);
}

static int frame_pdb(mm_write_traj *w, const double *xyz, const double *b, mm_err *err)
{
    int models = w->opts.always_models || w->nframes_hint != 1;
    return mm_pdb_write_frame(w->out.f, w->atoms, w->natoms, xyz, b, models ? w->frames + 1 : 0,
                              err);
}

static int frame_xyz(mm_write_traj *w, const double *xyz, mm_err *err)
{
    return mm_xyz_write_frame(w->out.f, w->atoms, w->natoms, xyz, w->opts.comment,
                              w->nframes_hint != 1 ? w->frames + 1 : 0, err);
}

/* mmCIF: one model of the atom_site loop per frame. */
static int frame_cif(mm_write_traj *w, const double *xyz, const double *b, mm_err *err)
{
    int rc = MM_OK;
    if (!w->cif)
        rc = mm_cif_write_begin(w->out.f, w->out.to_stdout ? NULL : w->out.file.name, w->atoms,
                                w->natoms, &w->cif, err);
    return rc ? rc : mm_cif_write_model(w->cif, xyz, b, err);
}

/* The DCD header goes with the first frame, with the frame count given at
 * open; mm_write_traj_close patches it when the count differs. */
static int frame_dcd(mm_write_traj *w, const double *xyz, mm_err *err)
{
    int rc = MM_OK;
    if (w->frames == 0) {
        rc = mm_dcd_write_header(w->out.f, w->natoms, w->nframes_hint, 0, 0, err);
        if (!rc)
            rc = topology_frame(w, xyz, err);
    }
    return rc ? rc : mm_dcd_write_frame(w->out.f, w->natoms, xyz, NULL, 0, err);
}

/* XTC: frame k at step k and time k ps (a morph has no simulation time),
 * its topology beside it with the first frame. */
static int frame_xtc(mm_write_traj *w, const double *xyz, mm_err *err)
{
    int rc = MM_OK;
    if (!w->xtc) {
        rc = mm_xtc_writer_begin(w->out.f, w->out.file.name, w->natoms, 1000.0, &w->xtc, err);
        if (!rc)
            rc = topology_frame(w, xyz, err);
    }
    mm_traj_meta meta;
    memset(&meta, 0, sizeof meta);
    meta.step = (long)w->frames;
    meta.time_ps = (double)w->frames;
    return rc ? rc : mm_xtc_writer_frame(w->xtc, xyz, &meta, err);
}

int mm_write_traj_open(const char *path, const mm_write_format *fmt, const mm_atom *atoms,
                       size_t natoms, const mm_write_traj_opts *opts,
                       const mm_outfile_hooks *hooks, mm_write_traj **out, mm_err *err)
{
    int binary = fmt->kind == MM_WRITE_DCD || fmt->kind == MM_WRITE_XTC;
    if (fmt->kind != MM_WRITE_PDB && fmt->kind != MM_WRITE_XYZ && fmt->kind != MM_WRITE_CIF
        && !binary)
        return mm_err_set(err, MM_EINVAL, "%s: %s is not a trajectory format", path, fmt->name);
    if (binary && (!path || !strcmp(path, "-")))
        return mm_err_set(err, MM_EINVAL, "-: %s needs a file name (its topology goes beside it)",
                          fmt->name);
    if (fmt->kind == MM_WRITE_PDB && mm_pdb_check_models(opts->nframes, err))
        return MM_EINVAL;
    mm_write_traj *w = calloc(1, sizeof *w);
    if (!w)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    w->fmt = fmt;
    w->atoms = atoms;
    w->natoms = natoms;
    w->nframes_hint = opts->nframes;
    w->opts = *opts;
    w->hooks = hooks;
    int rc = MM_OK;
    if (binary) {
        size_t n = strlen(path) + 8;
        if (!(w->top_path = malloc(n)))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        else
            rc = mm_write_topology_path(path, w->top_path, n, err);
    }
    if (!rc)
        rc = sink_open(path, fmt->gzip, hooks, &w->out, err);
    if (rc) {
        free(w->top_path);
        free(w);
        return rc;
    }
    *out = w;
    return MM_OK;
}

int mm_write_traj_frame(mm_write_traj *w, const double *xyz, const double *bfactor, mm_err *err)
{
    if (w->failed)
        return mm_err_set(err, MM_EINVAL, "%s: frame after a failed one", w->out.file.name);
    const double *p = xyz;
    double *own = NULL;
    if (!p) {
        if (!(own = mm_alloc_array(3 * (w->natoms ? w->natoms : 1), sizeof *own)))
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        for (size_t i = 0; i < w->natoms; i++)
            memcpy(own + 3 * i, w->atoms[i].xyz, sizeof w->atoms[i].xyz);
        p = own;
    }
    int rc;
    switch (w->fmt->kind) {
    case MM_WRITE_PDB: rc = frame_pdb(w, p, bfactor, err); break;
    case MM_WRITE_XYZ: rc = frame_xyz(w, p, err); break;
    case MM_WRITE_DCD: rc = frame_dcd(w, p, err); break;
    case MM_WRITE_CIF: rc = frame_cif(w, p, bfactor, err); break;
    case MM_WRITE_XTC: rc = frame_xtc(w, p, err); break;
    default:
        rc = mm_err_set(err, MM_EINVAL, "%s is not a trajectory format", w->fmt->name);
    }
    free(own);
    if (rc)
        w->failed = 1;
    else
        w->frames++;
    return rc;
}

/* The DCD's header, patched when the frame count given at open was wrong
 * and the file can be rewritten (a regular file, not a pipe). */
static int finish_dcd(mm_write_traj *w, mm_err *err)
{
    if (w->frames == 0)
        return mm_err_set(err, MM_EINVAL, "%s: a DCD needs at least one frame", w->out.file.name);
    if (w->frames == w->nframes_hint || !w->out.file.tmp)
        return MM_OK;
    if (sink_flush(&w->out))
        return mm_err_set(err, MM_EIO, "%s: write error: %s", w->out.file.name,
                          strerror(w->out.file.werr ? w->out.file.werr : EIO));
    return mm_dcd_write_nframes(w->out.file.fd, w->frames, 0, err);
}

int mm_write_traj_close(mm_write_traj *w, mm_err *err)
{
    if (!w)
        return MM_OK;
    int rc = w->failed ? mm_err_set(err, MM_EINVAL, "%s: incomplete", w->out.file.name) : MM_OK;
    if (!rc && w->fmt->kind == MM_WRITE_PDB)
        rc = mm_pdb_write_end(w->out.f, err);
    if (!rc && w->fmt->kind == MM_WRITE_DCD)
        rc = finish_dcd(w, err);
    if (w->cif) {
        mm_err scratch;
        int end = mm_cif_write_end(w->cif, rc ? &scratch : err);
        rc = rc ? rc : end;
    }
    if (w->xtc) {
        mm_err scratch;
        int end = mm_xtc_writer_close(w->xtc, rc ? &scratch : err);
        rc = rc ? rc : end;
    } else if (!rc && w->fmt->kind == MM_WRITE_XTC) {
        rc = mm_err_set(err, MM_EINVAL, "%s: an XTC needs at least one frame", w->out.file.name);
    }
    rc = sink_close(&w->out, rc, err);
    if (w->top_open)
        rc = sink_close(&w->top, rc, err);
    free(w->top_path);
    free(w);
    return rc;
}

void mm_write_traj_discard(mm_write_traj *w)
{
    if (!w)
        return;
    mm_err e;
    if (w->cif)
        mm_cif_write_end(w->cif, &e);
    if (w->xtc)
        mm_xtc_writer_close(w->xtc, &e);
    sink_close(&w->out, MM_EINVAL, &e);
    if (w->top_open)
        sink_close(&w->top, MM_EINVAL, &e);
    free(w->top_path);
    free(w);
}
