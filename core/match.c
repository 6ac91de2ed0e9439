/* core/match.c — mm_match: the mode decision, the final robust fit, the
 * statistics and the result (see core/match.h). */
#include "core/match.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/clock.h"
#include "core/match_impl.h"

void mm_match_opts_default(mm_match_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mode = MM_MATCH_AUTO;
    o->c1 = 1.0;
    o->w1 = 1.0;
    o->w2 = 1.0;
    o->tolerance = 0.5;
    o->local_nodes = 8;
    o->n_rotations = 4096;
    o->n_refine = 8;
    o->names_min = 0.9;
    o->seq_min_coverage = 0.5;
    mm_robust_opts_default(&o->robust);
}

static const char *const mode_names[] = {"auto", "names", "sequence", "shape"};

const char *mm_match_mode_name(int mode)
{
    return mode >= 0 && mode <= MM_MATCH_SHAPE ? mode_names[mode] : "?";
}

int mm_match_mode_parse(const char *name)
{
    for (int k = 0; k <= MM_MATCH_SHAPE; k++)
        if (name && strcmp(name, mode_names[k]) == 0)
            return k;
    return -1;
}

/* ---- pair vectors ---- */

int mm_pairvec_push(mm_pairvec *p, size_t a, size_t b)
{
    if (p->n == p->cap) {
        size_t nc = p->cap ? 2 * p->cap : 256;
        mm_match_pair *nv = mm_realloc_array(p->v, nc, sizeof *nv);
        if (!nv)
            return -1;
        p->v = nv;
        p->cap = nc;
    }
    p->v[p->n++] = (mm_match_pair){a, b};
    return 0;
}

static int pair_cmp(const void *x, const void *y)
{
    const mm_match_pair *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return p->b < q->b ? -1 : (p->b > q->b);
}

void mm_pairvec_sort(mm_pairvec *p)
{
    if (p->n)
        qsort(p->v, p->n, sizeof *p->v, pair_cmp);
}

void mm_pairvec_free(mm_pairvec *p)
{
    free(p->v);
    p->v = NULL;
    p->n = p->cap = 0;
}

/* ---- result ---- */

void mm_match_result_free(mm_match_result *r)
{
    if (!r)
        return;
    free(r->pairs);
    free(r->rigid);
    free(r->part_of);
    for (size_t s = 0; s < r->nsteps; s++)
        free(r->steps[s].pairs);
    free(r->steps);
    if (r->owns_ha)
        mm_hierarchy_free((mm_hierarchy *)r->ha);
    if (r->owns_hb)
        mm_hierarchy_free((mm_hierarchy *)r->hb);
    free(r);
}

const mm_match_level *mm_match_lod(const mm_match_result *r, size_t k)
{
    if (!r || r->nsteps == 0)
        return NULL;
    if (k == 0)
        return &r->steps[r->nsteps - 1];
    for (size_t s = r->nsteps; s-- > 0;)
        if (r->steps[s].level_a == k)
            return &r->steps[s];
    return NULL;
}

/* ---- checks ---- */

static int check_side(const mm_match_input *in, const char *which,
                      const mm_match_opts *o, mm_err *err)
{
    if (!in || !in->sph || !in->sph->xyz || !in->sph->r)
        return mm_err_set(err, MM_EINVAL, "match: side %s has no spheres", which);
    if (in->sph->n == 0)
        return mm_err_set(err, MM_EEMPTY, "match: side %s has no spheres", which);
    if (in->sel && in->sel->n != in->sph->n)
        return mm_err_set(err, MM_EINVAL,
                          "match: side %s has %zu selected atoms but %zu spheres",
                          which, in->sel->n, in->sph->n);
    if (in->sel && !in->mol)
        return mm_err_set(err, MM_EINVAL, "match: side %s has a selection "
                          "but no molecule", which);
    if (in->hier && (in->hier->nlevels == 0 || in->hier->count[0] != in->sph->n))
        return mm_err_set(err, MM_EINVAL,
                          "match: side %s: the hierarchy was not built from "
                          "its spheres", which);
    if (in->hier && o->c2 > 0.0 && in->hier->n_signatures == 0)
        return mm_err_set(err, MM_EINVAL, "match: side %s: topology weight "
                          "c2 needs a hierarchy with signatures", which);
    return MM_OK;
}

static int check_opts(const mm_match_opts *o, const mm_match_input *a,
                      const mm_match_input *b, mm_err *err)
{
    if (o->mode < MM_MATCH_AUTO || o->mode > MM_MATCH_SHAPE)
        return mm_err_set(err, MM_EINVAL, "match: unknown mode %d", o->mode);
    if (!(o->c1 >= 0 && o->c2 >= 0 && o->c3 >= 0 && o->c4 >= 0 &&
          o->w1 >= 0 && o->w2 >= 0 && o->tolerance > 0 &&
          isfinite(o->c1 + o->c2 + o->c3 + o->c4 + o->w1 + o->w2 + o->tolerance)))
        return mm_err_set(err, MM_EINVAL, "match: weights must be finite and "
                          ">= 0 and the tolerance > 0");
    if (o->n_rotations == 0 || o->n_rotations > 10000000)
        return mm_err_set(err, MM_EINVAL, "match: rotation samples must be "
                          "between 1 and 10000000");
    if (o->n_user && !o->user)
        return mm_err_set(err, MM_EINVAL, "match: user pairs missing");
    for (size_t k = 0; k < o->n_user; k++)
        if (o->user[k][0] >= a->sph->n || o->user[k][1] >= b->sph->n)
            return mm_err_set(err, MM_EINVAL, "match: user pair %zu (%zu, %zu) "
                              "is out of range", k + 1, o->user[k][0],
                              o->user[k][1]);
    if ((o->mode == MM_MATCH_NAMES || o->mode == MM_MATCH_SEQUENCE) &&
        (!a->sel || !b->sel))
        return mm_err_set(err, MM_EINVAL, "match: --match %s needs atom names "
                          "on both sides", mm_match_mode_name(o->mode));
    return MM_OK;
}

/* ---- statistics ---- */

static void degree_counts(mm_match_result *r, size_t na, size_t nb,
                          size_t *deg_a, size_t *deg_b)
{
    memset(deg_a, 0, na * sizeof *deg_a);
    memset(deg_b, 0, nb * sizeof *deg_b);
    for (size_t k = 0; k < r->n; k++) {
        deg_a[r->pairs[k].a]++;
        deg_b[r->pairs[k].b]++;
    }
    r->n_one_to_one = r->n_one_to_many = 0;
    r->unmatched_a = r->unmatched_b = 0;
    for (size_t k = 0; k < r->n; k++) {
        if (deg_a[r->pairs[k].a] == 1 && deg_b[r->pairs[k].b] == 1)
            r->n_one_to_one++;
        else
            r->n_one_to_many++;
    }
    for (size_t i = 0; i < na; i++)
        r->unmatched_a += deg_a[i] == 0;
    for (size_t j = 0; j < nb; j++)
        r->unmatched_b += deg_b[j] == 0;
}

static int pair_counts(mm_match_result *r, size_t na, size_t nb, mm_err *err)
{
    size_t *da = mm_alloc_array(na + 1, sizeof *da), *db = mm_alloc_array(nb + 1, sizeof *db);
    if (!da || !db) {
        free(da);
        free(db);
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    degree_counts(r, na, nb, da, db);
    free(da);
    free(db);
    return MM_OK;
}

/* After the fact, from the atoms; never used by the matchers. */
static void name_stats(const mm_match_input *a, const mm_match_input *b,
                       mm_match_result *r)
{
    r->have_names = a->sel && b->sel && r->n > 0;
    if (!r->have_names)
        return;
    size_t same_name = 0, same_res = 0;
    for (size_t k = 0; k < r->n; k++) {
        const mm_atom *x = &a->mol->atoms[a->sel->atom[r->pairs[k].a]];
        const mm_atom *y = &b->mol->atoms[b->sel->atom[r->pairs[k].b]];
        int res = strcmp(x->chain, y->chain) == 0 && x->resseq == y->resseq &&
                  x->icode == y->icode && strcmp(x->resname, y->resname) == 0;
        same_res += res;
        same_name += res && strcmp(x->name, y->name) == 0;
    }
    r->name_agreement = (double)same_name / (double)r->n;
    r->same_residue = (double)same_res / (double)r->n;
}

/* Shape: each part's pairs and, with names, its share in the same residue
 * (after the fact, like name_stats). */
static void part_stats(const mm_match_input *a, const mm_match_input *b,
                       mm_match_result *r)
{
    size_t same[MM_MATCH_MAX_PARTS] = {0};
    for (size_t p = 0; p < r->n_parts; p++)
        r->parts[p].pairs = 0;
    for (size_t k = 0; k < r->n && r->n_parts > 0; k++) {
        size_t p = r->part_of ? (size_t)r->part_of[r->pairs[k].a] : 0;
        r->parts[p].pairs++;
        if (!r->have_names)
            continue;
        const mm_atom *x = &a->mol->atoms[a->sel->atom[r->pairs[k].a]];
        const mm_atom *y = &b->mol->atoms[b->sel->atom[r->pairs[k].b]];
        same[p] += strcmp(x->chain, y->chain) == 0 && x->resseq == y->resseq &&
                   x->icode == y->icode && strcmp(x->resname, y->resname) == 0;
    }
    for (size_t p = 0; p < r->n_parts && r->have_names; p++)
        r->parts[p].same_residue =
            r->parts[p].pairs ? (double)same[p] / (double)r->parts[p].pairs : 0.0;
}

/* The robust rigid fit of A onto B over the final pairs. */
static int final_fit(const mm_match_input *a, const mm_match_input *b,
                     const mm_match_opts *o, mm_match_result *r, mm_err *err)
{
    double *pa = mm_alloc_array(r->n, 3 * sizeof *pa);
    double *pb = mm_alloc_array(r->n, 3 * sizeof *pb);
    r->rigid = mm_alloc_array(r->n + 1, 1);
    int rc = MM_OK;
    if (!pa || !pb || !r->rigid) {
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        goto done;
    }
    for (size_t k = 0; k < r->n; k++) {
        memcpy(pa + 3 * k, a->sph->xyz + 3 * r->pairs[k].a, 3 * sizeof *pa);
        memcpy(pb + 3 * k, b->sph->xyz + 3 * r->pairs[k].b, 3 * sizeof *pb);
    }
    mm_robust_opts ro = o->robust;
    ro.flags = o->scale ? MM_ALIGN_SCALE : 0;
    mm_robust_result rr;
    rc = mm_align_robust(r->n, pa, pb, NULL, &ro, &rr, r->rigid, err);
    if (rc != MM_OK)
        goto done;
    r->xf = rr.fit.xf;
    r->n_rigid = rr.n_inliers;
    r->rmsd_rigid = rr.fit.rmsd_after;
    r->rmsd_after = rr.rmsd_all;
    mm_xform id;
    mm_xform_identity(&id);
    r->rmsd_before = mm_align_rmsd(r->n, pa, pb, NULL, &id);
done:
    free(pa);
    free(pb);
    return rc;
}

/* The pairs whose two atoms have different names (after swaps that may
 * have gone back and forth: only the final state counts). */
static size_t count_twins(const mm_match_input *a, const mm_match_input *b,
                          const mm_match_result *r)
{
    size_t n = 0;
    for (size_t k = 0; k < r->n; k++)
        n += strcmp(a->mol->atoms[a->sel->atom[r->pairs[k].a]].name,
                    b->mol->atoms[b->sel->atom[r->pairs[k].b]].name) != 0;
    return n;
}

/* Names and sequence: symmetric side-chain names swapped where the fit
 * says so, then the fit again on the corrected pairs. */
static int fix_symmetric_names(const mm_match_input *a, const mm_match_input *b,
                               const mm_match_opts *o, mm_match_result *r,
                               mm_err *err)
{
    /* until the refitted superposition agrees with every choice (a swap
     * moves the fit a little, which may tip another residue) */
    int rc = MM_OK;
    for (int round = 0; round < 4 && rc == MM_OK; round++) {
        size_t sw = mm_match_symmetric_swaps(a, b, &r->xf, r->pairs, r->n);
        if (sw == 0)
            break;
        r->symmetric_swaps += sw;
        free(r->rigid);
        r->rigid = NULL;
        rc = final_fit(a, b, o, r, err);
    }
    if (rc != MM_OK || r->symmetric_swaps == 0)
        return rc;
    r->symmetric_swaps = count_twins(a, b, r);
    size_t len = strlen(r->why);
    snprintf(r->why + len, sizeof r->why - len, "; %zu symmetric side-chain "
             "atoms (Phe/Tyr rings, Asp/Glu/Arg ends) paired with their twin",
             r->symmetric_swaps);
    return MM_OK;
}

/* ---- the mode decision ---- */

static size_t smaller(const mm_match_input *a, const mm_match_input *b)
{
    return a->sph->n < b->sph->n ? a->sph->n : b->sph->n;
}

static int run_names(const mm_match_input *a, const mm_match_input *b,
                     mm_match_result *r, mm_pairvec *pv, mm_err *err)
{
    size_t uniq = 0;
    int rc = mm_match_by_names(a, b, pv, &uniq, err);
    if (rc != MM_OK)
        return rc;
    r->names_share = (double)uniq / (double)smaller(a, b);
    return MM_OK;
}

static int run_sequence(const mm_match_input *a, const mm_match_input *b,
                        mm_match_result *r, mm_pairvec *pv, mm_err *err)
{
    mm_seq_stats st;
    int rc = mm_match_by_sequence(a, b, pv, &st, err);
    if (rc != MM_OK)
        return rc;
    r->residues_aligned = st.residues_aligned;
    r->seq_coverage = st.coverage;
    r->seq_identity = st.identity;
    return MM_OK;
}

static void why_names(mm_match_result *r, size_t n_small, size_t uniq)
{
    snprintf(r->why, sizeof r->why,
             "names: %zu of %zu atoms of the smaller side (%.0f%%) have a "
             "same-named partner", uniq, n_small, 100.0 * r->names_share);
}

static void why_sequence(mm_match_result *r, const char *prefix)
{
    snprintf(r->why, sizeof r->why,
             "%ssequence: %zu residues aligned (%.0f%% of the smaller "
             "side's polymer residues, %.0f%% identical)", prefix,
             r->residues_aligned, 100.0 * r->seq_coverage,
             100.0 * r->seq_identity);
}

/* auto: names, else sequence, else shape; pv holds the chosen pairs except
 * for shape (then *mode is set and pv left empty). */
static int decide_auto(const mm_match_input *a, const mm_match_input *b,
                       const mm_match_opts *o, mm_match_result *r,
                       mm_pairvec *pv, mm_err *err)
{
    char names_note[160] = "no atom names";
    if (a->sel && b->sel) {
        int rc = run_names(a, b, r, pv, err);
        if (rc != MM_OK)
            return rc;
        size_t uniq = (size_t)llround(r->names_share * (double)smaller(a, b));
        size_t conflicts = 0;
        rc = mm_match_residue_conflicts(a, b, &conflicts, err);
        if (rc != MM_OK)
            return rc;
        if (r->names_share >= o->names_min && conflicts == 0) {
            r->mode = MM_MATCH_NAMES;
            why_names(r, smaller(a, b), uniq);
            return MM_OK;
        }
        if (r->names_share >= o->names_min)
            snprintf(names_note, sizeof names_note, "%.0f%% of the smaller "
                     "side's atoms have a same-named partner, but %zu "
                     "residue%s differ%s in name at the same number",
                     100.0 * r->names_share, conflicts, conflicts == 1 ? "" : "s",
                     conflicts == 1 ? "s" : "");
        else
            snprintf(names_note, sizeof names_note, "only %.0f%% of the "
                     "smaller side's atoms have a same-named partner",
                     100.0 * r->names_share);
        pv->n = 0;
        mm_seq_stats st;
        rc = mm_match_by_sequence(a, b, pv, &st, err);
        if (rc != MM_OK)
            return rc;
        r->residues_aligned = st.residues_aligned;
        r->seq_coverage = st.coverage;
        r->seq_identity = st.identity;
        if (st.polymers && st.coverage >= o->seq_min_coverage && pv->n > 0) {
            r->mode = MM_MATCH_SEQUENCE;
            char pre[200];
            snprintf(pre, sizeof pre, "%s; ", names_note);
            why_sequence(r, pre);
            return MM_OK;
        }
        snprintf(names_note + strlen(names_note),
                 sizeof names_note - strlen(names_note), "%s",
                 st.polymers ? ", sequence alignment covers too little"
                             : ", not both polymers");
        pv->n = 0;
    }
    r->mode = MM_MATCH_SHAPE;
    snprintf(r->why, sizeof r->why, "shape: %s", names_note);
    return MM_OK;
}

static int choose_and_pair(const mm_match_input *a, const mm_match_input *b,
                           const mm_match_opts *o, mm_match_result *r,
                           mm_pairvec *pv, mm_err *err)
{
    int rc = MM_OK;
    double t0 = mm_clock_now();
    r->mode = o->mode;
    if (o->mode == MM_MATCH_AUTO)
        rc = decide_auto(a, b, o, r, pv, err);
    else if (o->mode == MM_MATCH_NAMES) {
        rc = run_names(a, b, r, pv, err);
        if (rc == MM_OK)
            why_names(r, smaller(a, b),
                      (size_t)llround(r->names_share * (double)smaller(a, b)));
    } else if (o->mode == MM_MATCH_SEQUENCE) {
        rc = run_sequence(a, b, r, pv, err);
        if (rc == MM_OK)
            why_sequence(r, "");
    } else {
        snprintf(r->why, sizeof r->why, "shape: requested");
    }
    r->t_matching = mm_clock_now() - t0;
    if (rc == MM_OK && r->mode == MM_MATCH_SHAPE) {
        char note[sizeof r->why];
        memcpy(note, r->why, sizeof note);
        rc = mm_match_by_shape(a, b, o, r, pv, err);
        if (rc == MM_OK)
            snprintf(r->why, sizeof r->why, "%.400s; %.0f%% of A's centres inside "
                     "B's union after the global alignment", note,
                     100.0 * r->overlap);
    }
    if (rc == MM_OK && pv->n == 0)
        rc = mm_err_set(err, MM_EEMPTY, "match: %s found no pair",
                        mm_match_mode_name(r->mode));
    return rc;
}

int mm_match(const mm_match_input *a, const mm_match_input *b,
             const mm_match_opts *o, mm_match_result **out, mm_err *err)
{
    mm_match_opts def;
    if (!o) {
        mm_match_opts_default(&def);
        o = &def;
    }
    double t0 = mm_clock_now();
    int rc = check_side(a, "A", o, err);
    if (rc == MM_OK) rc = check_side(b, "B", o, err);
    if (rc == MM_OK) rc = check_opts(o, a, b, err);
    if (rc != MM_OK)
        return rc;
    mm_match_result *r = calloc(1, sizeof *r);
    mm_pairvec pv = {0};
    if (!r)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    rc = choose_and_pair(a, b, o, r, &pv, err);
    if (rc != MM_OK)
        goto fail;
    r->n = pv.n;
    r->pairs = pv.v;
    pv.v = NULL;
    rc = final_fit(a, b, o, r, err);
    if (rc == MM_OK && r->mode != MM_MATCH_SHAPE)
        rc = fix_symmetric_names(a, b, o, r, err);
    if (rc == MM_OK)
        rc = pair_counts(r, a->sph->n, b->sph->n, err);
    if (rc != MM_OK)
        goto fail;
    name_stats(a, b, r);
    part_stats(a, b, r);
    r->t_total = mm_clock_now() - t0;
    *out = r;
    return MM_OK;
fail:
    mm_pairvec_free(&pv);
    mm_match_result_free(r);
    return rc;
}
