#include "formats/report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/cif.h"
#include "formats/pdb.h"

/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlongs,
 * no surrogates, nothing above U+10FFFF), or 0 when s does not start one. */
static size_t utf8_seq(const unsigned char *s)
{
    unsigned c = s[0];
    size_t n = c < 0x80 ? 1 : (c >= 0xC2 && c <= 0xDF) ? 2 : (c >= 0xE0 && c <= 0xEF) ? 3
             : (c >= 0xF0 && c <= 0xF4) ? 4 : 0;
    for (size_t k = 1; k < n; k++)
        if ((s[k] & 0xC0) != 0x80)
            return 0;
    if ((c == 0xE0 && s[1] < 0xA0) || (c == 0xED && s[1] > 0x9F) || (c == 0xF0 && s[1] < 0x90)
        || (c == 0xF4 && s[1] > 0x8F))
        return 0;
    return n;
}

json_t *mm_report_text(const char *s)
{
    if (!s)
        return json_string("");
    size_t len = strlen(s), used = 0;
    char *buf = mm_alloc_array(len + 1, 3);
    if (!buf)
        return NULL;
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        size_t n = utf8_seq(p);
        if (n) {
            memcpy(buf + used, p, n);
            used += n;
            p += n;
        } else {
            memcpy(buf + used, "\xEF\xBF\xBD", 3);
            used += 3;
            p++;
        }
    }
    json_t *j = json_stringn_nocheck(buf, used);
    free(buf);
    return j;
}

/* "RES 56D:A": name, number, insertion code (when there is one) and chain
 * (when there is one); returns what snprintf returns. */
static int residue_label(char *buf, size_t size, const char *sep, const mm_atom *a)
{
    char ic[2] = {a->icode != ' ' ? a->icode : '\0', '\0'};
    return snprintf(buf, size, "%s%s %d%s%s%s", sep, a->resname, a->resseq, ic,
                    a->chain[0] ? ":" : "", a->chain);
}

void mm_report_lining_residues(const mm_atom *lining, const mm_void_summary *v, char *buf,
                               size_t size)
{
    const mm_atom *prev = NULL;
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < v->n_lining && used + 1 < size; i++) {
        const mm_atom *a = &lining[i];
        if (prev && !strcmp(prev->chain, a->chain) && prev->resseq == a->resseq
            && prev->icode == a->icode)
            continue;
        int n = residue_label(buf + used, size - used, used ? ", " : "", a);
        used += n > 0 ? (size_t)n : 0;
        prev = a;
    }
}

/* A void's JSON; models: also the volume and area of both models, named
 * (sa_*: the probe centre's space, as "volume" and "area"; ms_*: the space
 * the probe sweeps). */
static json_t *void_json(const mm_atom *lining, const mm_void_summary *v, int id, long track,
                         int models)
{
    json_t *atoms = json_array(), *res = json_array();
    const mm_atom *prev = NULL;
    for (size_t i = 0; i < v->n_lining; i++) {
        const mm_atom *a = &lining[i];
        char ic[2] = {a->icode != ' ' ? a->icode : '\0', '\0'};
        json_array_append_new(atoms, json_pack("{s:o,s:o,s:i,s:o,s:o,s:i}", "chain",
                                               mm_report_text(a->chain), "resname",
                                               mm_report_text(a->resname), "resseq", a->resseq,
                                               "icode", mm_report_text(ic), "name",
                                               mm_report_text(a->name), "serial", a->serial));
        if (!prev || strcmp(prev->chain, a->chain) || prev->resseq != a->resseq
            || prev->icode != a->icode) {
            char r[48];
            residue_label(r, sizeof r, "", a);
            json_array_append_new(res, mm_report_text(r));
        }
        prev = a;
    }
    json_t *o = json_pack("{s:i}", "id", id);
    if (track >= 0)
        json_object_set_new(o, "track", json_integer(track));
    json_object_set_new(o, "volume", json_real(v->volume));
    json_object_set_new(o, "area", json_real(v->area));
    if (models) {
        json_object_set_new(o, "sa_volume", json_real(v->volume));
        json_object_set_new(o, "sa_area", json_real(v->area));
        json_object_set_new(o, "ms_volume", json_real(v->ms_volume));
        json_object_set_new(o, "ms_area", json_real(v->ms_area));
    }
    json_object_set_new(o, "clearance", json_real(v->clearance));
    json_object_set_new(o, "center", json_pack("[f,f,f]", v->centre[0], v->centre[1], v->centre[2]));
    json_object_set_new(o, "atoms", atoms);
    json_object_set_new(o, "lining_residues", res);
    return o;
}

json_t *mm_report_void_json(const mm_atom *lining, const mm_void_summary *v, int id, long track)
{
    return void_json(lining, v, id, track, 0);
}

void mm_report_void_atom(mm_atom *a, int id, const double *centre, double radius, double occ)
{
    memset(a, 0, sizeof *a);
    a->serial = 0;
    snprintf(a->name, sizeof a->name, "VOI");
    snprintf(a->name_raw, sizeof a->name_raw, " VOI");
    snprintf(a->resname, sizeof a->resname, "VOI");
    snprintf(a->chain, sizeof a->chain, "V");
    snprintf(a->element, sizeof a->element, "X");
    a->altloc = a->icode = ' ';
    a->hetatm = 1;
    a->resseq = id;
    memcpy(a->xyz, centre, sizeof a->xyz);
    a->occupancy = occ;
    a->bfactor = radius;
}

int mm_report_dump(json_t *o, FILE *f)
{
    return json_dumpf(o, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8)) == 0
        && fputc('\n', f) != EOF ? 0 : -1;
}

static double equal_volume_radius(double v)
{
    return cbrt(3.0 * v / (4.0 * M_PI));
}

/* What the voids report counted, in a chemist's words. */
static void counted_line(FILE *f, double probe, size_t n)
{
    if (probe > 0)
        fprintf(f, "voids that hold a %g Å probe: %zu\n", probe, n);
    else
        fprintf(f, "voids in the union of the atom spheres (probe 0): %zu\n", n);
}

int mm_report_voids_write_text(FILE *f, const char *path, const mm_tracking_frame *tf,
                                double probe)
{
    char res[4096];
    const mm_frame_topo *t = tf->topo;
    counted_line(f, probe, t->n_voids);
    fprintf(f, "%s: %zu spheres, probe %.2f Å\n", path, t->n_spheres, probe);
    fprintf(f, "betti: b0 %ld (components), b1 %ld (tunnels), b2 %ld (voids)\n", t->betti[0],
            t->betti[1], t->betti[2]);
    if (t->n_voids)
        fprintf(f, "SA: solvent-accessible, the space of the probe's centre; MS: molecular "
                   "surface, the space the probe sweeps\n"
                   "void  SA vol Å³  SA area Å²  MS vol Å³  MS area Å²  clearance Å  centre"
                   "                      lining residues\n");
    for (size_t v = 0; v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        mm_report_lining_residues(tf->lining[v], s, res, sizeof res);
        fprintf(f, "%4zu  %9.2f  %10.2f  %9.2f  %10.2f  %11.2f  (%7.2f, %7.2f, %7.2f)  %s\n",
                v + 1, s->volume, s->area, s->ms_volume, s->ms_area, s->clearance, s->centre[0],
                s->centre[1], s->centre[2], res);
    }
    return ferror(f) ? -1 : 0;
}

json_t *mm_report_pbc_json(const mm_pbc_stats *st)
{
    return json_pack("{s:I,s:I,s:I}", "molecules", (json_int_t)st->molecules, "atoms",
                     (json_int_t)st->atoms, "frames", (json_int_t)st->frames);
}

json_t *mm_report_voids_json(const char *path, const mm_tracking_frame *tf, double probe)
{
    const mm_frame_topo *t = tf->topo;
    json_t *voids = json_array();
    for (size_t v = 0; v < t->n_voids; v++)
        json_array_append_new(voids, void_json(tf->lining[v], &t->voids[v], (int)v + 1, -1, 1));
    return json_pack("{s:o,s:i,s:f,s:[i,i,i],s:o}", "file", mm_report_text(path), "atoms", (int)t->n_spheres,
                     "probe", probe, "betti", (int)t->betti[0], (int)t->betti[1],
                     (int)t->betti[2], "voids", voids);
}

/* The voids' structure output, as PDB or (cif) as mmCIF. */
static int write_voids(FILE *f, int cif, const mm_mol *m, const mm_selection *sel,
                       const mm_frame_topo *t, mm_err *err)
{
    size_t n = sel->n + t->n_voids;
    mm_atom *atoms = mm_alloc_array(n, sizeof *atoms);
    if (!atoms)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int top = 0;
    for (size_t i = 0; i < sel->n; i++) {
        atoms[i] = m->atoms[sel->atom[i]];
        top = atoms[i].serial > top ? atoms[i].serial : top;
    }
    for (size_t v = 0; v < t->n_voids; v++) {
        mm_report_void_atom(&atoms[sel->n + v], (int)v + 1, t->voids[v].centre,
                            equal_volume_radius(t->voids[v].volume), 1.0);
        atoms[sel->n + v].serial = top + (int)v + 1;
    }
    int rc = cif ? mm_cif_write(f, m->source, atoms, n, NULL, NULL, 1, err)
                 : mm_pdb_write(f, atoms, n, NULL, 1, 0, err);
    free(atoms);
    return rc;
}

int mm_report_voids_write_pdb(FILE *f, const mm_mol *m, const mm_selection *sel,
                              const mm_frame_topo *t, mm_err *err)
{
    return write_voids(f, 0, m, sel, t, err);
}

int mm_report_voids_write_cif(FILE *f, const mm_mol *m, const mm_selection *sel,
                              const mm_frame_topo *t, mm_err *err)
{
    return write_voids(f, 1, m, sel, t, err);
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
static json_t *track_residues(const mm_tracking_result *r, size_t t)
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
                    const mm_atom **na = mm_realloc_array(all, 2 * cap, sizeof *na);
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
        char s[48];
        residue_label(s, sizeof s, "", all[i]);
        json_array_append_new(res, mm_report_text(s));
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

json_t *mm_report_tracking_json(const mm_tracking_result *r)
{
    json_t *frames = json_array(), *tracks = json_array();
    for (size_t k = 0; k < r->nframes; k++) {
        const mm_frame_topo *t = r->frames[k].topo;
        json_t *voids = json_array();
        for (size_t v = 0; v < t->n_voids; v++)
            json_array_append_new(voids, mm_report_void_json(r->frames[k].lining[v], &t->voids[v],
                                                             (int)v + 1, (long)t->voids[v].track + 1));
        json_t *fr = json_pack("{s:i,s:o}", "frame", (int)k + 1, "label",
                               mm_report_text(r->frames[k].label));
        if (r->frames[k].has_time)
            json_object_set_new(fr, "time_ps", json_real(r->frames[k].time_ps));
        json_object_set_new(fr, "betti", json_pack("[i,i,i]", (int)t->betti[0], (int)t->betti[1],
                                                   (int)t->betti[2]));
        json_object_set_new(fr, "voids", voids);
        json_array_append_new(frames, fr);
    }
    for (size_t i = 0; i < r->tracks->n; i++) {
        const mm_track *t = &r->tracks->tracks[i];
        json_array_append_new(tracks, json_pack("{s:i,s:i,s:i,s:i,s:f,s:o,s:o}", "id", (int)i + 1,
            "first", (int)t->first + 1, "last", (int)t->last + 1, "frames_present",
            (int)t->n_present, "max_volume", t->max_volume, "events", events_json(t),
            "lining_residues", track_residues(r, i)));
    }
    json_t *o = json_pack("{s:o,s:f,s:f,s:i,s:o,s:o}", "source", mm_report_text(r->source), "probe", r->probe,
                          "overlap", r->overlap, "frames_count", (int)r->nframes, "frames", frames,
                          "tracks", tracks);
    return o;
}

int mm_report_tracking_write_json(const mm_tracking_result *r, FILE *f)
{
    json_t *o = mm_report_tracking_json(r);
    int rc = o ? mm_report_dump(o, f) : -1;
    json_decref(o);
    return rc;
}

/* One CSV field in double quotes, an embedded quote doubled (RFC 4180). */
static void csv_field(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

int mm_report_tracking_write_csv(const mm_tracking_result *r, FILE *f)
{
    char res[8192];
    int timed = 0;
    for (size_t k = 0; k < r->nframes; k++)
        timed |= r->frames[k].has_time;
    /* time_ps, the last column, only for inputs that record times. */
    fprintf(f, "frame,label,beta0,beta1,beta2,void,track,volume,area,clearance,x,y,z,atoms,"
               "lining_residues%s\n", timed ? ",time_ps" : "");
    for (size_t k = 0; k < r->nframes; k++) {
        const mm_frame_topo *t = r->frames[k].topo;
        for (size_t v = 0; v < t->n_voids; v++) {
            const mm_void_summary *s = &t->voids[v];
            mm_report_lining_residues(r->frames[k].lining[v], s, res, sizeof res);
            for (char *c = res; *c; c++)
                if (*c == ',')
                    *c = ';';
            fprintf(f, "%zu,", k + 1);
            csv_field(f, r->frames[k].label);
            fprintf(f, ",%ld,%ld,%ld,%zu,%zu,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%zu,", t->betti[0],
                    t->betti[1], t->betti[2], v + 1, s->track + 1, s->volume, s->area,
                    s->clearance, s->centre[0], s->centre[1], s->centre[2], s->n_lining);
            csv_field(f, res);
            if (timed && r->frames[k].has_time)
                fprintf(f, ",%.10g", r->frames[k].time_ps);
            else if (timed)
                fputc(',', f);
            fputc('\n', f);
        }
    }
    return ferror(f) ? -1 : 0;
}

int mm_report_tracking_write_text(const mm_tracking_result *r, FILE *f)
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

/* One model per frame, as PDB or (cif) as mmCIF. */
static int write_tracks(const mm_tracking_result *r, FILE *f, int cif, mm_err *err)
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
    mm_cif_writer *w = NULL;
    int rc = cif ? mm_cif_write_begin(f, r->source, atoms, nt, &w, err) : MM_OK;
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
        rc = cif ? mm_cif_write_model(w, NULL, NULL, err)
                 : mm_pdb_write_frame(f, atoms, nt, NULL, NULL, k + 1, err);
    }
    if (cif && w) {
        mm_err scratch;
        int end = mm_cif_write_end(w, rc ? &scratch : err);
        rc = rc ? rc : end;
    } else if (!rc) {
        rc = mm_pdb_write_end(f, err);
    }
    free(atoms);
    free(best);
    return rc;
}

int mm_report_tracking_write_pdb(const mm_tracking_result *r, FILE *f, mm_err *err)
{
    return write_tracks(r, f, 0, err);
}

int mm_report_tracking_write_cif(const mm_tracking_result *r, FILE *f, mm_err *err)
{
    return write_tracks(r, f, 1, err);
}

static json_t *matrix_json(const double *R)
{
    return json_pack("[[f,f,f],[f,f,f],[f,f,f]]", R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7],
                     R[8]);
}

static json_t *match_json(const mm_match_result *r)
{
    json_t *m = json_pack("{s:s,s:o,s:I}", "mode", mm_match_mode_name(r->mode), "why", mm_report_text(r->why),
                          "symmetric_swaps", (json_int_t)r->symmetric_swaps);
    if (r->mode == MM_MATCH_SEQUENCE)
        json_object_set_new(m, "sequence", json_pack("{s:i,s:f,s:f}", "residues_aligned",
                            (int)r->residues_aligned, "coverage", r->seq_coverage, "identity",
                            r->seq_identity));
    if (r->mode == MM_MATCH_SHAPE)
        json_object_set_new(m, "overlap", json_real(r->overlap));
    return m;
}

/* "progressive": the start level, A's spheres there, and every frame's
 * level index in frame order. */
static json_t *progressive_json(const mm_geomorph_result *g)
{
    json_t *levels = json_array();
    for (size_t f = 0; f < g->frames; f++)
        json_array_append_new(levels, json_integer((json_int_t)g->level[f]));
    return json_pack("{s:i,s:i,s:o}", "start_level", (int)g->start_level, "start_spheres",
                     (int)g->start_spheres, "levels", levels);
}

/* One frame's quality (core/quality.h's row) as an object. */
static json_t *quality_row_json(const mm_quality_row *q)
{
    json_t *o = json_pack("{s:I,s:f,s:I,s:I,s:I}", "clashes", (json_int_t)q->clashes,
                          "closest", q->closest, "ca_breaks", (json_int_t)q->ca_breaks,
                          "peptide_breaks", (json_int_t)q->peptide_breaks,
                          "chirality_inversions", (json_int_t)q->chirality_inversions);
    json_object_set_new(o, "omega_max", json_real(q->omega_max));
    json_object_set_new(o, "omega_beyond_ends", json_real(q->omega_beyond));
    json_object_set_new(o, "angle_mean_deviation", json_real(q->angle_mean_dev));
    json_object_set_new(o, "angles_off_10", json_integer((json_int_t)q->angles_off10));
    json_object_set_new(o, "tau_outliers", json_integer((json_int_t)q->tau_outliers));
    json_object_set_new(o, "rama_disallowed", json_real(q->rama_disallowed));
    json_object_set_new(o, "max_bond_deviation", json_real(q->max_bond_dev));
    json_object_set_new(o, "restore_rmsd", json_real(q->restore_rmsd));
    return o;
}

static json_t *quality_path_json(const mm_quality_row *rows, const mm_quality_row *worst,
                                 size_t frames)
{
    json_t *list = json_array();
    for (size_t f = 0; f < frames; f++)
        json_array_append_new(list, quality_row_json(&rows[f]));
    return json_pack("{s:o,s:o}", "worst", quality_row_json(worst), "frames", list);
}

/* "quality": the morph's rows and linear interpolation's after the fit. */
static json_t *quality_json(const mm_morph_result *m)
{
    return json_pack("{s:o,s:o}", "morph", quality_path_json(m->quality, &m->worst, m->frames),
                     "linear", quality_path_json(m->linear_quality, &m->linear_worst, m->frames));
}

/* Per residue (consecutive particles of one chain, number and icode): its
 * CA's displacement A to B after the fit, else its particles' largest. */
static json_t *displacement_json(const mm_morph_result *m, const mm_particles *p)
{
    json_t *list = json_array();
    for (size_t k = 0, e; k < p->n; k = e) {
        const mm_atom *a = &p->atoms[k];
        double ca = -1, most = 0;
        for (e = k; e < p->n && p->atoms[e].resseq == a->resseq && p->atoms[e].icode == a->icode
                    && !strcmp(p->atoms[e].chain, a->chain); e++) {
            most = fmax(most, m->displacement[e]);
            if (!strcmp(p->atoms[e].name, "CA"))
                ca = m->displacement[e];
        }
        char ic[2] = {a->icode == ' ' ? '\0' : a->icode, '\0'};
        json_array_append_new(list, json_pack("{s:s,s:s,s:i,s:s,s:f}", "chain", a->chain,
                                              "resname", a->resname, "resseq", a->resseq,
                                              "icode", ic, "displacement", ca >= 0 ? ca : most));
    }
    return list;
}

static json_t *unmatched_json(const mm_particles_residue *list, size_t n)
{
    static const char *const how[] = {NULL, "by name", "rigid"};
    json_t *o = json_array();
    for (size_t k = 0; k < n; k++) {
        const mm_particles_residue *u = &list[k];
        char ic[2] = {u->icode == ' ' ? '\0' : u->icode, '\0'};
        json_t *e = json_pack("{s:s,s:s,s:i,s:s,s:I}", "chain", u->chain, "resname", u->resname,
                              "resseq", u->resseq, "icode", ic, "atoms", (json_int_t)u->atoms);
        if (u->carried)
            json_object_set_new(e, "carried", json_string(how[u->carried]));
        json_array_append_new(o, e);
    }
    return o;
}

json_t *mm_report_morph(const char *a, const char *b, const mm_match_result *r,
                        const mm_morph_result *m, const mm_particles *p,
                        const mm_geomorph_result *g, const mm_morph_times *t)
{
    json_t *pairs = json_array();
    for (size_t k = 0; k < r->n; k++)
        json_array_append_new(pairs, json_pack("[i,i]", (int)r->pairs[k].a, (int)r->pairs[k].b));
    json_t *o = json_pack("{s:o,s:o,s:o}", "a", mm_report_text(a), "b", mm_report_text(b), "match",
                          match_json(r));
    json_object_set_new(o, "transform", json_pack("{s:o,s:[f,f,f],s:f}", "rotation",
                        matrix_json(r->xf.R), "translation", r->xf.t[0], r->xf.t[1], r->xf.t[2],
                        "scale", r->xf.scale));
    json_object_set_new(o, "rmsd_before", json_real(r->rmsd_before));
    json_object_set_new(o, "rmsd_after", json_real(r->rmsd_after));
    json_object_set_new(o, "rmsd_rigid", json_real(r->rmsd_rigid));
    json_object_set_new(o, "rigid_atoms", json_integer((json_int_t)r->n_rigid));
    json_object_set_new(o, "one_to_one", json_integer((json_int_t)r->n_one_to_one));
    json_object_set_new(o, "one_to_many", json_integer((json_int_t)r->n_one_to_many));
    json_object_set_new(o, "unmatched", json_pack("[i,i]", (int)r->unmatched_a, (int)r->unmatched_b));
    if (r->have_names) {
        json_object_set_new(o, "name_agreement", json_real(r->name_agreement));
        json_object_set_new(o, "same_residue", json_real(r->same_residue));
    }
    json_object_set_new(o, "frames", json_integer((json_int_t)m->frames));
    json_object_set_new(o, "particles", json_integer((json_int_t)p->n));
    json_object_set_new(o, "bonds", json_integer((json_int_t)p->nbonds));
    json_object_set_new(o, "max_bond_deviation", json_real(m->max_bond_dev));
    json_object_set_new(o, "max_ca_deviation", json_real(m->max_ca_dev));
    json_object_set_new(o, "linear_max_bond_deviation", json_real(m->linear_max_bond_dev));
    json_object_set_new(o, "ca_rmsd", json_real(m->ca_rmsd));
    json_object_set_new(o, "carried_atoms", json_integer((json_int_t)(p->n - p->n_pairs)));
    json_object_set_new(o, "unmatched_residues", json_pack("{s:o,s:o}", "a",
                        unmatched_json(p->unmatched_a, p->n_unmatched_a), "b",
                        unmatched_json(p->unmatched_b, p->n_unmatched_b)));
    if (m->displacement && p->atoms)
        json_object_set_new(o, "displacement", displacement_json(m, p));
    if (m->quality)
        json_object_set_new(o, "quality", quality_json(m));
    if (g)
        json_object_set_new(o, "progressive", progressive_json(g));
    if (t) {
        json_t *tm = json_pack("{s:f,s:f,s:f,s:f,s:f,s:f,s:f}", "hierarchy",
                               r->t_hierarchy + t->hierarchy, "signatures", r->t_signatures,
                               "alignment", r->t_alignment, "matching", r->t_matching, "frames",
                               t->frames, "writing", t->writing, "total", t->total);
        /* seconds summed over frames, which run in parallel: may exceed "frames" */
        json_object_set_new(tm, "restore", json_real(m->t_restore));
        json_object_set_new(tm, "quality", json_real(m->t_quality));
        json_object_set_new(o, "timing", tm);
    }
    json_object_set_new(o, "pairs", pairs);
    return o;
}

/* Residues r with keep(r) as ranges "A:1-29,A:60-121" (chain omitted when
 * blank); consecutive numbers in one chain make a range. */
static void residue_ranges(const mm_domains_result *d, const mm_atom *atoms, int label, int hinge,
                           char *buf, size_t cap)
{
    size_t len = 0;
    buf[0] = '\0';
    for (size_t r = 0; r < d->nres;) {
        int keep = hinge ? d->hinge[r] : d->label[r] == label;
        if (!keep) {
            r++;
            continue;
        }
        const mm_atom *s = &atoms[d->first[r]];
        size_t e = r;
        while (e + 1 < d->nres && (hinge ? d->hinge[e + 1] : d->label[e + 1] == label) &&
               !strcmp(atoms[d->first[e + 1]].chain, s->chain) &&
               atoms[d->first[e + 1]].resseq == atoms[d->first[e]].resseq + 1)
            e++;
        const mm_atom *t = &atoms[d->first[e]];
        int w = snprintf(buf + len, len < cap ? cap - len : 0, "%s%s%s%d", len ? "," : "",
                         s->chain, s->chain[0] ? ":" : "", s->resseq);
        len += w > 0 ? (size_t)w : 0;
        if (e > r) {
            w = snprintf(buf + len, len < cap ? cap - len : 0, "-%d", t->resseq);
            len += w > 0 ? (size_t)w : 0;
        }
        r = e + 1;
    }
    if (len >= cap && cap > 4)
        memcpy(buf + cap - 4, "...", 4);
}

json_t *mm_report_domains_json(const mm_domains_result *d, const mm_atom *atoms)
{
    size_t cap = 16 * d->nres + 64;
    char *s = malloc(cap);
    json_t *list = json_array();
    for (size_t j = 0; s && j < d->ndomains; j++) {
        const mm_domain *m = &d->d[j];
        residue_ranges(d, atoms, (int)j, 0, s, cap);
        json_array_append_new(list, json_pack("{s:s,s:I,s:f,s:[f,f,f],s:[f,f,f],s:f,s:f}",
            "residues", s, "count", (json_int_t)m->nres, "angle", m->angle, "axis", m->axis[0],
            m->axis[1], m->axis[2], "point", m->point[0], m->point[1], m->point[2], "shift",
            m->shift, "rmsd", m->rmsd));
    }
    if (s)
        residue_ranges(d, atoms, -1, 1, s, cap);
    json_t *o = json_pack("{s:s,s:I,s:o,s:s}", "rule", "DynDom-like: k-means of 5-residue "
                          "window rotation vectors, domains >= 20 residues, inter/intra motion "
                          ">= 1", "fixed", (json_int_t)d->fixed, "domains", list, "hinges",
                          s ? s : "");
    free(s);
    return o;
}

int mm_report_domains_write_text(FILE *f, const mm_domains_result *d, const mm_atom *atoms)
{
    size_t cap = 16 * d->nres + 64;
    char *s = malloc(cap);
    if (!s)
        return -1;
    int bad = fprintf(f, "domains: %zu (fixed: %zu)\n", d->ndomains, d->fixed + 1) < 0;
    for (size_t j = 0; j < d->ndomains; j++) {
        const mm_domain *m = &d->d[j];
        residue_ranges(d, atoms, (int)j, 0, s, cap);
        bad |= fprintf(f, "  domain %zu: %zu residues %s; %.1f deg about axis (%.3f %.3f %.3f) "
                       "through (%.2f %.2f %.2f), shift %.2f A\n", j + 1, m->nres, s, m->angle,
                       m->axis[0], m->axis[1], m->axis[2], m->point[0], m->point[1],
                       m->point[2], m->shift) < 0;
    }
    residue_ranges(d, atoms, -1, 1, s, cap);
    bad |= fprintf(f, "  hinges: %s\n", s[0] ? s : "none") < 0;
    free(s);
    return bad ? -1 : 0;
}
