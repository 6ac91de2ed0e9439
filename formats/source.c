#include "formats/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/alloc.h"
#include "formats/dcd.h"
#include "formats/lines.h"
#include "formats/read.h"

enum { SRC_MODELS, SRC_DCD, SRC_LIST };

struct mm_source {
    int kind;
    mm_mol *mol;        /* the models, or the DCD's topology */
    mm_dcd *dcd;
    char **files;       /* SRC_LIST */
    size_t nfiles;
    char *format;
    char *name;         /* the first input path, for labels */
    size_t nframes;
    int no_unwrap;
    unsigned char *model_done;  /* SRC_MODELS: models already unwrapped in place */
    mm_pbc_stats pbc;
    int stretch_checked;
    char *stretched;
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

static int open_dcd(mm_source *s, const char *path, const char *top, mm_err *err)
{
    if (!top)
        return mm_err_set(err, MM_EINVAL, "%s: a DCD trajectory needs its topology (--top FILE.pdb)",
                          path);
    int rc = mm_read(top, NULL, &s->mol, err);
    if (!rc)
        rc = mm_dcd_open(path, &s->dcd, err);
    if (rc)
        return rc;
    if (mm_dcd_natoms(s->dcd) != s->mol->models[0].count)
        return mm_err_set(err, MM_EINVAL, "%s: %zu atoms per frame, but the topology %s has %zu",
                          path, mm_dcd_natoms(s->dcd), top, s->mol->models[0].count);
    s->kind = SRC_DCD;
    s->nframes = mm_dcd_nframes(s->dcd);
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
    } else if (npaths == 1 && mm_source_is_dcd(paths[0])) {
        rc = open_dcd(s, paths[0], top, err);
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
    return s->dcd ? mm_dcd_warning(s->dcd) : NULL;
}

int mm_source_fixed_atoms(const mm_source *s)
{
    return s->kind != SRC_LIST;
}

static int dcd_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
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
    if ((rc = mm_dcd_read_frame(s->dcd, k, xyz, f->cell, err)) == MM_OK)
        for (size_t i = 0; i < m->natoms; i++)
            memcpy(m->atoms[i].xyz, xyz + 3 * i, 3 * sizeof *xyz);
    free(xyz);
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    f->mol = f->owned = m;
    f->model = 1;
    f->has_cell = mm_dcd_has_cell(s->dcd);
    return MM_OK;
}

void mm_source_set_unwrap(mm_source *s, int on)
{
    s->no_unwrap = !on;
}

void mm_source_pbc_stats(const mm_source *s, mm_pbc_stats *st)
{
    *st = s->pbc;
}

const char *mm_source_stretched(const mm_source *s)
{
    return s->stretched;
}

/* Without a box, the first frame's stretched bonds become the warning. */
static int check_stretched(mm_source *s, const mm_frame *f, mm_err *err)
{
    char msg[800];
    s->stretch_checked = 1;
    if (!mm_pbc_stretched_warning(f->mol, f->model, msg, sizeof msg))
        return MM_OK;
    if (!(s->stretched = strdup(msg)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    return MM_OK;
}

/* Makes the frame's molecules whole in its box; a frame lent from the
 * source's own models is unwrapped in place, once. */
static int unwrap_frame(mm_source *s, mm_frame *f, mm_err *err)
{
    if (!f->has_cell && f->mol->has_cell) {
        memcpy(f->cell, f->mol->cell, sizeof f->cell);
        f->has_cell = 1;
    }
    mm_pbc_box box;
    if (!f->has_cell || !mm_pbc_box_from_cell(f->cell, &box))
        return s->stretch_checked ? MM_OK : check_stretched(s, f, err);
    if (s->no_unwrap)
        return MM_OK;
    if (f->owned)
        return mm_pbc_unwrap_model(f->owned, f->model, f->cell, &s->pbc, err);
    if (f->mol != s->mol)
        return MM_OK;
    if (!s->model_done && !(s->model_done = calloc(s->mol->nmodels, 1)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (s->model_done[f->model - 1])
        return MM_OK;
    s->model_done[f->model - 1] = 1;
    return mm_pbc_unwrap_model(s->mol, f->model, f->cell, &s->pbc, err);
}

int mm_source_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    int rc = MM_OK;
    memset(f, 0, sizeof *f);
    if (k >= s->nframes)
        return mm_err_set(err, MM_EINVAL, "no frame %zu (the input has %zu)", k + 1, s->nframes);
    if (s->kind == SRC_MODELS) {
        f->mol = s->mol;
        f->model = (int)k + 1;
        snprintf(f->label, sizeof f->label, "%s#%zu", s->mol->source, k + 1);
    } else if (s->kind == SRC_DCD) {
        rc = dcd_frame(s, k, f, err);
        snprintf(f->label, sizeof f->label, "%s#%zu", s->name, k + 1);
    } else {
        mm_mol *m;
        if ((rc = mm_read(s->files[k], s->format, &m, err)) == MM_OK) {
            f->mol = f->owned = m;
            f->model = 1;
            snprintf(f->label, sizeof f->label, "%s", s->files[k]);
        }
    }
    if (!rc && (rc = unwrap_frame(s, f, err)))
        mm_frame_release(f);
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
    for (size_t i = 0; i < s->nfiles; i++)
        free(s->files[i]);
    free(s->files);
    free(s->format);
    free(s->name);
    free(s->model_done);
    free(s->stretched);
    free(s);
}
