#include "molmorph/track_out.h"

#ifdef _OPENMP
#include <omp.h>

#include "core/alloc.h"
#endif
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/pdb.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/report.h"

int mm_track_frame_keep(mm_track_frame *f, const mm_mol *m, const mm_selection *sel,
                        const char *label, mm_err *err)
{
    snprintf(f->label, sizeof f->label, "%s", label);
    f->lining = mm_calloc_array(f->topo->n_voids, sizeof *f->lining);
    if (!f->lining)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t v = 0; v < f->topo->n_voids; v++) {
        const mm_void_summary *s = &f->topo->voids[v];
        if (!(f->lining[v] = mm_alloc_array(s->n_lining, sizeof **f->lining)))
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        for (size_t i = 0; i < s->n_lining; i++)
            f->lining[v][i] = m->atoms[sel->atom[s->lining[i]]];
    }
    return MM_OK;
}

void mm_track_frame_free(mm_track_frame *f)
{
    if (!f)
        return;
    for (size_t v = 0; f->lining && f->topo && v < f->topo->n_voids; v++)
        free(f->lining[v]);
    free(f->lining);
    mm_frame_topo_free(f->topo);
    memset(f, 0, sizeof *f);
}

static int same_residue(const mm_atom *a, const mm_atom *b)
{
    return !strcmp(a->chain, b->chain) && a->resseq == b->resseq && a->icode == b->icode;
}

static int by_residue(const void *pa, const void *pb)
{
    const mm_atom *a = *(const mm_atom *const *)pa, *b = *(const mm_atom *const *)pb;
    int c = strcmp(a->chain, b->chain);
    if (!c)
        c = (a->resseq > b->resseq) - (a->resseq < b->resseq);
    if (!c)
        c = (a->icode > b->icode) - (a->icode < b->icode);
    return c;
}

/* The residues that line track t in any frame, ordered by chain and number. */
static json_t *track_residues(const mm_track_report *r, size_t t)
{
    size_t n = 0, cap = 64;
    const mm_atom **all = mm_alloc_array(cap, sizeof *all);
    for (size_t f = 0; all && f < r->nframes; f++)
        for (size_t v = 0; v < r->frames[f].topo->n_voids; v++) {
            const mm_void_summary *s = &r->frames[f].topo->voids[v];
            if (s->track != t)
                continue;
            for (size_t i = 0; i < s->n_lining; i++) {
                if (n == cap) {
                    const mm_atom **na = mm_realloc_array(all, cap, 2 * sizeof *na);
                    if (!na)
                        break;
                    all = na;
                    cap *= 2;
                }
                all[n++] = &r->frames[f].lining[v][i];
            }
        }
    json_t *res = json_array();
    if (!all)
        return res;
    qsort(all, n, sizeof *all, by_residue);
    for (size_t i = 0; i < n; i++) {
        if (i && same_residue(all[i - 1], all[i]))
            continue;
        char s[32];
        snprintf(s, sizeof s, "%s %d%s%s", all[i]->resname, all[i]->resseq,
                 all[i]->chain[0] ? ":" : "", all[i]->chain);
        json_array_append_new(res, json_string(s));
    }
    free(all);
    return res;
}

static json_t *events_json(const mm_track *t)
{
    json_t *ev = json_array();
    for (size_t e = 0; e < t->n_events; e++) {
        const mm_track_event *x = &t->events[e];
        json_t *o = json_pack("{s:i,s:s}", "frame", (int)x->frame + 1, "type",
                              mm_track_event_name(x->type));
        if (x->other != (size_t)-1)
            json_object_set_new(o, "other", json_integer((json_int_t)x->other + 1));
        json_array_append_new(ev, o);
    }
    return ev;
}

int mm_track_write_json(const mm_track_report *r, FILE *f)
{
    json_t *frames = json_array(), *tracks = json_array();
    for (size_t k = 0; k < r->nframes; k++) {
        const mm_frame_topo *t = r->frames[k].topo;
        json_t *voids = json_array();
        for (size_t v = 0; v < t->n_voids; v++)
            json_array_append_new(voids, mm_report_void_json(r->frames[k].lining[v], &t->voids[v],
                                                             (int)v + 1, (long)t->voids[v].track + 1));
        json_array_append_new(frames, json_pack("{s:i,s:s,s:[i,i,i],s:o}", "frame", (int)k + 1,
                                                "label", r->frames[k].label, "betti", (int)t->betti[0],
                                                (int)t->betti[1], (int)t->betti[2], "voids", voids));
    }
    for (size_t i = 0; i < r->tracks->n; i++) {
        const mm_track *t = &r->tracks->tracks[i];
        json_array_append_new(tracks, json_pack("{s:i,s:i,s:i,s:i,s:f,s:o,s:o}", "id", (int)i + 1,
            "first", (int)t->first + 1, "last", (int)t->last + 1, "frames_present",
            (int)t->n_present, "max_volume", t->max_volume, "events", events_json(t),
            "lining_residues", track_residues(r, i)));
    }
    json_t *o = json_pack("{s:s,s:f,s:f,s:i,s:o,s:o}", "source", r->source, "probe", r->probe,
                          "overlap", r->overlap, "frames_count", (int)r->nframes, "frames", frames,
                          "tracks", tracks);
    int rc = mm_report_dump(o, f);
    json_decref(o);
    return rc;
}

int mm_track_write_csv(const mm_track_report *r, FILE *f)
{
    char res[8192];
    fprintf(f, "frame,label,beta0,beta1,beta2,void,track,volume,area,clearance,x,y,z,atoms,"
               "lining_residues\n");
    for (size_t k = 0; k < r->nframes; k++) {
        const mm_frame_topo *t = r->frames[k].topo;
        for (size_t v = 0; v < t->n_voids; v++) {
            const mm_void_summary *s = &t->voids[v];
            mm_report_lining_residues(r->frames[k].lining[v], s, res, sizeof res);
            for (char *c = res; *c; c++)
                if (*c == ',')
                    *c = ';';
            fprintf(f, "%zu,\"%s\",%ld,%ld,%ld,%zu,%zu,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%zu,\"%s\"\n",
                    k + 1, r->frames[k].label, t->betti[0], t->betti[1], t->betti[2], v + 1,
                    s->track + 1, s->volume, s->area, s->clearance, s->centre[0], s->centre[1],
                    s->centre[2], s->n_lining, res);
        }
    }
    return ferror(f) ? -1 : 0;
}

int mm_track_write_text(const mm_track_report *r, FILE *f)
{
    long bmin[3] = {0, 0, 0}, bmax[3] = {0, 0, 0};
    for (size_t k = 0; k < r->nframes; k++)
        for (int b = 0; b < 3; b++) {
            long x = r->frames[k].topo->betti[b];
            bmin[b] = k == 0 || x < bmin[b] ? x : bmin[b];
            bmax[b] = k == 0 || x > bmax[b] ? x : bmax[b];
        }
    fprintf(f, "%s: %zu frames, probe %.2f Å, %zu void tracks\n", r->source, r->nframes,
            r->probe, r->tracks->n);
    fprintf(f, "beta0 %ld-%ld, beta1 %ld-%ld, beta2 %ld-%ld over the frames\n", bmin[0], bmax[0],
            bmin[1], bmax[1], bmin[2], bmax[2]);
    for (size_t i = 0; i < r->tracks->n; i++) {
        const mm_track *t = &r->tracks->tracks[i];
        json_t *res = track_residues(r, i);
        fprintf(f, "void %zu: frames %zu-%zu (present in %zu), max volume %.2f Å³, lined by ", i + 1,
                t->first + 1, t->last + 1, t->n_present, t->max_volume);
        size_t j;
        json_t *x;
        json_array_foreach(res, j, x)
        {
            if (j == 8) {
                fprintf(f, ", … (%zu residues)", json_array_size(res));
                break;
            }
            fprintf(f, "%s%s", j ? ", " : "", json_string_value(x));
        }
        json_decref(res);
        for (size_t e = 0; e < t->n_events; e++) {
            const mm_track_event *x2 = &t->events[e];
            if (x2->type == MM_EVENT_APPEARS && x2->frame == 0)
                continue;
            fprintf(f, "; %s", mm_track_event_name(x2->type));
            if (x2->other != (size_t)-1)
                fprintf(f, " %s void %zu", x2->type == MM_EVENT_SPLITS ? "into" :
                        x2->type == MM_EVENT_MERGES ? "into" : "from", x2->other + 1);
            fprintf(f, " at frame %zu", x2->frame + 1);
        }
        fprintf(f, "\n");
    }
    return ferror(f) ? -1 : 0;
}

/* One model per frame, one pseudo-atom per track: where the track's void is
 * in that frame (the largest, if it has several), or parked where it was
 * last seen with occupancy 0. */
int mm_track_write_pdb(const mm_track_report *r, FILE *f, mm_err *err)
{
    size_t nt = r->tracks->n;
    mm_atom *atoms = mm_calloc_array(nt, sizeof *atoms);
    double *best = mm_alloc_array(nt, sizeof *best);
    if (!atoms || !best) {
        free(atoms);
        free(best);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    double zero[3] = {0, 0, 0};
    for (size_t i = 0; i < nt; i++)
        mm_report_void_atom(&atoms[i], (int)i + 1, zero, 0, 0);
    int rc = MM_OK;
    for (size_t k = 0; k < r->nframes && !rc; k++) {
        const mm_frame_topo *t = r->frames[k].topo;
        for (size_t i = 0; i < nt; i++) {
            atoms[i].occupancy = 0;
            best[i] = -1;
        }
        for (size_t v = 0; v < t->n_voids; v++) {
            const mm_void_summary *s = &t->voids[v];
            if (s->volume <= best[s->track])
                continue;
            best[s->track] = s->volume;
            memcpy(atoms[s->track].xyz, s->centre, sizeof s->centre);
            atoms[s->track].bfactor = cbrt(3 * s->volume / (4 * M_PI));
            atoms[s->track].occupancy = 1;
        }
        fprintf(f, "MODEL     %4zu\n", k + 1);
        rc = mm_pdb_write_records(f, atoms, nt, NULL, err);
        fprintf(f, "ENDMDL\n");
    }
    fprintf(f, "END\n");
    free(atoms);
    free(best);
    return rc;
}

/* Charts the report with `molmorph plot` (the rendering plugin), through a
 * temporary JSON file. */
static int plot_report(const mm_track_report *rep, const char *png, mm_err *err)
{
    char tmp[] = "/tmp/molmorph-track-XXXXXX.json";
    int fd = mkstemps(tmp, 5);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        return mm_err_set(err, MM_EIO, "cannot create a temporary file for --plot");
    }
    int bad = mm_track_write_json(rep, f);
    bad |= fclose(f) != 0;
    char *argv[] = {"plot", tmp, "-o", (char *)png, NULL};
    int code = bad ? MM_EXIT_INTERNAL : mm_cmd_plot(4, argv);
    unlink(tmp);
    if (code)
        return mm_err_set(err, code == MM_EXIT_INPUT ? MM_EIO : MM_EINTERNAL,
                          "%s: the plot was not written", png);
    return MM_OK;
}

int mm_track_write_all(const mm_track_report *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err)
{
    mm_out out;
    int rc = MM_OK;
    if (pdbpath && !(rc = mm_out_open(pdbpath, &out, err))) {
        rc = mm_track_write_pdb(rep, out.f, err);
        rc = rc ? rc : mm_out_commit(&out, err);
        if (rc)
            mm_out_abort(&out);
    }
    if (!rc && !(rc = mm_out_open(outpath, &out, err))) {
        int bad = format == 'j' ? mm_track_write_json(rep, out.f)
                : format == 'c' ? mm_track_write_csv(rep, out.f) : mm_track_write_text(rep, out.f);
        rc = bad ? mm_err_set(err, MM_EIO, "%s: write error", outpath ? outpath : "-")
                 : mm_out_commit(&out, err);
        if (rc)
            mm_out_abort(&out);
    }
    if (!rc && plotpath)
        rc = plot_report(rep, plotpath, err);
    return rc;
}

/* The tracking report format implied by a file name: .json, .csv, else text. */
int mm_track_format_of(const char *path)
{
    size_t n = path ? strlen(path) : 0;
    if (n > 5 && !strcmp(path + n - 5, ".json"))
        return 'j';
    if (n > 4 && !strcmp(path + n - 4, ".csv"))
        return 'c';
    return 't';
}

int mm_track_analyze_frames(mm_spheres *const *sph, const uint64_t *const *keys, size_t n,
                            mm_track_frame *out, mm_err *err)
{
    int bad = 0;
    mm_err first;
#ifdef _OPENMP
    /* All cores unless the user says otherwise: OpenMP's default team can be
     * smaller than the machine. */
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int threads = getenv("OMP_NUM_THREADS") || cores < 1 ? omp_get_max_threads() : (int)cores;
#endif
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (long i = 0; i < (long)n; i++) {
        mm_err e;
        if (mm_track_analyze(sph[i], keys[i], &out[i].topo, &e) == MM_OK)
            continue;
#pragma omp critical
        if (!bad++)
            first = e;
    }
    return bad ? mm_err_set(err, first.code, "%s", first.msg) : MM_OK;
}

int mm_track_finish(mm_track_frame *frames, size_t nf, const char *name, double probe,
                    const mm_track_opts *to, const char *outpath, const char *pdbpath,
                    const char *plotpath, int format, mm_err *err)
{
    mm_frame_topo **topo = mm_alloc_array(nf, sizeof *topo);
    mm_tracks *tracks = NULL;
    int rc = topo ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < nf && !rc; k++)
        topo[k] = frames[k].topo;
    if (!rc)
        rc = mm_track_link(topo, nf, to, &tracks, err);
    if (!rc) {
        mm_track_report rep = {name, probe, to->overlap, nf, frames, tracks};
        rc = mm_track_write_all(&rep, outpath, pdbpath, plotpath, format, err);
    }
    for (size_t k = 0; k < nf; k++)
        mm_track_frame_free(&frames[k]);
    free(topo);
    mm_tracks_free(tracks);
    return rc;
}

int mm_track_spheres(mm_spheres *const *sph, size_t nf, const uint64_t *keys, const mm_mol *m,
                     const mm_selection *sel, const char *name, double probe,
                     const mm_track_opts *to, const char *outpath, const char *pdbpath, int format,
                     mm_err *err)
{
    mm_track_frame *frames = mm_calloc_array(nf, sizeof *frames);
    const uint64_t **same = mm_calloc_array(nf, sizeof *same);
    int rc = frames && same ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < nf; k++)
        same[k] = keys;
    if (!rc)
        rc = mm_track_analyze_frames(sph, same, nf, frames, err);
    for (size_t k = 0; k < nf && !rc; k++) {
        char label[64];
        snprintf(label, sizeof label, "frame %zu", k + 1);
        rc = mm_track_frame_keep(&frames[k], m, sel, label, err);
    }
    if (!rc)
        rc = mm_track_finish(frames, nf, name, probe, to, outpath, pdbpath, NULL, format, err);
    else
        for (size_t k = 0; frames && k < nf; k++)
            mm_track_frame_free(&frames[k]);
    free(frames);
    free(same);
    return rc;
}
