/* Morph: frame 0 is A and the last frame B exactly; bonds stay within 0.2 Å
 * of their end-point lengths while straight-line interpolation stretches
 * them; rigid groups keep their shape; the global motion is a rigid one. */
#include "check.h"
#include "core/bonds.h"
#include "core/build.h"
#include "core/morph.h"
#include "core/quality.h"

static double *coords(const mm_mol *m)
{
    double *x = malloc(3 * m->natoms * sizeof *x);
    for (size_t i = 0; i < m->natoms; i++)
        memcpy(x + 3 * i, m->atoms[i].xyz, 3 * sizeof *x);
    return x;
}

static void rotate_z(double *x, size_t n, double deg, const double *shift)
{
    double c = cos(deg * M_PI / 180), s = sin(deg * M_PI / 180);
    for (size_t i = 0; i < n; i++) {
        double px = x[3 * i], py = x[3 * i + 1];
        x[3 * i] = c * px - s * py + shift[0];
        x[3 * i + 1] = s * px + c * py + shift[1];
        x[3 * i + 2] += shift[2];
    }
}

static void morph_helix_to_strand(int rigid, int restore_bonds, double *dev, double *lin)
{
    mm_mol *ha, *sb;
    mm_err err;
    mm_build_polyala(12, -57, -47, &ha, &err);
    mm_build_polyala(12, -139, 135, &sb, &err);
    size_t n = ha->natoms, *idx = malloc(n * sizeof *idx), *group = malloc(n * sizeof *group);
    for (size_t i = 0; i < n; i++) {
        idx[i] = i;
        group[i] = (size_t)ha->atoms[i].resseq;
    }
    double *a = coords(ha), *b = coords(sb), shift[3] = {5, -3, 2};
    rotate_z(b, n, 70, shift);
    mm_morph_input in;
    memset(&in, 0, sizeof in);
    in.npairs = n;
    in.a = a;
    in.b = b;
    in.group = group;
    CHECK(mm_bonds_infer(ha, idx, n, NULL, (mm_bond **)&in.bonds, &in.nbonds, &err) == MM_OK);
    CHECK_INT(in.nbonds, 12 * 4 + 11 + 11); /* N-CA CA-C C-O CA-CB, peptide C-N, CA-CA */
    mm_align_result fit;
    CHECK(mm_align_fit(n, a, b, NULL, 0, &fit, &err) == MM_OK);
    in.xf = fit.xf;
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 11;
    o.rigid_groups = rigid;
    o.restore_bonds = restore_bonds;
    mm_morph_result *r;
    CHECK(mm_morph_run(&in, &o, &r, &err) == MM_OK);
    CHECK(memcmp(r->xyz, a, 3 * n * sizeof *a) == 0);
    CHECK(memcmp(r->xyz + 3 * n * 10, b, 3 * n * sizeof *b) == 0);
    *dev = r->max_bond_dev > r->max_ca_dev ? r->max_bond_dev : r->max_ca_dev;
    *lin = r->linear_max_bond_dev;
    mm_morph_result_free(r);
    free((void *)in.bonds);
    free(a);
    free(b);
    free(idx);
    free(group);
    mm_mol_free(ha);
    mm_mol_free(sb);
}

static void test_bonds_kept(void)
{
    double dev, lin, dev_plain, lin2;
    morph_helix_to_strand(1, 1, &dev, &lin);
    fprintf(stderr, "    helix->strand: linear %.3f A, rigid+restore %.3f A\n", lin, dev);
    CHECK(lin > 0.5);
    CHECK(dev < 0.2);
    morph_helix_to_strand(0, 0, &dev_plain, &lin2);
    CHECK(dev_plain > 0.5); /* the test can fail: plain interpolation stretches */
    CHECK_NEAR(lin, lin2, 1e-12);
}

static void test_rigid_only(void)
{
    /* A rigid body moved by a rotation: every frame is the same shape. */
    mm_mol *m;
    mm_err err;
    mm_build_c60(1.44, &m, &err);
    size_t n = m->natoms;
    double *a = coords(m), *b = coords(m), shift[3] = {10, 0, -4};
    rotate_z(b, n, 120, shift);
    mm_morph_input in;
    memset(&in, 0, sizeof in);
    in.npairs = n;
    in.a = a;
    in.b = b;
    mm_align_result fit;
    mm_align_fit(n, a, b, NULL, 0, &fit, &err);
    in.xf = fit.xf;
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 7;
    mm_morph_result *r;
    CHECK(mm_morph_run(&in, &o, &r, &err) == MM_OK);
    double worst = 0;
    for (size_t f = 0; f < o.frames; f++)
        for (size_t i = 1; i < n; i++) {
            const double *p = r->xyz + 3 * n * f;
            double d0 = sqrt(pow(a[0] - a[3 * i], 2) + pow(a[1] - a[3 * i + 1], 2) + pow(a[2] - a[3 * i + 2], 2));
            double d = sqrt(pow(p[0] - p[3 * i], 2) + pow(p[1] - p[3 * i + 1], 2) + pow(p[2] - p[3 * i + 2], 2));
            worst = fabs(d - d0) > worst ? fabs(d - d0) : worst;
        }
    CHECK_MSG(worst < 1e-9, "shape changed by %g", worst);
    mm_morph_result_free(r);
    free(a);
    free(b);
    mm_mol_free(m);
}

/* The helix -> strand morph of 12 Ala with names: a set-up kept for the
 * chemistry tests below (caller frees with helix_free). */
typedef struct helix {
    mm_mol *ha, *sb;
    double *a, *b;
    size_t *idx, *group;
    mm_morph_input in;
} helix;

static void helix_make(helix *h)
{
    mm_err err;
    mm_build_polyala(12, -57, -47, &h->ha, &err);
    mm_build_polyala(12, -139, 135, &h->sb, &err);
    size_t n = h->ha->natoms;
    h->idx = malloc(n * sizeof *h->idx);
    h->group = malloc(n * sizeof *h->group);
    for (size_t i = 0; i < n; i++) {
        h->idx[i] = i;
        h->group[i] = (size_t)h->ha->atoms[i].resseq;
    }
    double shift[3] = {5, -3, 2};
    h->a = coords(h->ha);
    h->b = coords(h->sb);
    rotate_z(h->b, n, 70, shift);
    memset(&h->in, 0, sizeof h->in);
    h->in.npairs = n;
    h->in.a = h->a;
    h->in.b = h->b;
    h->in.group = h->group;
    h->in.atoms = h->ha->atoms;
    mm_bonds_infer(h->ha, h->idx, n, NULL, (mm_bond **)&h->in.bonds, &h->in.nbonds, &err);
    mm_align_result fit;
    mm_align_fit(n, h->a, h->b, NULL, 0, &fit, &err);
    h->in.xf = fit.xf;
}

static void helix_free(helix *h)
{
    free((void *)h->in.bonds);
    free(h->a);
    free(h->b);
    free(h->idx);
    free(h->group);
    mm_mol_free(h->ha);
    mm_mol_free(h->sb);
}

static void test_quality_rows(void)
{
    /* With names: every frame measured, the morph's chemistry no worse than
     * linear interpolation's on any row, and the ends exact. */
    helix h;
    mm_err err;
    helix_make(&h);
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 11;
    mm_morph_result *r;
    CHECK(mm_morph_run(&h.in, &o, &r, &err) == MM_OK);
    size_t n = h.in.npairs;
    CHECK(memcmp(r->xyz, h.a, 3 * n * sizeof *h.a) == 0);
    CHECK(memcmp(r->xyz + 3 * n * 10, h.b, 3 * n * sizeof *h.b) == 0);
    CHECK(r->quality != NULL && r->linear_quality != NULL);
    const mm_quality_row *w = &r->worst, *l = &r->linear_worst;
    fprintf(stderr, "    helix->strand worst: angles %.2f vs linear %.2f deg, closest %.2f vs %.2f A, "
            "omega %.1f vs %.1f deg, tau %zu vs %zu\n", w->angle_mean_dev, l->angle_mean_dev,
            w->closest, l->closest, w->omega_beyond, l->omega_beyond, w->tau_outliers,
            l->tau_outliers);
    CHECK(l->angle_mean_dev > 1);          /* the test can fail: linear bends angles */
    CHECK(w->angle_mean_dev < 0.25 * l->angle_mean_dev);
    CHECK(w->angle_mean_dev < l->angle_mean_dev);
    CHECK_INT(w->chirality_inversions, 0);
    CHECK_INT(w->ca_breaks, 0);
    CHECK_INT(w->clashes, 0);
    CHECK(w->max_bond_dev < 0.2);
    CHECK(w->tau_outliers <= l->tau_outliers);
    CHECK_INT(r->quality[0].clashes, r->linear_quality[0].clashes);
    CHECK_NEAR(r->quality[0].angle_mean_dev, 0, 1e-9); /* the ends are inside their own range */
    mm_morph_result_free(r);
    helix_free(&h);
}

typedef struct seen {
    size_t next, n, bad;
    const double *xyz;
} seen;

static int seen_frame(void *user, size_t f, const double *xyz, const double *rad, mm_err *err)
{
    seen *s = user;
    (void)rad;
    (void)err;
    s->bad += f != s->next++;
    s->bad += memcmp(xyz, s->xyz + 3 * s->n * f, 3 * s->n * sizeof *xyz) != 0;
    return MM_OK;
}

static int stop_at_3(void *user, size_t f, const double *xyz, const double *rad, mm_err *err)
{
    (void)user;
    (void)xyz;
    (void)rad;
    return f == 3 ? mm_err_set(err, MM_EIO, "stop") : MM_OK;
}

static void test_stream(void)
{
    /* The stream hands frames in order, byte-identical to mm_morph_run's
     * (so to a second run: deterministic), and a callback's failure stops it. */
    helix h;
    mm_err err;
    helix_make(&h);
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 21; /* more than one block */
    mm_morph_result *r, *s;
    CHECK(mm_morph_run(&h.in, &o, &r, &err) == MM_OK);
    seen sn = {0, h.in.npairs, 0, r->xyz};
    CHECK(mm_morph_stream(&h.in, &o, seen_frame, &sn, &s, &err) == MM_OK);
    CHECK_INT(sn.next, 21);
    CHECK_INT(sn.bad, 0);
    CHECK(s->xyz == NULL);
    CHECK(memcmp(s->quality, r->quality, 21 * sizeof *s->quality) == 0);
    mm_morph_result_free(s);
    s = NULL;
    CHECK(mm_morph_stream(&h.in, &o, stop_at_3, NULL, &s, &err) == MM_EIO);
    CHECK(s == NULL);
    mm_morph_result_free(r);
    helix_free(&h);
}

static void test_chirality_measured(void)
{
    /* A CB mirrored through the N-CA-C plane is one inversion. */
    helix h;
    mm_err err;
    helix_make(&h);
    size_t n = h.in.npairs, ca = 0, nn = 0, c = 0, cb = 0;
    for (size_t k = 0; k < n; k++)
        if (h.ha->atoms[k].resseq == 5) {
            const char *name = h.ha->atoms[k].name;
            *(strcmp(name, "CA") == 0 ? &ca : strcmp(name, "N") == 0 ? &nn
              : strcmp(name, "C") == 0 ? &c : strcmp(name, "CB") == 0 ? &cb : &(size_t){0}) = k;
        }
    mm_quality_topo *q;
    CHECK(mm_quality_topo_create(n, h.ha->atoms, h.in.bonds, h.in.nbonds, h.a, h.a, &q, &err)
          == MM_OK);
    double *x = coords(h.ha), u[3], v[3], nrm[3], d = 0, len = 0;
    for (int k = 0; k < 3; k++) {
        u[k] = x[3 * nn + k] - x[3 * ca + k];
        v[k] = x[3 * c + k] - x[3 * ca + k];
    }
    nrm[0] = u[1] * v[2] - u[2] * v[1];
    nrm[1] = u[2] * v[0] - u[0] * v[2];
    nrm[2] = u[0] * v[1] - u[1] * v[0];
    for (int k = 0; k < 3; k++) {
        len += nrm[k] * nrm[k];
        d += nrm[k] * (x[3 * cb + k] - x[3 * ca + k]);
    }
    for (int k = 0; k < 3; k++)
        x[3 * cb + k] -= 2 * d / len * nrm[k];
    mm_quality_row row, orig;
    CHECK(mm_quality_measure(q, h.a, &orig, &err) == MM_OK);
    CHECK(mm_quality_measure(q, x, &row, &err) == MM_OK);
    CHECK_INT(orig.chirality_inversions, 0);
    CHECK_INT(row.chirality_inversions, 1);
    mm_quality_topo_free(q);
    free(x);
    helix_free(&h);
}

static void test_relief(void)
{
    /* Two bonded pairs (no names) whose straight paths cross: without relief
     * they pass within 0.3 Å; with it, never closer than the clash distance. */
    double a[12] = {0, 0, 0, 1.5, 0, 0, 0.2, 0.3, 3.5, 1.7, 0.3, 3.5};
    double b[12] = {0, 0, 0, 1.5, 0, 0, 0.2, 0.3, -3.5, 1.7, 0.3, -3.5};
    mm_bond bonds[2] = {{0, 1, MM_BOND_COVALENT}, {2, 3, MM_BOND_COVALENT}};
    mm_morph_input in;
    memset(&in, 0, sizeof in);
    in.npairs = 4;
    in.a = a;
    in.b = b;
    in.bonds = bonds;
    in.nbonds = 2;
    mm_xform_identity(&in.xf);
    mm_morph_opts o;
    mm_morph_opts_default(&o);
    o.frames = 21;
    mm_morph_result *r, *plain;
    mm_err err;
    CHECK(mm_morph_run(&in, &o, &r, &err) == MM_OK);
    o.relief = 0;
    CHECK(mm_morph_run(&in, &o, &plain, &err) == MM_OK);
    fprintf(stderr, "    crossing pairs: closest %.2f A with relief, %.2f without\n",
            r->worst.closest, plain->worst.closest);
    CHECK(plain->worst.closest < 0.5);
    CHECK(r->worst.closest >= MM_QUALITY_CLASH);
    CHECK_INT(r->worst.clashes, 0);
    CHECK(r->worst.max_bond_dev < 0.2);
    mm_morph_result_free(r);
    mm_morph_result_free(plain);
}

int main(void)
{
    RUN(test_bonds_kept);
    RUN(test_rigid_only);
    RUN(test_quality_rows);
    RUN(test_stream);
    RUN(test_chirality_measured);
    RUN(test_relief);
    return check_report();
}
