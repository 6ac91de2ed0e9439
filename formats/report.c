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

/* A void's JSON; models & 1: also the volume and area of both models,
 * named (sa_*: the probe centre's space, as "volume" and "area"; ms_*: the
 * space the probe sweeps); models & 2: its persistence above the probe. */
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
    if (models & 2)
        json_object_set_new(o, "persistence", json_real(v->persistence));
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

/* The volume a void's pseudo-atom shows as a sphere of equal volume: the
 * molecular-surface one, the space the probe sweeps, so that a cavity that
 * holds a water looks as big as that water.  MS >= SA always (a dilation);
 * fmax also falls back to SA where no MS volume was computed (NAN). */
static double pseudo_atom_volume(const mm_void_summary *s)
{
    return fmax(s->ms_volume, s->volume);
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
                            equal_volume_radius(pseudo_atom_volume(&t->voids[v])), 1.0);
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

/* The residues that lined track t in any frame, ordered by chain and
 * number (gathered by core/tracking as the frames passed). */
static json_t *track_residues(const mm_tracking_result *r, size_t t)
{
    json_t *res = json_array();
    const mm_tracking_track_info *in = r->info ? &r->info[t] : NULL;
    for (size_t i = 0; in && i < in->n_residues; i++) {
        char s[48];
        residue_label(s, sizeof s, "", &in->residues[i]);
        json_array_append_new(res, mm_report_text(s));
    }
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

json_t *mm_report_tracking_frame_json(const mm_tracking_frame *fr, size_t k)
{
    const mm_frame_topo *t = fr->topo;
    json_t *voids = json_array();
    for (size_t v = 0; v < t->n_voids; v++)
        json_array_append_new(voids, void_json(fr->lining[v], &t->voids[v], (int)v + 1,
                                               (long)t->voids[v].track + 1, 3));
    json_t *o = json_pack("{s:i,s:o}", "frame", (int)k + 1, "label", mm_report_text(fr->label));
    if (fr->has_time)
        json_object_set_new(o, "time_ps", json_real(fr->time_ps));
    json_object_set_new(o, "betti", json_pack("[i,i,i]", (int)t->betti[0], (int)t->betti[1],
                                              (int)t->betti[2]));
    json_object_set_new(o, "voids", voids);
    return o;
}

static json_t *track_json(const mm_tracking_result *r, size_t i)
{
    const mm_track *t = &r->tracks->tracks[i];
    const mm_tracking_track_info *in = &r->info[i];
    json_t *o = json_pack("{s:i,s:i,s:i,s:i,s:f,s:o,s:o}", "id", (int)i + 1, "first",
                          (int)t->first + 1, "last", (int)t->last + 1, "frames_present",
                          (int)t->n_present, "max_volume", t->max_volume, "events",
                          events_json(t), "lining_residues", track_residues(r, i));
    if (o) {
        json_object_set_new(o, "rank", json_integer((json_int_t)in->rank));
        json_object_set_new(o, "significance", json_real(in->significance));
        json_object_set_new(o, "mean_volume",
                            json_real(t->n_present ? in->volume_sum / (double)t->n_present : 0));
        json_object_set_new(o, "min_volume", json_real(in->min_volume));
        json_object_set_new(o, "ms_min_volume", json_real(in->ms_min_volume));
        json_object_set_new(o, "ms_max_volume", json_real(in->ms_max_volume));
        json_object_set_new(o, "persistence",
                            json_real(t->n_present ? in->persistence_sum / (double)t->n_present
                                                   : 0));
        json_object_set_new(o, "family", json_integer((json_int_t)in->family + 1));
    }
    return o;
}

/* Family f's lineage: its tracks (ascending) and the splits and merges
 * between them (a split or merge with a track of another family, which
 * core/tracking's rule did not join, is left out), {"from", "to", "type", "frame"}. */
typedef struct fam_stat fam_stat;
static json_t *family_json(const mm_tracking_result *r, size_t f, const fam_stat *x);
static fam_stat *family_stats(mm_report_track_writer *w, const mm_tracking_result *r,
                              fam_stat ***order);

static json_t *family_json_base(const mm_tracking_result *r, size_t f)
{
    json_t *tracks = json_array(), *edges = json_array();
    for (size_t i = 0; i < r->tracks->n; i++) {
        if (r->info[i].family != f)
            continue;
        json_array_append_new(tracks, json_integer((json_int_t)i + 1));
        const mm_track *t = &r->tracks->tracks[i];
        for (size_t e = 0; e < t->n_events; e++) {
            const mm_track_event *x = &t->events[e];
            if ((x->type != MM_EVENT_SPLITS && x->type != MM_EVENT_MERGES)
                || x->other >= r->tracks->n || r->info[x->other].family != f)
                continue;
            json_array_append_new(edges, json_pack("{s:i,s:i,s:s,s:i}", "from", (int)i + 1, "to",
                                                   (int)x->other + 1, "type",
                                                   x->type == MM_EVENT_SPLITS ? "split" : "merge",
                                                   "frame", (int)x->frame + 1));
        }
    }
    return json_pack("{s:i,s:o,s:o}", "id", (int)f + 1, "tracks", tracks, "edges", edges);
}

int mm_report_track_write_dot(const mm_tracking_result *r, FILE *f)
{
    fprintf(f, "digraph lineage {\n  rankdir=LR;\n  node [shape=box];\n");
    size_t *size = mm_calloc_array(r->n_families ? r->n_families : 1, sizeof *size);
    if (!size)
        return -1;
    for (size_t i = 0; i < r->tracks->n; i++)
        size[r->info[i].family]++;
    for (size_t i = 0; i < r->tracks->n; i++) {
        const mm_track *t = &r->tracks->tracks[i];
        if (size[r->info[i].family] < 2)
            continue;
        fprintf(f, "  t%zu [label=\"track %zu\\nrank %zu, family %zu\\nframes %zu-%zu (%zu)\"];\n",
                i + 1, i + 1, r->info[i].rank, r->info[i].family + 1, t->first + 1, t->last + 1,
                t->n_present);
        for (size_t e = 0; e < t->n_events; e++) {
            const mm_track_event *x = &t->events[e];
            if ((x->type == MM_EVENT_SPLITS || x->type == MM_EVENT_MERGES)
                && x->other < r->tracks->n && r->info[x->other].family == r->info[i].family)
                fprintf(f, "  t%zu -> t%zu [label=\"%s at %zu\"];\n", i + 1, x->other + 1,
                        x->type == MM_EVENT_SPLITS ? "split" : "merge", x->frame + 1);
        }
    }
    free(size);
    fprintf(f, "}\n");
    return ferror(f) ? -1 : 0;
}

static json_t *head_json(const char *source, double probe, double overlap, size_t nframes)
{
    return json_pack("{s:o,s:f,s:f,s:i}", "source", mm_report_text(source), "probe", probe,
                     "overlap", overlap, "frames_count", (int)nframes);
}

json_t *mm_report_tracking_json(const mm_tracking_result *r)
{
    json_t *frames = json_array(), *tracks = json_array();
    for (size_t k = 0; r->frames && k < r->nframes; k++)
        json_array_append_new(frames, mm_report_tracking_frame_json(&r->frames[k], k));
    for (size_t i = 0; i < r->tracks->n; i++)
        json_array_append_new(tracks, track_json(r, i));
    json_t *o = head_json(r->source, r->probe, r->overlap, r->nframes);
    if (o) {
        json_object_set_new(o, "frames", frames);
        json_object_set_new(o, "tracks", tracks);
    }
    return o;
}

void mm_report_track_opts_default(mm_report_track_opts *o)
{
    o->top = 5;
    o->min_volume = 0;
    o->min_frames = 1;
}

/* The report while frames come: JSON frames are written at once; CSV rows
 * go to a spool (the header's time column depends on every frame) and each
 * frame's voids (track, centre, volume) to another, for the PDB (each model
 * holds every track, whose number is known at the end) and the families'
 * presence (known once every split and merge is). */
struct mm_report_track_writer {
    FILE *out, *pdb;
    int format, cif;
    FILE *csv_spool, *pdb_spool;
    mm_report_track_opts ro;
    size_t frames;       /* frames written */
    int bad;             /* a write failed */
};

/* o dumped as mm_report_dump does, each line after the first indented by
 * pad, so that it reads as part of an enclosing object. */
static int dump_nested(FILE *f, json_t *o, const char *pad)
{
    char *s = o ? json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8))
                : NULL;
    if (!s)
        return -1;
    for (const char *c = s; *c; c++) {
        fputc(*c, f);
        if (*c == '\n')
            fputs(pad, f);
    }
    free(s);
    return ferror(f) ? -1 : 0;
}

int mm_report_track_begin(FILE *out, int format, FILE *pdb, int cif, const char *source,
                          double probe, double overlap, size_t nframes,
                          const mm_report_track_opts *ro, mm_report_track_writer **w,
                          mm_err *err)
{
    mm_report_track_writer *t = calloc(1, sizeof *t);
    if (!t)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (ro)
        t->ro = *ro;
    else
        mm_report_track_opts_default(&t->ro);
    t->out = out;
    t->pdb = pdb;
    t->format = out ? format : 0;
    t->cif = cif;
    if ((t->format == 'c' && !(t->csv_spool = tmpfile())) || !(t->pdb_spool = tmpfile())) {
        mm_report_track_free(t);
        return mm_err_set(err, MM_EIO, "cannot create a temporary file");
    }
    if (t->format == 'j') {
        json_t *h = head_json(source, probe, overlap, nframes);
        char *s = h ? json_dumps(h, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8))
                    : NULL;
        size_t len = s ? strlen(s) : 0;
        /* The head without its closing "\n}", continued by the frames. */
        if (len >= 2)
            fwrite(s, 1, len - 2, out);
        fputs(",\n  \"frames\": [", out);
        t->bad |= !s;
        free(s);
        json_decref(h);
    }
    *w = t;
    return MM_OK;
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

/* Frame k's rows, each spooled as a flag (1 when it has a time), its
 * track, its time, its length and its text up to the lining residues (the
 * track's rank, known at the end, and the time follow). */
static int spool_csv(FILE *spool, const mm_tracking_frame *fr, size_t k)
{
    char res[8192];
    const mm_frame_topo *t = fr->topo;
    for (size_t v = 0; v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        char *row = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&row, &len);
        if (!m)
            return -1;
        mm_report_lining_residues(fr->lining[v], s, res, sizeof res);
        for (char *c = res; *c; c++)
            if (*c == ',')
                *c = ';';
        fprintf(m, "%zu,", k + 1);
        csv_field(m, fr->label);
        fprintf(m, ",%ld,%ld,%ld,%zu,%zu,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%zu,", t->betti[0],
                t->betti[1], t->betti[2], v + 1, s->track + 1, s->volume, s->area, s->clearance,
                s->centre[0], s->centre[1], s->centre[2], s->n_lining);
        fprintf(m, "%.4f,%.4f,%.4f,", s->ms_volume, s->ms_area, s->persistence);
        csv_field(m, res);
        int bad = fclose(m) != 0;
        unsigned char flag = (unsigned char)fr->has_time;
        bad |= fwrite(&flag, 1, 1, spool) != 1 || fwrite(&s->track, sizeof s->track, 1, spool) != 1
            || fwrite(&fr->time_ps, sizeof fr->time_ps, 1, spool) != 1
            || fwrite(&len, sizeof len, 1, spool) != 1 || fwrite(row, 1, len, spool) != len;
        free(row);
        if (bad)
            return -1;
    }
    return 0;
}

typedef struct pdb_rec {
    size_t track;
    double xyz[3], volume; /* volume: SA, as the JSON's volume */
    double shown;          /* pseudo_atom_volume */
    double ms_volume, persistence;
} pdb_rec;

static int spool_pdb(FILE *spool, const mm_tracking_frame *fr)
{
    const mm_frame_topo *t = fr->topo;
    int bad = fwrite(&t->n_voids, sizeof t->n_voids, 1, spool) != 1;
    for (size_t v = 0; v < t->n_voids && !bad; v++) {
        pdb_rec p = {t->voids[v].track, {0, 0, 0}, t->voids[v].volume,
                     pseudo_atom_volume(&t->voids[v]), t->voids[v].ms_volume,
                     t->voids[v].persistence};
        memcpy(p.xyz, t->voids[v].centre, sizeof p.xyz);
        bad = fwrite(&p, sizeof p, 1, spool) != 1;
    }
    return bad ? -1 : 0;
}

int mm_report_track_frame(mm_report_track_writer *w, const mm_tracking_frame *fr, size_t k,
                          mm_err *err)
{
    if (w->format == 'j') {
        fputs(w->frames ? ",\n    " : "\n    ", w->out);
        json_t *o = mm_report_tracking_frame_json(fr, k);
        w->bad |= dump_nested(w->out, o, "    ") != 0;
        json_decref(o);
    } else if (w->format == 'c') {
        w->bad |= spool_csv(w->csv_spool, fr, k) != 0;
    }
    if (w->pdb_spool)
        w->bad |= spool_pdb(w->pdb_spool, fr) != 0;
    w->frames++;
    return w->bad ? mm_err_set(err, MM_EIO, "write error") : MM_OK;
}

/* The header, then the spooled rows (a row without a time gets an empty
 * time column when some frame has one). */
static int end_csv(mm_report_track_writer *w, const mm_tracking_result *r)
{
    FILE *f = w->out, *s = w->csv_spool;
    char *row = NULL;
    unsigned char flag;
    size_t len;
    size_t track;
    double time_ps;
    fprintf(f, "frame,label,beta0,beta1,beta2,void,track,sa_volume,sa_area,clearance,x,y,z,atoms,"
               "ms_volume,ms_area,persistence,lining_residues,track_rank%s\n",
            r->timed ? ",time_ps" : "");
    rewind(s);
    while (!w->bad && fread(&flag, 1, 1, s) == 1) {
        int ok = fread(&track, sizeof track, 1, s) == 1 && track < r->tracks->n
              && fread(&time_ps, sizeof time_ps, 1, s) == 1 && fread(&len, sizeof len, 1, s) == 1;
        char *nr = ok ? realloc(row, len ? len : 1) : NULL;
        if (!nr || fread(nr, 1, len, s) != len) {
            free(nr ? nr : row);
            return -1;
        }
        row = nr;
        fwrite(row, 1, len, f);
        fprintf(f, ",%zu", r->info[track].rank);
        if (r->timed && flag)
            fprintf(f, ",%.10g", time_ps);
        else if (r->timed)
            fputc(',', f);
        fputc('\n', f);
    }
    free(row);
    return w->bad || ferror(s) || ferror(f) ? -1 : 0;
}

/* Text s written wrapped at 78 columns, continuation lines indented by two
 * spaces; returns the lines written. */
static size_t wrap(FILE *f, const char *s)
{
    size_t lines = 1, col = 0;
    while (*s) {
        const char *e = s;
        while (*e && *e != ' ')
            e++;
        size_t len = (size_t)(e - s), chars = 0;
        for (const char *c = s; c < e; c++)
            chars += ((unsigned char)*c & 0xc0) != 0x80;
        if (col && col + 1 + chars > 78) {
            fputs("\n  ", f);
            col = 2;
            lines++;
        } else if (col) {
            fputc(' ', f);
            col++;
        }
        fwrite(s, 1, len, f);
        col += chars;
        s = *e ? e + 1 : e;
    }
    fputc('\n', f);
    return lines;
}

/* A cavity family over the frames: in how many it has a void, its volume
 * per frame (its voids' sum), the frames where it leaves and comes back,
 * its significance (presence x mean volume) and rank. */
struct fam_stat {
    size_t present, last, size, best;  /* best: its most significant track */
    double vsum, vmin, vmax, sig;
    double msmin, msmax;               /* MS volume per frame (its voids' sum) */
    double psum;                       /* per frame its voids' largest persistence */
    size_t rank;
    size_t gaps[4][2];                 /* first gaps: [left, back] frames */
    size_t n_gaps;
};

/* Family f's lineage (family_json_base) with its rank and figures. */
static json_t *family_json(const mm_tracking_result *r, size_t f, const fam_stat *x)
{
    json_t *o = family_json_base(r, f);
    if (!o)
        return NULL;
    json_object_set_new(o, "rank", json_integer((json_int_t)x->rank));
    json_object_set_new(o, "frames_present", json_integer((json_int_t)x->present));
    json_object_set_new(o, "min_volume", json_real(x->vmin));
    json_object_set_new(o, "max_volume", json_real(x->vmax));
    json_object_set_new(o, "mean_volume", json_real(x->present ? x->vsum / (double)x->present : 0));
    json_object_set_new(o, "ms_min_volume", json_real(x->msmin));
    json_object_set_new(o, "ms_max_volume", json_real(x->msmax));
    json_object_set_new(o, "persistence", json_real(x->present ? x->psum / (double)x->present : 0));
    json_object_set_new(o, "significance", json_real(x->sig));
    json_object_set_new(o, "main_track", json_integer((json_int_t)x->best + 1));
    return o;
}

static int by_fam_sig(const void *pa, const void *pb)
{
    const fam_stat *a = *(const fam_stat *const *)pa, *b = *(const fam_stat *const *)pb;
    if (a->sig != b->sig)
        return a->sig > b->sig ? -1 : 1;
    return (a->best > b->best) - (a->best < b->best);
}

/* One frame k of the voids spool into the family stats; fv: 3 scratch
 * values per family (SA volume, MS volume, largest persistence). */
static int fam_frame(FILE *s, const mm_tracking_result *r, fam_stat *fs, double *fv, size_t k)
{
    size_t n;
    if (fread(&n, sizeof n, 1, s) != 1)
        return -1;
    for (size_t f = 0; f < r->n_families; f++)
        fv[3 * f] = -1;
    for (size_t v = 0; v < n; v++) {
        pdb_rec p;
        if (fread(&p, sizeof p, 1, s) != 1 || p.track >= r->tracks->n)
            return -1;
        double *x = fv + 3 * r->info[p.track].family;
        if (x[0] < 0)
            x[0] = x[1] = x[2] = 0;
        x[0] += p.volume;
        x[1] += p.ms_volume;
        x[2] = p.persistence > x[2] ? p.persistence : x[2];
    }
    for (size_t f = 0; f < r->n_families; f++) {
        fam_stat *x = &fs[f];
        const double *y = fv + 3 * f;
        if (y[0] < 0)
            continue;
        x->msmin = x->present == 0 || y[1] < x->msmin ? y[1] : x->msmin;
        x->msmax = x->present == 0 || y[1] > x->msmax ? y[1] : x->msmax;
        x->psum += y[2];
        if (x->present && x->last + 1 < k && x->n_gaps < 4) {
            x->gaps[x->n_gaps][0] = x->last + 1;
            x->gaps[x->n_gaps++][1] = k;
        }
        x->vmin = x->present == 0 || y[0] < x->vmin ? y[0] : x->vmin;
        x->vmax = x->present == 0 || y[0] > x->vmax ? y[0] : x->vmax;
        x->present++;
        x->last = k;
        x->vsum += y[0];
    }
    return 0;
}

/* Every family's stats from the voids spool; *order: the families by rank.
 * NULL when out of memory or the spool cannot be read. */
static fam_stat *family_stats(mm_report_track_writer *w, const mm_tracking_result *r,
                              fam_stat ***order)
{
    size_t nf = r->n_families;
    fam_stat *fs = mm_calloc_array(nf ? nf : 1, sizeof *fs);
    double *fv = mm_alloc_array(nf ? nf : 1, 3 * sizeof *fv);
    fam_stat **ord = mm_alloc_array(nf ? nf : 1, sizeof *ord);
    int bad = !fs || !fv || !ord;
    for (size_t i = 0; !bad && i < r->tracks->n; i++) {
        fam_stat *x = &fs[r->info[i].family];
        if (x->size++ == 0 || r->info[i].rank < r->info[x->best].rank)
            x->best = i;
    }
    if (!bad)
        rewind(w->pdb_spool);
    for (size_t k = 0; !bad && k < w->frames; k++)
        bad = fam_frame(w->pdb_spool, r, fs, fv, k);
    for (size_t f = 0; !bad && f < nf; f++) {
        fam_stat *x = &fs[f];
        double presence = r->nframes ? (double)x->present / (double)r->nframes : 0;
        double n = x->present ? (double)x->present : 1;
        x->sig = presence * (x->vsum / n) * (x->psum / n);
        ord[f] = x;
    }
    if (!bad)
        qsort(ord, nf, sizeof *ord, by_fam_sig);
    for (size_t f = 0; !bad && f < nf; f++)
        ord[f]->rank = f + 1;
    free(fv);
    if (bad) {
        free(fs);
        free(ord);
        return NULL;
    }
    *order = ord;
    return fs;
}

/* One paragraph for family x (shown-th in rank order): presence, volume
 * per frame, the lining of its most significant track, its absences. */
static size_t cavity_paragraph(FILE *f, const mm_tracking_result *r, const fam_stat *x,
                               size_t shown)
{
    const mm_tracking_track_info *in = &r->info[x->best];
    char buf[4096];
    size_t cap = sizeof buf - 8, used;
    int n = snprintf(buf, cap, "void %zu (family of %zu track%s), present in %.0f%% of frames "
                     "(%zu of %zu), MS volume %.0f–%.0f Å³ (SA %.1f–%.1f, mean %.1f), "
                     "persistence %.2f Å, lined by ", shown, x->size,
                     x->size == 1 ? "" : "s",
                     r->nframes ? 100.0 * (double)x->present / (double)r->nframes : 0.0,
                     x->present, r->nframes, x->msmin, x->msmax, x->vmin, x->vmax,
                     x->present ? x->vsum / (double)x->present : 0.0,
                     x->present ? x->psum / (double)x->present : 0.0);
    used = n > 0 ? (size_t)n : 0;
    for (size_t j = 0; j < in->n_residues && j < 8 && used < cap; j++) {
        n = residue_label(buf + used, cap - used, j ? ", " : "", &in->residues[j]);
        used += n > 0 ? (size_t)n : 0;
    }
    if (in->n_residues > 8 && used < cap) {
        n = snprintf(buf + used, cap - used, ", … (%zu residues)", in->n_residues);
        used += n > 0 ? (size_t)n : 0;
    }
    for (size_t g = 0; g < x->n_gaps && used < cap; g++) {
        n = snprintf(buf + used, cap - used, "%s closes at frame %zu, reopens at %zu",
                     g ? "," : ";", x->gaps[g][0] + 1, x->gaps[g][1] + 1);
        used += n > 0 ? (size_t)n : 0;
    }
    if (x->last + 1 < r->nframes && used < cap) {
        n = snprintf(buf + used, cap - used, "%s gone from frame %zu", x->n_gaps ? "," : ";",
                     x->last + 2);
        used += n > 0 ? (size_t)n : 0;
    }
    if (used < cap)
        snprintf(buf + used, cap - used, "; main track %zu (rank %zu)", x->best + 1, in->rank);
    return wrap(f, buf);
}

/* The summary: what was counted, the Betti ranges, then the top cavity
 * families (by significance, past the filters) one paragraph each. */
static int end_text(mm_report_track_writer *w, const mm_tracking_result *r, FILE *f,
                    const mm_report_track_opts *ro)
{
    const long *bmin = r->betti_min, *bmax = r->betti_max;
    size_t nf = r->n_families, shown = 0, passing = 0;
    fam_stat **ord = NULL, *fs = family_stats(w, r, &ord);
    if (!fs)
        return -1;
    for (size_t k = 0; k < nf; k++)
        passing += ord[k]->vmax >= ro->min_volume && ord[k]->present >= ro->min_frames;
    fprintf(f, "cavities that hold a %.2g Å probe: %zu (%zu void tracks) over %zu frames of %s\n",
            r->probe, nf, r->tracks->n, r->nframes, r->source);
    fprintf(f, "beta0 %ld-%ld, beta1 %ld-%ld, beta2 %ld-%ld over the frames\n", bmin[0], bmax[0],
            bmin[1], bmax[1], bmin[2], bmax[2]);
    fprintf(f, "a cavity is a family of tracks joined by splits and merges, ranked by\n"
               "presence × mean SA volume × persistence (Å the probe may grow before it fills);\n"
               "%zu pass --min-volume %.2g Å³ and --min-frames %zu, the top %zu:\n",
            passing, ro->min_volume, ro->min_frames, ro->top < passing ? ro->top : passing);
    for (size_t k = 0; k < nf && shown < ro->top; k++)
        if (ord[k]->vmax >= ro->min_volume && ord[k]->present >= ro->min_frames)
            cavity_paragraph(f, r, ord[k], ++shown);
    if (nf > shown)
        fprintf(f, "%zu more not shown (--top; the JSON and CSV reports hold every track and "
                   "family with its rank)\n", nf - shown);
    free(fs);
    free(ord);
    return ferror(f) ? -1 : 0;
}

static int end_json(mm_report_track_writer *w, const mm_tracking_result *r,
                    const mm_pbc_stats *pbc)
{
    FILE *f = w->out;
    fputs(w->frames ? "\n  ],\n  \"tracks\": [" : "],\n  \"tracks\": [", f);
    for (size_t i = 0; i < r->tracks->n; i++) {
        fputs(i ? ",\n    " : "\n    ", f);
        json_t *o = track_json(r, i);
        w->bad |= dump_nested(f, o, "    ") != 0;
        json_decref(o);
    }
    fputs(r->tracks->n ? "\n  ]" : "]", f);
    fam_stat **ord = NULL, *fs = family_stats(w, r, &ord);
    if (!fs)
        return -1;
    free(ord);
    fputs(",\n  \"families\": [", f);
    for (size_t i = 0; i < r->n_families; i++) {
        fputs(i ? ",\n    " : "\n    ", f);
        json_t *o = family_json(r, i, &fs[i]);
        w->bad |= dump_nested(f, o, "    ") != 0;
        json_decref(o);
    }
    fputs(r->n_families ? "\n  ]" : "]", f);
    free(fs);
    json_t *rule = json_pack("{s:s,s:i,s:f}", "significance",
                             "presence x mean SA volume x mean persistence (Å of probe radius the "
                             "void survives above the probe)", "gap",
                             (int)r->gap, "jaccard", r->jaccard);
    fputs(",\n  \"ranking\": ", f);
    w->bad |= dump_nested(f, rule, "  ") != 0;
    json_decref(rule);
    if (pbc && pbc->molecules) {
        json_t *o = mm_report_pbc_json(pbc);
        fputs(",\n  \"unwrapped\": ", f);
        w->bad |= dump_nested(f, o, "  ") != 0;
        json_decref(o);
    }
    fputs("\n}\n", f);
    return w->bad || ferror(f) ? -1 : 0;
}

/* One frame's spooled pseudo-atoms into atoms: a track's largest void, or
 * the track parked where it was last seen with occupancy 0. */
static int replay_frame(FILE *s, mm_atom *atoms, double *best, size_t nt)
{
    size_t n;
    if (fread(&n, sizeof n, 1, s) != 1)
        return -1;
    for (size_t i = 0; i < nt; i++) {
        atoms[i].occupancy = 0;
        best[i] = -1;
    }
    for (size_t v = 0; v < n; v++) {
        pdb_rec p;
        if (fread(&p, sizeof p, 1, s) != 1 || p.track >= nt)
            return -1;
        if (p.volume <= best[p.track])
            continue;
        best[p.track] = p.volume;
        memcpy(atoms[p.track].xyz, p.xyz, sizeof p.xyz);
        atoms[p.track].bfactor = equal_volume_radius(p.shown);
        atoms[p.track].occupancy = 1;
    }
    return 0;
}

/* One model per frame, as PDB or (cif) as mmCIF. */
static int end_pdb(mm_report_track_writer *w, const mm_tracking_result *r, mm_err *err)
{
    size_t nt = r->tracks->n;
    FILE *f = w->pdb;
    mm_atom *atoms = mm_calloc_array(nt ? nt : 1, sizeof *atoms);
    double *best = mm_alloc_array(nt ? nt : 1, sizeof *best);
    if (!atoms || !best) {
        free(atoms);
        free(best);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    /* A track not yet seen waits where it will first appear. */
    for (size_t i = 0; i < nt; i++)
        mm_report_void_atom(&atoms[i], (int)i + 1, r->info[i].first_centre, 0, 0);
    mm_cif_writer *cw = NULL;
    int rc = w->cif ? mm_cif_write_begin(f, r->source, atoms, nt, &cw, err) : MM_OK;
    rewind(w->pdb_spool);
    for (size_t k = 0; k < w->frames && !rc; k++) {
        if (replay_frame(w->pdb_spool, atoms, best, nt)) {
            rc = mm_err_set(err, MM_EIO, "temporary file: read error");
            break;
        }
        rc = w->cif ? mm_cif_write_model(cw, NULL, NULL, err)
                    : mm_pdb_write_frame(f, atoms, nt, NULL, NULL, k + 1, err);
    }
    if (w->cif && cw) {
        mm_err scratch;
        int end = mm_cif_write_end(cw, rc ? &scratch : err);
        rc = rc ? rc : end;
    } else if (!rc) {
        rc = mm_pdb_write_end(f, err);
    }
    free(atoms);
    free(best);
    return rc;
}

int mm_report_track_end(mm_report_track_writer *w, const mm_tracking_result *r,
                        const mm_pbc_stats *pbc, mm_err *err)
{
    int rc = MM_OK;
    if (w->pdb)
        rc = end_pdb(w, r, err);
    if (rc)
        return rc;
    int bad = w->format == 'j' ? end_json(w, r, pbc)
            : w->format == 'c' ? end_csv(w, r)
            : w->format == 't' ? end_text(w, r, w->out, &w->ro)
                               : 0;
    return bad ? mm_err_set(err, MM_EIO, "write error") : MM_OK;
}

void mm_report_track_free(mm_report_track_writer *w)
{
    if (!w)
        return;
    if (w->csv_spool)
        fclose(w->csv_spool);
    if (w->pdb_spool)
        fclose(w->pdb_spool);
    free(w);
}

/* The whole report of r (its frames kept) through the writer. */
static int write_all(const mm_tracking_result *r, FILE *out, int format, FILE *pdb, int cif,
                     mm_err *err)
{
    mm_report_track_writer *w = NULL;
    int rc = mm_report_track_begin(out, format, pdb, cif, r->source, r->probe, r->overlap,
                                   r->nframes, NULL, &w, err);
    for (size_t k = 0; !rc && r->frames && k < r->nframes; k++)
        rc = mm_report_track_frame(w, &r->frames[k], k, err);
    if (!rc)
        rc = mm_report_track_end(w, r, NULL, err);
    mm_report_track_free(w);
    return rc;
}

int mm_report_tracking_write_json(const mm_tracking_result *r, FILE *f)
{
    mm_err e;
    return write_all(r, f, 'j', NULL, 0, &e) ? -1 : 0;
}

int mm_report_tracking_write_csv(const mm_tracking_result *r, FILE *f)
{
    mm_err e;
    return write_all(r, f, 'c', NULL, 0, &e) ? -1 : 0;
}

int mm_report_tracking_write_text(const mm_tracking_result *r, FILE *f)
{
    mm_err e;
    return write_all(r, f, 't', NULL, 0, &e) ? -1 : 0;
}

int mm_report_tracking_write_pdb(const mm_tracking_result *r, FILE *f, mm_err *err)
{
    return write_all(r, NULL, 0, f, 0, err);
}

int mm_report_tracking_write_cif(const mm_tracking_result *r, FILE *f, mm_err *err)
{
    return write_all(r, NULL, 0, f, 1, err);
}

static json_t *matrix_json(const double *R)
{
    return json_pack("[[f,f,f],[f,f,f],[f,f,f]]", R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7],
                     R[8]);
}

/* Shape: every part of A paired under one rigid motion (the core first). */
static json_t *shape_domains_json(const mm_match_result *r)
{
    json_t *a = json_array();
    for (size_t k = 0; k < r->n_parts; k++) {
        const mm_match_part *p = &r->parts[k];
        json_t *d = json_pack("{s:I,s:I,s:f,s:f,s:o,s:[f,f,f]}", "atoms", (json_int_t)p->atoms,
                              "pairs", (json_int_t)p->pairs, "angle", p->angle, "angle_core",
                              p->angle_core, "rotation", matrix_json(p->xf.R), "translation",
                              p->xf.t[0], p->xf.t[1], p->xf.t[2]);
        json_object_set_new(d, "same_residue", p->same_residue < 0 ? json_null()
                                                                   : json_real(p->same_residue));
        json_array_append_new(a, d);
    }
    return a;
}

/* Shape: the global poses that scored as well as the chosen one (first). */
static json_t *ambiguous_json(const mm_match_result *r)
{
    json_t *a = json_array();
    for (size_t k = 0; k < r->n_alternatives; k++) {
        const mm_match_alt *x = &r->alternatives[k];
        json_array_append_new(a, json_pack("{s:f,s:f,s:f,s:f}", "score", x->score, "overlap",
                                           x->overlap, "angle", x->angle, "move", x->move));
    }
    return json_pack("{s:I,s:o}", "poses", (json_int_t)r->n_alternatives, "alternatives", a);
}

static json_t *match_json(const mm_match_result *r)
{
    json_t *m = json_pack("{s:s,s:o,s:I}", "mode", mm_match_mode_name(r->mode), "why", mm_report_text(r->why),
                          "symmetric_swaps", (json_int_t)r->symmetric_swaps);
    if (r->mode == MM_MATCH_SEQUENCE)
        json_object_set_new(m, "sequence", json_pack("{s:i,s:f,s:f}", "residues_aligned",
                            (int)r->residues_aligned, "coverage", r->seq_coverage, "identity",
                            r->seq_identity));
    if (r->mode == MM_MATCH_SHAPE) {
        json_object_set_new(m, "overlap", json_real(r->overlap));
        json_object_set_new(m, "shape_domains", shape_domains_json(r));
        if (r->n_alternatives > 1)
            json_object_set_new(m, "ambiguous", ambiguous_json(r));
    }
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
