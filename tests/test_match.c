/* tests/test_match.c — core/match: names, sequence and shape matching.
 *
 * Ground truths we did not write: the two AdK files list the same atoms in
 * the same order (pair i of one is atom i of the other); the CHK1 files
 * share UniProt numbering (an aligned residue keeps its number); rigid
 * copies made here know their own rotation and permutation; the topology
 * case is built so that only the Betti numbers tell the parts apart.
 */
#include "core/match.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/build.h"
#include "formats/read.h"
#include "tests/check.h"

typedef struct side {
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
} side;

static int load_mol(mm_mol *mol, side *s)
{
    mm_err err;
    mm_policy p;
    mm_policy_default(&p);
    s->mol = mol;
    if (mm_select(mol, &p, &s->sel, &err) != MM_OK ||
        mm_select_spheres(mol, s->sel, 0.0, &s->sph, NULL, 0, &err) != MM_OK) {
        fprintf(stderr, "select: %s\n", err.msg);
        return -1;
    }
    return 0;
}

static int load(const char *path, side *s)
{
    mm_err err;
    mm_mol *mol = NULL;
    memset(s, 0, sizeof *s);
    if (mm_read(path, NULL, &mol, &err) != MM_OK) {
        fprintf(stderr, "read %s: %s\n", path, err.msg);
        return -1;
    }
    return load_mol(mol, s);
}

static void side_free(side *s)
{
    mm_spheres_free(s->sph);
    mm_selection_free(s->sel);
    mm_mol_free(s->mol);
    memset(s, 0, sizeof *s);
}

/* ---- deterministic randomness (SplitMix64) ---- */

static uint64_t rng_state;

/* Every test starts from its own seed, so that one test's draws do not
 * depend on which tests ran before it. */
static void seed(uint64_t s)
{
    rng_state = 0x2545F4914F6CDD1Dull ^ (s * 0x9E3779B97F4A7C15ull);
}

static double urand(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

static double nrand(void)
{
    double u = urand() + 1e-300, v = urand();
    return sqrt(-2.0 * log(u)) * cos(2.0 * 3.14159265358979323846 * v);
}

static void random_rotation(double R[9])
{
    double q[4] = {nrand(), nrand(), nrand(), nrand()};
    mm_align_quat_to_rotation(q, R);
}

/* ---- checks shared by several tests ---- */

/* Every sphere of both sides in a pair, and no pair whose two ends both
 * have another partner. */
static void check_invariants(const mm_match_pair *p, size_t n, size_t na,
                             size_t nb, const char *what)
{
    size_t *da = calloc(na, sizeof *da), *db = calloc(nb, sizeof *db);
    size_t bad = 0, lonely_a = 0, lonely_b = 0;
    for (size_t k = 0; k < n; k++) {
        da[p[k].a]++;
        db[p[k].b]++;
    }
    for (size_t k = 0; k < n; k++)
        bad += da[p[k].a] > 1 && db[p[k].b] > 1;
    for (size_t i = 0; i < na; i++)
        lonely_a += da[i] == 0;
    for (size_t j = 0; j < nb; j++)
        lonely_b += db[j] == 0;
    CHECK_MSG(bad == 0, "%s: %zu many-to-many pairs", what, bad);
    CHECK_MSG(lonely_a == 0 && lonely_b == 0, "%s: %zu spheres of A and %zu "
              "of B without a pair", what, lonely_a, lonely_b);
    free(da);
    free(db);
}

static void check_all_levels(const mm_match_result *r)
{
    for (size_t s = 0; s < r->nsteps; s++) {
        const mm_match_level *lv = &r->steps[s];
        char what[64];
        snprintf(what, sizeof what, "step %zu (levels %zu/%zu)", s,
                 lv->level_a, lv->level_b);
        check_invariants(lv->pairs, lv->n, r->ha->count[lv->level_a],
                         r->hb->count[lv->level_b], what);
    }
}

static int match(const mm_match_input *a, const mm_match_input *b,
                 const mm_match_opts *o, mm_match_result **r)
{
    mm_err err;
    int rc = mm_match(a, b, o, r, &err);
    CHECK_MSG(rc == MM_OK, "mm_match: %s", err.msg);
    return rc;
}

/* ---- 1. AdK closed -> open: auto picks names ---- */

/* Pair (i, j) joins an atom to its symmetric twin in the same residue:
 * both in a Phe/Tyr/Asp/Glu/Arg, names differing in the last digit only. */
static void check_twin(const side *a, const side *b, size_t i, size_t j)
{
    const mm_atom *x = &a->mol->atoms[a->sel->atom[i]];
    const mm_atom *y = &b->mol->atoms[b->sel->atom[j]];
    static const char *const res[] = {"PHE", "TYR", "ASP", "GLU", "ARG"};
    int known = 0;
    for (size_t k = 0; k < sizeof res / sizeof res[0]; k++)
        known |= !strcmp(x->resname, res[k]);
    size_t len = strlen(x->name);
    CHECK_MSG(known && x->resseq == y->resseq && !strcmp(x->resname, y->resname) &&
                  len == 3 && strlen(y->name) == 3 && !strncmp(x->name, y->name, 2) &&
                  x->name[2] != y->name[2],
              "%s %d %s paired with %s %d %s", x->resname, x->resseq, x->name,
              y->resname, y->resseq, y->name);
}

/* B is A with every Phe ring's CD1/CD2 and CE1/CE2 names exchanged (the
 * coordinates untouched): names alone would pair each ring atom with its
 * mirror across the ring axis; the swap puts every atom on itself. */
static void test_flipped_rings(void)
{
    side a, b;
    if (load(check_data("adk/adk_closed.pdb"), &a) || load(check_data("adk/adk_closed.pdb"), &b)) {
        CHECK(0);
        return;
    }
    size_t rings = 0;
    for (size_t i = 0; i < b.mol->natoms; i++) {
        mm_atom *x = &b.mol->atoms[i];
        if (strcmp(x->resname, "PHE") || (strncmp(x->name, "CD", 2) && strncmp(x->name, "CE", 2)))
            continue;
        x->name[2] = x->name[2] == '1' ? '2' : '1';
        rings += !strcmp(x->name, "CD1");
    }
    mm_match_input ia = {a.mol, a.sel, a.sph, NULL}, ib = {b.mol, b.sel, b.sph, NULL};
    mm_match_opts o;
    mm_match_opts_default(&o);
    o.mode = MM_MATCH_NAMES;
    mm_match_result *r = NULL;
    CHECK(rings > 0);
    if (match(&ia, &ib, &o, &r) == MM_OK) {
        CHECK_INT(r->symmetric_swaps, 4 * rings);
        CHECK_MSG(r->rmsd_after < 1e-9, "rmsd after %g", r->rmsd_after);
        size_t own = 0;
        for (size_t k = 0; k < r->n; k++)
            own += r->pairs[k].a == r->pairs[k].b;
        CHECK_INT(own, r->n);
    }
    mm_match_result_free(r);
    side_free(&a);
    side_free(&b);
}

static void test_adk_names(void)
{
    side a, b;
    if (load(check_data("adk/adk_closed.pdb"), &a) || load(check_data("adk/adk_open.pdb"), &b)) {
        CHECK(0);
        return;
    }
    CHECK_INT(a.sph->n, 1656);
    CHECK_INT(b.sph->n, 1656);
    mm_match_input ia = {a.mol, a.sel, a.sph, NULL}, ib = {b.mol, b.sel, b.sph, NULL};
    mm_match_result *r = NULL;
    if (match(&ia, &ib, NULL, &r) == MM_OK) {
        CHECK_INT(r->mode, MM_MATCH_NAMES);
        CHECK_INT(r->n, 1656);
        size_t own = 0;
        for (size_t k = 0; k < r->n; k++) {
            own += r->pairs[k].a == k && r->pairs[k].b == k;
            if (r->pairs[k].b != k)
                check_twin(&a, &b, r->pairs[k].a, r->pairs[k].b);
        }
        /* same names but for the symmetric twins whose swap the fit took */
        CHECK_INT(own + r->symmetric_swaps, 1656);
        CHECK(r->symmetric_swaps > 0);
        CHECK_INT(r->n_one_to_one, 1656);
        CHECK_NEAR(r->name_agreement, 1.0 - (double)r->symmetric_swaps / 1656.0, 1e-12);
        CHECK(r->n_rigid > 500 && r->n_rigid < 1656);
        CHECK(r->rmsd_rigid < 2.0 && r->rmsd_after > r->rmsd_rigid);
        printf("adk names: %s; rigid part %zu atoms, RMSD %.3f (all %.3f, "
               "before %.3f)\n", r->why, r->n_rigid, r->rmsd_rigid,
               r->rmsd_after, r->rmsd_before);
        check_invariants(r->pairs, r->n, a.sph->n, b.sph->n, "adk names");
    }
    mm_match_result_free(r);
    side_free(&a);
    side_free(&b);
}

/* ---- 2. AdK by shape only ---- */

/* The best core superposition that names give: robust fit on (i, i). */
static int adk_reference(const side *a, const side *b, mm_xform *xf)
{
    mm_robust_result rr;
    mm_err err;
    int rc = mm_align_robust(a->sph->n, a->sph->xyz, b->sph->xyz, NULL, NULL,
                             &rr, NULL, &err);
    if (rc == MM_OK)
        *xf = rr.fit.xf;
    return rc;
}

static void name_agreement(const side *a, const side *b, const mm_match_result *r,
                           double *exact, double *residue)
{
    size_t e = 0, s = 0;
    for (size_t k = 0; k < r->n; k++) {
        const mm_atom *x = &a->mol->atoms[a->sel->atom[r->pairs[k].a]];
        const mm_atom *y = &b->mol->atoms[b->sel->atom[r->pairs[k].b]];
        int res = x->resseq == y->resseq && strcmp(x->chain, y->chain) == 0;
        s += res;
        e += res && strcmp(x->name, y->name) == 0;
    }
    *exact = (double)e / (double)r->n;
    *residue = (double)s / (double)r->n;
}

static void report_shape(const char *what, const mm_match_result *r)
{
    printf("%s: %zu pairs (%zu one-to-one, %zu one-to-many), rigid %zu, "
           "overlap %.3f; time hierarchy %.3f s, signatures %.3f s, "
           "alignment %.3f s, matching %.3f s, total %.3f s\n", what, r->n,
           r->n_one_to_one, r->n_one_to_many, r->n_rigid, r->overlap,
           r->t_hierarchy, r->t_signatures, r->t_alignment, r->t_matching,
           r->t_total);
}

static void same_pairs(const mm_match_result *x, const mm_match_result *y)
{
    int same = x->n == y->n &&
               memcmp(x->pairs, y->pairs, x->n * sizeof *x->pairs) == 0 &&
               memcmp(&x->xf, &y->xf, sizeof x->xf) == 0;
    CHECK_MSG(same, "two runs differ");
}

static void test_adk_shape(void)
{
    side a, b;
    if (load(check_data("adk/adk_closed.pdb"), &a) || load(check_data("adk/adk_open.pdb"), &b)) {
        CHECK(0);
        return;
    }
    mm_xform ref;
    CHECK(adk_reference(&a, &b, &ref) == MM_OK);
    /* No molecule, no selection: the matcher cannot see a name. */
    mm_match_input ia = {NULL, NULL, a.sph, NULL}, ib = {NULL, NULL, b.sph, NULL};
    mm_match_result *r = NULL, *r2 = NULL;
    if (match(&ia, &ib, NULL, &r) == MM_OK) {
        CHECK_INT(r->mode, MM_MATCH_SHAPE);
        CHECK(!r->have_names);
        double ang = mm_align_rotation_angle(r->xf.R, ref.R);
        double ang_g = mm_align_rotation_angle(r->xf_global.R, ref.R);
        CHECK_MSG(ang < 2.0, "rotation %.2f degrees from the core fit", ang);
        double exact, residue;
        name_agreement(&a, &b, r, &exact, &residue);
        printf("adk shape: rotation %.2f deg from the names core fit (global "
               "alignment %.2f deg); %.1f%% exact names, %.1f%% same residue\n",
               ang, ang_g, 100.0 * exact, 100.0 * residue);
        report_shape("adk shape", r);
        check_invariants(r->pairs, r->n, a.sph->n, b.sph->n, "adk shape");
        check_all_levels(r);
        if (match(&ia, &ib, NULL, &r2) == MM_OK)
            same_pairs(r, r2);
    }
    mm_match_result_free(r);
    mm_match_result_free(r2);
    side_free(&a);
    side_free(&b);
}

/* ---- 3. rigid recovery ---- */

/* B = spheres of a, rotated by R, moved, jittered by sigma and shuffled;
 * perm[i] is the B index of A's sphere i. */
static mm_spheres *rigid_copy(const mm_spheres *a, const double R[9],
                              double sigma, size_t *perm)
{
    mm_spheres *b = NULL;
    if (mm_spheres_create(a->n, &b, NULL) != MM_OK)
        return NULL;
    for (size_t i = 0; i < a->n; i++)
        perm[i] = i;
    for (size_t i = a->n; i > 1; i--) {
        size_t j = (size_t)(urand() * (double)i), t = perm[i - 1];
        perm[i - 1] = perm[j];
        perm[j] = t;
    }
    mm_xform xf = {.scale = 1.0, .t = {30.0 * urand() - 15, 30.0 * urand() - 15,
                                        30.0 * urand() - 15}};
    memcpy(xf.R, R, sizeof xf.R);
    for (size_t i = 0; i < a->n; i++) {
        double *p = b->xyz + 3 * perm[i];
        mm_xform_apply(&xf, a->xyz + 3 * i, p);
        for (int k = 0; k < 3; k++)
            p[k] += sigma * nrand();
        b->r[perm[i]] = a->r[i];
    }
    return b;
}

/* A protein-like blob: three lobes (domains) of radii ball, 0.75 ball and
 * 0.55 ball at random places, filled with centres none closer than 2.6 Å
 * to another, radii 1.5 to 2.1 Å (so neighbours overlap). */
static mm_spheres *random_blob(size_t n, double ball)
{
    mm_spheres *s = NULL;
    if (mm_spheres_create(n, &s, NULL) != MM_OK)
        return NULL;
    double lobe[3][4];
    for (int l = 0; l < 3; l++) {
        lobe[l][3] = ball * (l == 0 ? 1.0 : l == 1 ? 0.75 : 0.55);
        for (int k = 0; k < 3; k++)
            lobe[l][k] = l == 0 ? 0.0 : 0.9 * ball * nrand();
    }
    size_t m = 0;
    for (int tries = 0; m < n && tries < 1000000; tries++) {
        int l = (int)(3.0 * urand());
        double p[3], r2 = 0.0;
        for (int k = 0; k < 3; k++) {
            double d = lobe[l][3] * (2.0 * urand() - 1.0);
            p[k] = lobe[l][k] + d;
            r2 += d * d;
        }
        int ok = r2 < lobe[l][3] * lobe[l][3];
        for (size_t j = 0; ok && j < m; j++) {
            double e2 = 0.0;
            for (int k = 0; k < 3; k++)
                e2 += (p[k] - s->xyz[3 * j + k]) * (p[k] - s->xyz[3 * j + k]);
            ok = e2 > 2.6 * 2.6;
        }
        if (ok) {
            memcpy(s->xyz + 3 * m, p, sizeof p);
            s->r[m] = 1.5 + 0.3 * (double)(m % 3);
            m++;
        }
    }
    s->n = m;
    return s;
}

/* exact: pairs must be the true ones; otherwise (symmetric shapes) a pair
 * is right when the fitted transform puts A's sphere within 0.5 Å of its
 * partner — any symmetry of the shape is an equally true answer. */
static void rigid_case(const char *what, const mm_spheres *a, int exact)
{
    double R[9];
    random_rotation(R);
    size_t *perm = malloc(a->n * sizeof *perm);
    mm_spheres *b = rigid_copy(a, R, 0.15, perm);
    mm_match_input ia = {NULL, NULL, a, NULL}, ib = {NULL, NULL, b, NULL};
    mm_match_result *r = NULL;
    if (b && match(&ia, &ib, NULL, &r) == MM_OK) {
        size_t good = 0;
        for (size_t k = 0; k < r->n; k++) {
            double p[3], d2 = 0.0;
            mm_xform_apply(&r->xf, a->xyz + 3 * r->pairs[k].a, p);
            for (int c = 0; c < 3; c++)
                d2 += pow(p[c] - b->xyz[3 * r->pairs[k].b + c], 2);
            good += exact ? perm[r->pairs[k].a] == r->pairs[k].b : d2 < 0.25;
        }
        double share = (double)good / (double)r->n;
        double ang = mm_align_rotation_angle(r->xf.R, R);
        printf("rigid %s (%zu spheres): rotation error %.3f deg, %.1f%% pairs "
               "%s, %zu one-to-many\n", what, a->n, ang, 100.0 * share,
               exact ? "true" : "within 0.5 A", r->n_one_to_many);
        if (exact)
            CHECK_MSG(ang < 3.0, "%s: rotation off by %.2f degrees", what, ang);
        CHECK_MSG(share >= 0.95, "%s: only %.1f%% pairs right", what, 100 * share);
        check_invariants(r->pairs, r->n, a->n, b->n, what);
    }
    mm_match_result_free(r);
    mm_spheres_free(b);
    free(perm);
}

static void rigid_built(const char *what, mm_mol *mol, int exact)
{
    side s;
    memset(&s, 0, sizeof s);
    if (!mol || load_mol(mol, &s)) {
        CHECK(0);
        return;
    }
    rigid_case(what, s.sph, exact);
    side_free(&s);
}

static void test_rigid_recovery(void)
{
    seed(3);
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_build_polyala(40, -57.0, -47.0, &m, &err) == MM_OK);
    rigid_built("polyala helix", m, 1);
    m = NULL;
    CHECK(mm_build_polyala(30, -120.0, 130.0, &m, &err) == MM_OK);
    rigid_built("polyala strand", m, 1);
    m = NULL;
    CHECK(mm_build_c60(1.42, &m, &err) == MM_OK);
    rigid_built("c60", m, 0);
    m = NULL;
    CHECK(mm_build_nanotube(6, 6, 20.0, &m, &err) == MM_OK);
    rigid_built("nanotube", m, 0);
    for (int k = 0; k < 3; k++) {
        mm_spheres *blob = random_blob(300 + 100 * (size_t)k, 12.0 + 1.0 * k);
        if (blob)
            rigid_case("random blob", blob, 1);
        mm_spheres_free(blob);
    }
    side adk;
    if (load(check_data("adk/adk_closed.pdb"), &adk) == 0)
        rigid_case("adk closed", adk.sph, 1);
    side_free(&adk);
}

/* ---- 4. topology steers the global alignment ---- */

/* n balls of radius rad on a circle of radius rr (a tube with a hole), or
 * filling a disc of radius rd (a sunflower spiral: even density, no hole),
 * in the plane z = 0 around x = cx.  tag marks the spheres of the part. */
static size_t add_ring(mm_spheres *s, size_t at, size_t n, double cx,
                       double rr, double rad, int *tag, int t)
{
    for (size_t i = 0; i < n; i++) {
        double a = 2 * 3.14159265358979323846 * (double)i / (double)n;
        double *p = s->xyz + 3 * (at + i);
        p[0] = cx + rr * cos(a);
        p[1] = rr * sin(a);
        p[2] = 0.0;
        s->r[at + i] = rad;
        tag[at + i] = t;
    }
    return at + n;
}

static size_t add_disc(mm_spheres *s, size_t at, size_t n, double cx,
                       double rd, double rad, int *tag, int t)
{
    const double golden = 2.39996322972865332;
    for (size_t i = 0; i < n; i++) {
        double r = rd * sqrt(((double)i + 0.5) / (double)n), a = golden * (double)i;
        double *p = s->xyz + 3 * (at + i);
        p[0] = cx + r * cos(a);
        p[1] = r * sin(a);
        p[2] = 0.0;
        s->r[at + i] = rad;
        tag[at + i] = t;
    }
    return at + n;
}

/* A: a big ring on the left, a small solid disc on the right.  B: a big
 * solid disc on the left, a small ring on the right, then moved.  By
 * volume A's ring lies best inside B's big disc (its centres are all
 * covered), so geometry keeps the orientation and pairs the ring with the
 * disc; the rings correspond only after a half turn, which topology (one
 * hole each side) asks for.  Every part has 32 spheres, so that each
 * hierarchy's root has the two parts as its children. */
static void build_topology_case(mm_spheres **a, int **tag_a, mm_spheres **b,
                                int **tag_b)
{
    mm_spheres_create(64, a, NULL);
    mm_spheres_create(64, b, NULL);
    *tag_a = calloc(64, sizeof **tag_a);
    *tag_b = calloc(64, sizeof **tag_b);
    add_disc(*a, add_ring(*a, 0, 32, -10.0, 4.0, 1.0, *tag_a, 1), 32, 10.0,
             2.5, 1.0, *tag_a, 0);
    add_ring(*b, add_disc(*b, 0, 32, -10.0, 5.0, 1.4, *tag_b, 0), 32, 10.0,
             2.5, 0.9, *tag_b, 1);
    double R[9];
    random_rotation(R);
    mm_xform xf = {.scale = 1.0, .t = {5.0, -3.0, 7.0}};
    memcpy(xf.R, R, sizeof R);
    mm_xform_apply_n(&xf, 64, (*b)->xyz, (*b)->xyz);
}

/* Share of A's ring spheres paired with B's ring spheres. */
static double ring_to_ring(const mm_match_result *r, const int *ta, const int *tb)
{
    size_t ring = 0, right = 0;
    for (size_t k = 0; k < r->n; k++) {
        if (!ta[r->pairs[k].a])
            continue;
        ring++;
        right += tb[r->pairs[k].b] == 1;
    }
    return ring ? (double)right / (double)ring : 0.0;
}

static void test_topology_steers(void)
{
    seed(getenv("MM_SEED") ? (uint64_t)atol(getenv("MM_SEED")) : 4);
    mm_spheres *a = NULL, *b = NULL;
    int *ta = NULL, *tb = NULL;
    build_topology_case(&a, &ta, &b, &tb);
    mm_match_input ia = {NULL, NULL, a, NULL}, ib = {NULL, NULL, b, NULL};
    mm_match_opts o;
    mm_match_opts_default(&o);
    mm_match_result *geo = NULL, *topo = NULL;
    if (match(&ia, &ib, &o, &geo) == MM_OK) {
        double s = ring_to_ring(geo, ta, tb);
        printf("topology case, c2 = 0: %.1f%% of A's ring paired with B's ring\n",
               100.0 * s);
        /* The case must fool geometry, or the next check proves nothing. */
        CHECK_MSG(s < 0.5, "geometry alone already pairs the rings (%.2f)", s);
    }
    o.c2 = 1.0;
    if (match(&ia, &ib, &o, &topo) == MM_OK) {
        double s = ring_to_ring(topo, ta, tb);
        printf("topology case, c2 = 1: %.1f%% of A's ring paired with B's ring; "
               "root signatures A (%ld, %ld), B (%ld, %ld)\n", 100.0 * s,
               topo->ha->level[topo->ha->nlevels - 1][0].beta1,
               topo->ha->level[topo->ha->nlevels - 1][0].beta2,
               topo->hb->level[topo->hb->nlevels - 1][0].beta1,
               topo->hb->level[topo->hb->nlevels - 1][0].beta2);
        CHECK_MSG(s >= 0.9, "topology did not pair the rings (%.2f)", s);
        check_invariants(topo->pairs, topo->n, a->n, b->n, "topology");
        check_all_levels(topo);
    }
    mm_match_result_free(geo);
    mm_match_result_free(topo);
    mm_spheres_free(a);
    mm_spheres_free(b);
    free(ta);
    free(tb);
}

/* ---- user pairs pick one of C60's 60 equally good rotations ---- */

static void test_user_pairs(void)
{
    seed(5);
    mm_mol *m = NULL;
    side s;
    mm_err err;
    if (mm_build_c60(1.42, &m, &err) != MM_OK || load_mol(m, &s)) {
        CHECK(0);
        return;
    }
    double R[9];
    random_rotation(R);
    size_t *perm = malloc(s.sph->n * sizeof *perm);
    mm_spheres *b = rigid_copy(s.sph, R, 0.05, perm);
    size_t user[3][2] = {{0, perm[0]}, {17, perm[17]}, {42, perm[42]}};
    mm_match_opts o;
    mm_match_opts_default(&o);
    o.c4 = 1.0;
    o.user = (const size_t(*)[2])user;
    o.n_user = 3;
    mm_match_input ia = {NULL, NULL, s.sph, NULL}, ib = {NULL, NULL, b, NULL};
    mm_match_result *r = NULL;
    if (b && match(&ia, &ib, &o, &r) == MM_OK) {
        size_t good = 0;
        for (size_t k = 0; k < r->n; k++)
            good += perm[r->pairs[k].a] == r->pairs[k].b;
        double ang = mm_align_rotation_angle(r->xf.R, R);
        printf("c60 with 3 user pairs: rotation error %.3f deg, %zu of %zu "
               "pairs true\n", ang, good, r->n);
        CHECK_MSG(ang < 3.0, "rotation off by %.2f degrees", ang);
        CHECK(good >= (size_t)(0.95 * (double)r->n));
    }
    mm_match_result_free(r);
    mm_spheres_free(b);
    free(perm);
    side_free(&s);
}

/* ---- 5. CHK1: auto picks sequence ---- */

static void test_chk1_sequence(void)
{
    side a, b;
    if (load(check_data("chk1/3ot3.pdb"), &a) || load(check_data("chk1/5opb.pdb"), &b)) {
        CHECK(0);
        return;
    }
    mm_match_input ia = {a.mol, a.sel, a.sph, NULL}, ib = {b.mol, b.sel, b.sph, NULL};
    mm_match_result *r = NULL;
    if (match(&ia, &ib, NULL, &r) == MM_OK) {
        CHECK_INT(r->mode, MM_MATCH_SEQUENCE);
        printf("chk1 3ot3 -> 5opb: %s; %zu atom pairs, rigid %zu (RMSD %.3f)\n",
               r->why, r->n, r->n_rigid, r->rmsd_rigid);
        CHECK(r->residues_aligned >= 250);
        size_t same_num = 0, same_name = 0;
        for (size_t k = 0; k < r->n; k++) {
            const mm_atom *x = &a.mol->atoms[a.sel->atom[r->pairs[k].a]];
            const mm_atom *y = &b.mol->atoms[b.sel->atom[r->pairs[k].b]];
            same_num += x->resseq == y->resseq;
            same_name += strcmp(x->name, y->name) == 0;
        }
        CHECK_INT(same_name + r->symmetric_swaps, r->n);
        CHECK(r->symmetric_swaps > 0 && r->symmetric_swaps % 2 == 0);
        CHECK_MSG(same_num >= (size_t)(0.99 * (double)r->n),
                  "%zu of %zu pairs keep their residue number", same_num, r->n);
        CHECK(r->rmsd_rigid < 1.0 && r->n_rigid > r->n / 2);
        CHECK_INT(r->n_one_to_one, r->n);
    }
    mm_match_result_free(r);
    side_free(&a);
    side_free(&b);
}

/* ---- options and errors ---- */

static void test_errors(void)
{
    side a;
    if (load(check_data("adk/adk_closed.pdb"), &a)) {
        CHECK(0);
        return;
    }
    mm_match_input ia = {a.mol, a.sel, a.sph, NULL}, bare = {NULL, NULL, a.sph, NULL};
    mm_match_opts o;
    mm_match_opts_default(&o);
    mm_match_result *r = NULL;
    mm_err err;
    o.mode = MM_MATCH_NAMES;
    CHECK_INT(mm_match(&ia, &bare, &o, &r, &err), MM_EINVAL);
    CHECK(r == NULL);
    mm_match_opts_default(&o);
    o.tolerance = 0.0;
    CHECK_INT(mm_match(&ia, &ia, &o, &r, &err), MM_EINVAL);
    mm_match_opts_default(&o);
    size_t user[1][2] = {{0, 99999}};
    o.user = (const size_t(*)[2])user;
    o.n_user = 1;
    CHECK_INT(mm_match(&ia, &ia, &o, &r, &err), MM_EINVAL);
    CHECK_INT(mm_match_mode_parse("sequence"), MM_MATCH_SEQUENCE);
    CHECK_INT(mm_match_mode_parse("nope"), -1);
    CHECK_STR(mm_match_mode_name(MM_MATCH_SHAPE), "shape");
    side_free(&a);
}

int main(void)
{
    RUN(test_adk_names);
    RUN(test_flipped_rings);
    RUN(test_adk_shape);
    RUN(test_rigid_recovery);
    RUN(test_topology_steers);
    RUN(test_user_pairs);
    RUN(test_chk1_sequence);
    RUN(test_errors);
    return check_report();
}
