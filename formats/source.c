#include "formats/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/alloc.h"
#include "formats/dcd.h"
#include "formats/lines.h"
#include "formats/read.h"
#include "formats/trr.h"
#include "formats/xtc.h"

enum { SRC_MODELS, SRC_DCD, SRC_XTC, SRC_TRR, SRC_LIST };

struct mm_source {
    int kind;
    mm_mol *mol;        /* the models, or the trajectory's topology */
    mm_dcd *dcd;
    mm_xtc *xtc;
    mm_trr *trr;
    size_t *trr_frames; /* the TRR frames that hold coordinates */
    char **files;       /* SRC_LIST */
    size_t nfiles;
    char *format;
    char *name;         /* the first input path, for labels */
    size_t nframes;
};

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

int mm_source_is_dcd(const char *path)
{
    return has_ext(path, ".dcd");
}

int mm_source_is_trajectory(const char *path)
{
    return has_ext(path, ".dcd") || has_ext(path, ".xtc") || has_ext(path, ".trr");
}

const char *mm_source_trajectory_format(const mm_source *s)
{
    return s->kind == SRC_DCD ? "DCD" : s->kind == SRC_XTC ? "XTC"
         : s->kind == SRC_TRR ? "TRR" : NULL;
}

static int add_file(mm_source *s, const char *dir, const char *name, mm_err *err)
{
    char **nf = mm_realloc_array(s->files, s->nfiles + 1, sizeof *nf);
    if (!nf)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    s->files = nf;
    size_t n = strlen(dir) + strlen(name) + 2;
    if (!(s->files[s->nfiles] = mm_alloc_array(n, 1)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    snprintf(s->files[s->nfiles], n, "%s%s%s", dir, *dir ? "/" : "", name);
    s->nfiles++;
    return MM_OK;
}

/* A list file: one path per line, relative to the list's folder; blank
 * lines and lines starting with '#' are skipped. */
static int read_list(mm_source *s, const char *path, mm_err *err)
{
    mm_lines *r;
    const char *line;
    size_t len;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        dir[0] = '\0';
    int rc = mm_lines_open(path, &r, err);
    if (rc)
        return rc;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        while (*line == ' ' || *line == '\t')
            line++;
        if (!*line || *line == '#')
            continue;
        char name[4096];
        snprintf(name, sizeof name, "%s", line);
        for (size_t k = strlen(name); k && (name[k - 1] == ' ' || name[k - 1] == '\t');)
            name[--k] = '\0';
        if ((rc = add_file(s, name[0] == '/' ? "" : dir, name, err)))
            break;
    }
    mm_lines_close(r);
    if (rc == MM_EEMPTY && s->nfiles == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: the list names no files", path);
    return rc == MM_EEMPTY ? MM_OK : rc;
}

/* The TRR frames with coordinates, in order. */
static int index_trr(mm_source *s, mm_err *err)
{
    size_t n = mm_trr_nframes(s->trr);
    if (!(s->trr_frames = mm_alloc_array(n, sizeof *s->trr_frames)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < n; k++)
        if (mm_trr_frame_flags(s->trr, k) & MM_TRR_X)
            s->trr_frames[s->nframes++] = k;
    return MM_OK;
}

static int open_reader(mm_source *s, const char *path, size_t *natoms, mm_err *err)
{
    int rc;
    if (has_ext(path, ".xtc")) {
        s->kind = SRC_XTC;
        if ((rc = mm_xtc_open(path, &s->xtc, err)))
            return rc;
        *natoms = mm_xtc_natoms(s->xtc);
        s->nframes = mm_xtc_nframes(s->xtc);
    } else if (has_ext(path, ".trr")) {
        s->kind = SRC_TRR;
        if ((rc = mm_trr_open(path, &s->trr, err)) || (rc = index_trr(s, err)))
            return rc;
        *natoms = mm_trr_natoms(s->trr);
    } else {
        s->kind = SRC_DCD;
        if ((rc = mm_dcd_open(path, &s->dcd, err)))
            return rc;
        *natoms = mm_dcd_natoms(s->dcd);
        s->nframes = mm_dcd_nframes(s->dcd);
    }
    return MM_OK;
}

static int open_trajectory(mm_source *s, const char *path, const char *top, mm_err *err)
{
    size_t natoms = 0;
    if (!top)
        return mm_err_set(err, MM_EINVAL, "%s: %s trajectory needs its topology (--top "
                          "FILE.pdb)", path, has_ext(path, ".xtc") ? "an XTC"
                          : has_ext(path, ".trr") ? "a TRR" : "a DCD");
    int rc = mm_read(top, NULL, &s->mol, err);
    if (!rc)
        rc = open_reader(s, path, &natoms, err);
    if (rc)
        return rc;
    if (natoms != s->mol->models[0].count)
        return mm_err_set(err, MM_EINVAL, "%s: %zu atoms per frame, but the topology %s has %zu",
                          path, natoms, top, s->mol->models[0].count);
    return MM_OK;
}

int mm_source_open(const char *const *paths, size_t npaths, const char *top,
                   const char *format, mm_source **out, mm_err *err)
{
    int rc = MM_OK;
    mm_source *s = calloc(1, sizeof *s);
    if (!s || (format && !(s->format = strdup(format))) || (npaths && !(s->name = strdup(paths[0])))) {
        mm_source_free(s);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (npaths == 0) {
        rc = mm_err_set(err, MM_EINVAL, "no input");
    } else if (npaths == 1 && mm_source_is_trajectory(paths[0])) {
        rc = open_trajectory(s, paths[0], top, err);
    } else if (npaths == 1 && (has_ext(paths[0], ".txt") || has_ext(paths[0], ".list"))) {
        s->kind = SRC_LIST;
        rc = read_list(s, paths[0], err);
        s->nframes = s->nfiles;
    } else if (npaths == 1) {
        s->kind = SRC_MODELS;
        rc = mm_read(paths[0], format, &s->mol, err);
        if (!rc)
            s->nframes = s->mol->nmodels;
    } else {
        s->kind = SRC_LIST;
        for (size_t i = 0; i < npaths && !rc; i++)
            rc = add_file(s, "", paths[i], err);
        s->nframes = s->nfiles;
    }
    if (rc) {
        mm_source_free(s);
        return rc;
    }
    *out = s;
    return MM_OK;
}

size_t mm_source_nframes(const mm_source *s)
{
    return s->nframes;
}

const char *mm_source_warning(const mm_source *s)
{
    return s->dcd ? mm_dcd_warning(s->dcd) : s->xtc ? mm_xtc_warning(s->xtc)
         : s->trr ? mm_trr_warning(s->trr) : NULL;
}

int mm_source_fixed_atoms(const mm_source *s)
{
    return s->kind != SRC_LIST;
}

/* Reads trajectory frame k's coordinates and what the format tells of it. */
static int read_coords(mm_source *s, size_t k, double *xyz, mm_frame *f, mm_err *err)
{
    mm_traj_meta meta;
    int rc;
    f->step = (long)k;
    if (s->kind == SRC_DCD) {
        if ((rc = mm_dcd_read_frame(s->dcd, k, xyz, f->cell, err)))
            return rc;
        f->has_cell = mm_dcd_has_cell(s->dcd) && f->cell[0] > 0.0;
        return MM_OK;
    }
    rc = s->kind == SRC_XTC ? mm_xtc_read_frame(s->xtc, k, xyz, &meta, err)
                            : mm_trr_read_frame(s->trr, s->trr_frames[k], xyz, NULL, NULL, &meta,
                                                err);
    if (rc)
        return rc;
    memcpy(f->cell, meta.cell, sizeof f->cell);
    f->has_cell = meta.has_cell;
    f->time_ps = meta.time_ps;
    f->has_time = 1;
    f->step = meta.step;
    return MM_OK;
}

static int trajectory_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    mm_mol *m;
    int rc = mm_mol_copy_model(s->mol, 1, &m, err);
    if (rc)
        return rc;
    double *xyz = mm_alloc_array(m->natoms, 3 * sizeof *xyz);
    if (!xyz) {
        mm_mol_free(m);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if ((rc = read_coords(s, k, xyz, f, err)) == MM_OK)
        for (size_t i = 0; i < m->natoms; i++)
            memcpy(m->atoms[i].xyz, xyz + 3 * i, 3 * sizeof *xyz);
    free(xyz);
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    /* The molecule of an XTC or TRR frame carries the frame's box; a DCD
     * frame's molecule keeps its topology's CRYST1, as before (its cell is
     * in f->cell). */
    if (f->has_cell && s->kind != SRC_DCD) {
        memcpy(m->cell, f->cell, sizeof m->cell);
        m->has_cell = 1;
    }
    f->mol = f->owned = m;
    f->model = 1;
    return MM_OK;
}

int mm_source_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    int rc = MM_OK;
    memset(f, 0, sizeof *f);
    if (k >= s->nframes)
        return mm_err_set(err, MM_EINVAL, "no frame %zu (the input has %zu)", k + 1, s->nframes);
    f->step = (long)k;
    if (s->kind == SRC_MODELS) {
        f->mol = s->mol;
        f->model = (int)k + 1;
        snprintf(f->label, sizeof f->label, "%s#%zu", s->mol->source, k + 1);
        if (s->mol->has_cell) {
            memcpy(f->cell, s->mol->cell, sizeof f->cell);
            f->has_cell = 1;
        }
    } else if (s->kind != SRC_LIST) {
        rc = trajectory_frame(s, k, f, err);
        snprintf(f->label, sizeof f->label, "%s#%zu", s->name, k + 1);
    } else {
        mm_mol *m;
        if ((rc = mm_read(s->files[k], s->format, &m, err)) == MM_OK) {
            f->mol = f->owned = m;
            f->model = 1;
            snprintf(f->label, sizeof f->label, "%s", s->files[k]);
            if (m->has_cell) {
                memcpy(f->cell, m->cell, sizeof f->cell);
                f->has_cell = 1;
            }
        }
    }
    return rc;
}

void mm_frame_release(mm_frame *f)
{
    if (!f)
        return;
    mm_mol_free(f->owned);
    memset(f, 0, sizeof *f);
}

void mm_source_free(mm_source *s)
{
    if (!s)
        return;
    mm_mol_free(s->mol);
    mm_dcd_close(s->dcd);
    mm_xtc_close(s->xtc);
    mm_trr_close(s->trr);
    free(s->trr_frames);
    for (size_t i = 0; i < s->nfiles; i++)
        free(s->files[i]);
    free(s->files);
    free(s->format);
    free(s->name);
    free(s);
}
