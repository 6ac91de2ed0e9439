/* Fault injection: the k-th allocation of the library fails, for every k
 * from 1 until the whole pipeline completes without reaching it.
 *
 * The pipeline is a table of stages (read -> voids -> track -> names ->
 * shape -> morph -> tracking -> particles) on the small molecules under data/.  Allocations are counted and
 * failed by the wrappers of tests/faults/faults.h.  The pipeline is
 * deterministic (one thread), so failing the k-th allocation of the whole
 * run is failing the j-th allocation of the stage that makes it, after the
 * earlier stages have run; the test runs each earlier stage once and
 * retries only the current one (undoing what a failed attempt left), which
 * spares re-running the earlier stages thousands of times.  Every attempt
 * that reached the failure must stop with MM_ENOMEM from the library call
 * that met it (and that status in the mm_err), with the call's
 * out-parameter left untouched; an attempt that did not reach it must
 * succeed, and the next stage begins.  Under SAN=1, ASan catches crashes
 * and LeakSanitizer the leaks of the error paths.  The number of fault
 * points (allocations failed) is printed per stage and in total.
 *
 * To add a stage: add its results to `pipeline`, write
 * `static int st_name(pipeline *p, mm_err *err)` and `static void
 * un_name(pipeline *p)` (frees those results and clears them), and list
 * both in `stages`, after the stages whose results it reads. */
#include "check.h"
#include "faults/faults.h"

#include <omp.h>

#include "core/alpha.h"
#include "core/bonds.h"
#include "core/match.h"
#include "core/morph.h"
#include "core/particles.h"
#include "core/select.h"
#include "core/topology.h"
#include "core/track.h"
#include "core/tracking.h"
#include "core/voids.h"
#include "formats/read.h"

enum { NFRAMES = 3 };

typedef struct side {
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
} side;

typedef struct pipeline {
    side cage, a, b;                    /* read: C60, Ala12 helix, strand */
    mm_alpha *alpha;                    /* voids: of the cage */
    mm_topology *topo;
    mm_voids *voids;
    mm_spheres *frame[NFRAMES];         /* track: the cage breathing */
    mm_frame_topo *ftopo[NFRAMES];
    mm_tracks *tracks;
    mm_match_result *names, *shape;     /* match: helix onto strand */
    mm_bond *bonds;                     /* morph: of the matched atoms */
    size_t nbonds;
    double *pa, *pb;                    /* the test's own particle arrays */
    mm_morph_result *morph;
    mm_tracking_result *tracking;       /* pipeline: the breathing cage tracked */
    mm_particles parts;                 /* pipeline: the match's particles */
    mm_tracking_result *morph_track;    /* pipeline: voids along the morph */
} pipeline;

/* What an out-parameter holds before a call: it must still hold it after
 * a failed one. */
static char unset_;
#define UNSET ((void *)&unset_)
static int out_touched;

/* rc of a call whose out-parameter is now out: counts a failed call that
 * wrote its out-parameter anyway. */
static int kept(int rc, const void *out)
{
    if (rc != MM_OK && out != UNSET)
        out_touched++;
    return rc;
}

static void side_free(side *s)
{
    mm_spheres_free(s->sph);
    mm_selection_free(s->sel);
    mm_mol_free(s->mol);
    memset(s, 0, sizeof *s);
}

static void un_read(pipeline *p)
{
    side_free(&p->cage);
    side_free(&p->a);
    side_free(&p->b);
}

static void un_voids(pipeline *p)
{
    mm_voids_free(p->voids);
    mm_topology_free(p->topo);
    mm_alpha_free(p->alpha);
    p->voids = NULL;
    p->topo = NULL;
    p->alpha = NULL;
}

static void un_track(pipeline *p)
{
    for (size_t f = 0; f < NFRAMES; f++) {
        mm_frame_topo_free(p->ftopo[f]);
        mm_spheres_free(p->frame[f]);
        p->ftopo[f] = NULL;
        p->frame[f] = NULL;
    }
    mm_tracks_free(p->tracks);
    p->tracks = NULL;
}

static void un_names(pipeline *p)
{
    mm_match_result_free(p->names);
    p->names = NULL;
}

static void un_shape(pipeline *p)
{
    mm_match_result_free(p->shape);
    p->shape = NULL;
}

static void un_morph(pipeline *p)
{
    free(p->bonds);
    free(p->pa);
    free(p->pb);
    mm_morph_result_free(p->morph);
    p->bonds = NULL;
    p->pa = p->pb = NULL;
    p->morph = NULL;
}

static int load(const char *path, side *s, mm_err *err)
{
    mm_policy pol;
    mm_policy_default(&pol);
    mm_mol *m = UNSET;
    int rc = kept(mm_read(path, NULL, &m, err), m);
    if (rc)
        return rc;
    s->mol = m;
    mm_selection *sel = UNSET;
    if ((rc = kept(mm_select(m, &pol, &sel, err), sel)))
        return rc;
    s->sel = sel;
    mm_spheres *sph = UNSET;
    rc = kept(mm_select_spheres(m, sel, 0.0, &sph, NULL, 0, err), sph);
    if (!rc)
        s->sph = sph;
    return rc;
}

static int st_read(pipeline *p, mm_err *err)
{
    int rc = load("data/c60.pdb", &p->cage, err);
    if (!rc)
        rc = load("data/ala12_helix.pdb", &p->a, err);
    if (!rc)
        rc = load("data/ala12_strand.pdb", &p->b, err);
    return rc;
}

static int st_voids(pipeline *p, mm_err *err)
{
    const mm_spheres *s = p->cage.sph;
    mm_alpha *a = UNSET;
    int rc = kept(mm_alpha_create(s->n, s->xyz, s->r, &a, err), a);
    if (rc)
        return rc;
    p->alpha = a;
    mm_topology *t = UNSET;
    if ((rc = kept(mm_topology_compute(a, &t, err), t)))
        return rc;
    p->topo = t;
    mm_voids *v = UNSET;
    rc = kept(mm_voids_compute(a, t, &v, err), v);
    if (!rc)
        p->voids = v;
    return rc;
}

/* Frame f: the cage scaled about its centre by 1, 1.04, 0.97. */
static int make_frame(pipeline *p, size_t f, mm_err *err)
{
    static const double scale[NFRAMES] = {1.0, 1.04, 0.97};
    const mm_spheres *s = p->cage.sph;
    mm_spheres *c = UNSET;
    int rc = kept(mm_spheres_create(s->n, &c, err), c);
    if (rc)
        return rc;
    for (size_t i = 0; i < 3 * s->n; i++)
        c->xyz[i] = scale[f] * s->xyz[i];
    memcpy(c->r, s->r, s->n * sizeof *c->r);
    p->frame[f] = c;
    return MM_OK;
}

static int st_track(pipeline *p, mm_err *err)
{
    int rc = MM_OK;
    for (size_t f = 0; f < NFRAMES && !rc; f++) {
        if ((rc = make_frame(p, f, err)))
            break;
        mm_frame_topo *t = UNSET;
        rc = kept(mm_track_analyze(p->frame[f], NULL, &t, err), t);
        if (!rc)
            p->ftopo[f] = t;
    }
    if (rc)
        return rc;
    mm_track_opts o;
    mm_track_opts_default(&o);
    mm_tracks *tr = UNSET;
    rc = kept(mm_track_link(p->ftopo, NFRAMES, &o, &tr, err), tr);
    if (!rc)
        p->tracks = tr;
    return rc;
}

/* Matches the helix onto the strand in mode (0: the default, by names) into
 * *out. */
static int match_into(pipeline *p, int mode, mm_match_result **out, mm_err *err)
{
    mm_match_input ia = {p->a.mol, p->a.sel, p->a.sph, NULL};
    mm_match_input ib = {p->b.mol, p->b.sel, p->b.sph, NULL};
    mm_match_opts o;
    mm_match_opts_default(&o);
    if (mode) {
        o.mode = mode;
        /* few samples: the same code paths as the default 4096 and 8, at a
         * fraction of the cost that each of the stage's fault points repeats */
        o.n_rotations = 16;
        o.n_refine = 2;
    }
    mm_match_result *r = UNSET;
    int rc = kept(mm_match(&ia, &ib, &o, &r, err), r);
    if (!rc)
        *out = r;
    return rc;
}

static int st_names(pipeline *p, mm_err *err)
{
    return match_into(p, 0, &p->names, err);
}

/* A stage of its own, so that its thousands of fault points do not each
 * re-run the names match before them (the cost of a stage's faults grows
 * with the square of its allocations). */
static int st_shape(pipeline *p, mm_err *err)
{
    return match_into(p, MM_MATCH_SHAPE, &p->shape, err);
}

/* One particle per matched atom pair, morphed in 4 frames with the
 * bonds of A's atoms. */
static int st_morph(pipeline *p, mm_err *err)
{
    const mm_match_result *r = p->names;
    size_t n = r->n, *idx = faults_raw_malloc((n + 1) * sizeof *idx);
    p->pa = faults_raw_malloc((3 * n + 1) * sizeof *p->pa);
    p->pb = faults_raw_malloc((3 * n + 1) * sizeof *p->pb);
    if (!idx || !p->pa || !p->pb) {
        free(idx);
        return mm_err_set(err, MM_EINTERNAL, "test: out of memory");
    }
    for (size_t k = 0; k < n; k++) {
        memcpy(p->pa + 3 * k, p->a.sph->xyz + 3 * r->pairs[k].a, 3 * sizeof *p->pa);
        memcpy(p->pb + 3 * k, p->b.sph->xyz + 3 * r->pairs[k].b, 3 * sizeof *p->pb);
        idx[k] = p->a.sel->atom[r->pairs[k].a];
    }
    mm_bond *bonds = UNSET;
    size_t nb = 0;
    int rc = kept(mm_bonds_infer(p->a.mol, idx, n, p->pa, &bonds, &nb, err), bonds);
    free(idx);
    if (rc)
        return rc;
    p->bonds = bonds;
    p->nbonds = nb;
    mm_morph_input in = {n, p->pa, p->pb, NULL, NULL, NULL, bonds, nb, r->xf, {0, 0, 0}, NULL};
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 4;
    mm_morph_result *m = UNSET;
    rc = kept(mm_morph_run(&in, &o, &m, err), m);
    if (!rc)
        p->morph = m;
    return rc;
}

static void un_tracking(pipeline *p)
{
    mm_tracking_result_free(p->tracking);
    p->tracking = NULL;
}

static void un_particles(pipeline *p)
{
    mm_tracking_result_free(p->morph_track);
    mm_particles_free(&p->parts);
    p->morph_track = NULL;
}

/* The library's whole pipelines, as a front end calls them: tracking of
 * the breathing cage (parallel analysis, lining atoms, links), then the
 * particles of the helix-to-strand match with the voids along its morph
 * (two stages, for the reason given at st_shape). */
static int st_tracking(pipeline *p, mm_err *err)
{
    mm_track_opts to;
    mm_track_opts_default(&to);
    mm_tracking_result *t = UNSET;
    int rc = kept(mm_tracking_spheres(p->frame, NFRAMES, NULL, p->cage.mol, p->cage.sel, "cage",
                                      0.0, &to, &t, err), t);
    if (!rc)
        p->tracking = t;
    return rc;
}

static int st_particles(pipeline *p, mm_err *err)
{
    mm_track_opts to;
    mm_track_opts_default(&to);
    mm_match_input ia = {p->a.mol, p->a.sel, p->a.sph, NULL};
    mm_match_input ib = {p->b.mol, p->b.sel, p->b.sph, NULL};
    int rc = mm_particles_from_atoms(&ia, &ib, p->names, &p->parts, err);
    if (rc)
        return rc;
    mm_tracking_result *t = UNSET;
    rc = kept(mm_tracking_particles(&p->parts, p->morph, 0.0, &to, &t, err), t);
    if (!rc)
        p->morph_track = t;
    return rc;
}

typedef struct stage {
    const char *name;
    int (*run)(pipeline *p, mm_err *err);
    void (*undo)(pipeline *p);
} stage;

static const stage stages[] = {
    {"read", st_read, un_read},
    {"voids", st_voids, un_voids},
    {"track", st_track, un_track},
    {"names", st_names, un_names},
    {"shape", st_shape, un_shape},
    {"morph", st_morph, un_morph},
    {"tracking", st_tracking, un_tracking},
    {"particles", st_particles, un_particles},
};
enum { NSTAGES = sizeof stages / sizeof stages[0] };

static void pipeline_free(pipeline *p)
{
    for (size_t s = NSTAGES; s-- > 0;)
        stages[s].undo(p);
}

/* The unarmed pipeline works and gives what these molecules have. */
static void test_clean_run(void)
{
    pipeline p;
    mm_err err;
    memset(&p, 0, sizeof p);
    faults_arm(0);
    for (size_t s = 0; s < NSTAGES; s++)
        CHECK_MSG(stages[s].run(&p, &err) == MM_OK, "%s: %s", stages[s].name, err.msg);
    CHECK(p.voids && p.voids->n == 1);
    CHECK(p.tracks && p.tracks->n == 1);
    CHECK(p.names && p.names->n == p.a.sph->n);
    CHECK(p.shape && p.shape->n > 0);
    CHECK(p.morph && p.morph->frames == 4);
    pipeline_free(&p);
}

/* One attempt at stage s with its j-th allocation failing.  Returns 1 when
 * the failure was met (the stage's results are then undone), 0 when the
 * stage completed without reaching it (its results are kept). */
static int attempt(pipeline *p, size_t s, long j, long *problems)
{
    mm_err err;
    mm_err_clear(&err);
    faults_arm(j);
    int rc = stages[s].run(p, &err);
    int hit = faults_hit();
    faults_arm(0);
    if (!hit) {
        CHECK_MSG(rc == MM_OK, "%s, allocation %ld not reached, yet: %s", stages[s].name, j,
                  err.msg);
        return 0;
    }
    if (rc != MM_ENOMEM || err.code != MM_ENOMEM) {
        (*problems)++;
        fprintf(stderr, "%s, allocation %ld failed: status %s (%s), failed at\n",
                stages[s].name, j, mm_err_name(rc), rc ? err.msg : "the failure was swallowed");
        faults_print_where();
    }
    stages[s].undo(p);
    return 1;
}

static void test_every_fault(void)
{
    pipeline p;
    long covered[NSTAGES] = {0}, total = 0, problems = 0;
    memset(&p, 0, sizeof p);
    for (size_t s = 0; s < NSTAGES; s++) {
        long j = 1;
        while (attempt(&p, s, j, &problems))
            j++;
        covered[s] = j - 1;
        total += j - 1;
    }
    pipeline_free(&p);
    CHECK_INT(problems, 0);
    CHECK_INT(out_touched, 0);
    for (size_t s = 0; s < NSTAGES; s++)
        CHECK_MSG(covered[s] > 0, "%s: no allocation", stages[s].name);
    printf("fault points:");
    for (size_t s = 0; s < NSTAGES; s++)
        printf(" %s %ld,", stages[s].name, covered[s]);
    printf(" total %ld\n", total);
}

int main(void)
{
    omp_set_num_threads(1);
    RUN(test_clean_run);
    RUN(test_every_fault);
    return check_report();
}
