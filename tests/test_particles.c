/* Morph preparation as library calls: user pairs (core/match.h,
 * formats/pairs.h) and the particles of a morph with their pivot
 * (core/particles.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "core/build.h"
#include "core/match.h"
#include "core/particles.h"
#include "core/select.h"
#include "formats/pairs.h"

static char tmpdir[256];

static const char *write_tmp(const char *name, const char *text)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

static int polyala_side(int n, mm_mol **m, mm_selection **sel, mm_spheres **sph)
{
    mm_err err;
    mm_policy p;
    mm_policy_default(&p);
    if (mm_build_polyala(n, -57, -47, m, &err) || mm_select(*m, &p, sel, &err))
        return -1;
    return mm_select_spheres(*m, *sel, 0, sph, NULL, 0, &err);
}

/* Pairs name atoms by chain/residue/name; the sphere index is the
 * selection index, found here by scanning the selection ourselves. */
static void test_pairs(void)
{
    mm_mol *m;
    mm_selection *sel;
    mm_spheres *sph;
    mm_err err;
    CHECK(polyala_side(4, &m, &sel, &sph) == MM_OK);
    mm_match_input a = {m, sel, sph, NULL};
    size_t want_a = 0, want_b = 0, out[2] = {99, 99};
    for (size_t i = 0; i < sel->n; i++) {
        const mm_atom *at = &m->atoms[sel->atom[i]];
        if (at->resseq == 2 && !strcmp(at->name, "CA"))
            want_a = i;
        if (at->resseq == 3 && !strcmp(at->name, "CB"))
            want_b = i;
    }
    CHECK_INT(mm_match_parse_pair("A:A/2/CA=B:A/3/CB", &a, &a, out, &err), MM_OK);
    CHECK(out[0] == want_a && out[1] == want_b);
    CHECK_INT(mm_match_parse_pair("A:A/2/CA", &a, &a, out, &err), MM_EINVAL);
    CHECK_INT(mm_match_parse_pair("A:A/9/CA=B:A/3/CB", &a, &a, out, &err), MM_EINVAL);
    CHECK(strstr(err.msg, "no such atom in A") != NULL);
    size_t(*pairs)[2] = NULL, n = 0;
    const char *path = write_tmp("pairs.txt", "# pairs\nA:A/2/CA=B:A/3/CB\n\n  A:A/1/N=B:A/1/N  \n"
                                              "A:A/1/N=B:A/7/N\n");
    CHECK_INT(mm_pairs_read(path, &a, &a, &pairs, &n, &err), MM_EPARSE);
    CHECK_INT(n, 2);
    CHECK(strstr(err.msg, "pairs.txt:5: ") != NULL);
    free(pairs);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(m);
}

/* A molecule matched to itself by names: one particle per atom, a residue
 * per group, bonds, and the pivot at the centroid of the (all rigid) atoms. */
static void test_particles(void)
{
    mm_mol *m;
    mm_selection *sel;
    mm_spheres *sph;
    mm_match_result *res = NULL;
    mm_particles p;
    mm_err err;
    memset(&p, 0, sizeof p);
    CHECK(polyala_side(6, &m, &sel, &sph) == MM_OK);
    mm_match_input a = {m, sel, sph, NULL};
    mm_match_opts mo;
    mm_match_opts_default(&mo);
    mo.mode = MM_MATCH_NAMES;
    CHECK(mm_match(&a, &a, &mo, &res, &err) == MM_OK);
    if (!res)
        return;
    CHECK(mm_particles_from_atoms(&a, &a, res, &p, &err) == MM_OK);
    CHECK_INT(p.n, sel->n);
    CHECK(p.nbonds >= sel->n - 1);
    double c[3] = {0, 0, 0};
    size_t rigid = 0;
    int groups_ok = 1;
    for (size_t k = 0; k < p.n; k++) {
        const mm_atom *at = &m->atoms[sel->atom[res->pairs[k].a]];
        const mm_atom *g = &m->atoms[sel->atom[p.group[k]]];
        groups_ok &= g->resseq == at->resseq;
        if (res->rigid[k]) {
            for (int d = 0; d < 3; d++)
                c[d] += p.a[3 * k + d];
            rigid++;
        }
    }
    CHECK(groups_ok);
    CHECK_INT(rigid, p.n);
    mm_morph_input in;
    mm_particles_morph_input(&p, res, 1, &in);
    for (int d = 0; d < 3; d++)
        CHECK_NEAR(in.pivot[d], c[d] / (double)rigid, 1e-9);
    mm_particles_morph_input(&p, res, 0, &in);
    CHECK(in.pivot[0] == 0 && in.pivot[1] == 0 && in.pivot[2] == 0 && in.npairs == p.n);
    mm_particles_free(&p);
    mm_match_result_free(res);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(m);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/mm_test_particles_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 1;
    RUN(test_pairs);
    RUN(test_particles);
    char path[512];
    snprintf(path, sizeof path, "%s/pairs.txt", tmpdir);
    unlink(path);
    rmdir(tmpdir);
    return check_report();
}
