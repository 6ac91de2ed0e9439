/* The tracking pipeline as a front end calls it: tracking of spheres and of
 * a frame source (with the lowest failing frame's error at every thread
 * count), and the tracking report. */
#ifdef _OPENMP
#include <omp.h>
#endif
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "core/select.h"
#include "core/tracking.h"
#include "formats/report.h"
#include "formats/source.h"
#include "formats/source_track.h"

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

static void set_threads(int n)
{
    char s[8];
    snprintf(s, sizeof s, "%d", n);
    setenv("OMP_NUM_THREADS", s, 1);
#ifdef _OPENMP
    omp_set_num_threads(n);
#endif
}

/* A 3×3×3 lattice (spacing 1 Å, radius 0.75 Å) without its centre: one
 * cavity, lined by the 26 spheres. */
static mm_spheres *cavity(double shift)
{
    mm_spheres *s;
    mm_err err;
    size_t n = 0;
    mm_spheres_create(26, &s, &err);
    for (int x = 0; x < 3; x++)
        for (int y = 0; y < 3; y++)
            for (int z = 0; z < 3; z++) {
                if (x == 1 && y == 1 && z == 1)
                    continue;
                s->xyz[3 * n] = x + shift;
                s->xyz[3 * n + 1] = y;
                s->xyz[3 * n + 2] = z;
                s->r[n++] = 0.75;
            }
    return s;
}

/* Frames 3 and 7 (1-based) are bad.  Frame 3 fails late (its bad sphere
 * is the last of two million) and frame 7 at once, so that with several
 * threads frame 7 usually fails first: the error must still be frame 3's. */
static void test_lowest_error(void)
{
    enum { N = 8 };
    mm_spheres *sph[N];
    mm_err err;
    for (int i = 0; i < N; i++)
        sph[i] = cavity(0);
    mm_spheres_free(sph[2]);
    CHECK(mm_spheres_create(2000000, &sph[2], &err) == MM_OK);
    for (size_t i = 0; i < sph[2]->n; i++) {
        sph[2]->xyz[3 * i] = (double)(i % 1000) * 2;
        sph[2]->xyz[3 * i + 1] = (double)(i / 1000 % 1000) * 2;
        sph[2]->xyz[3 * i + 2] = (double)(i / 1000000) * 2;
        sph[2]->r[i] = 0.5;
    }
    sph[2]->r[sph[2]->n - 1] = -1;
    sph[6]->xyz[0] = NAN;
    for (int threads = 1; threads <= 2; threads++) {
        set_threads(threads);
        for (int run = 0; run < 4; run++) {
            mm_tracking_frame out[N];
            memset(out, 0, sizeof out);
            int rc = mm_tracking_analyze(sph, NULL, NULL, N, out, &err);
            CHECK_INT(rc, MM_EINVAL);
            CHECK_MSG(!strncmp(err.msg, "frame 3: ", 9), "%d threads: %s", threads, err.msg);
            for (int i = 0; i < N; i++)
                mm_tracking_frame_free(&out[i]);
        }
    }
    for (int i = 0; i < N; i++)
        mm_spheres_free(sph[i]);
}

static const char kResidue[] =
    "ATOM      1  N   ALA A   1       0.000   0.000   0.000  1.00  0.00           N\n"
    "ATOM      2  CA  ALA A   1       1.458   0.000   0.000  1.00  0.00           C\n"
    "ATOM      3  C   ALA A   1       2.009   1.420   0.000  1.00  0.00           C\n"
    "ATOM      4  O   ALA A   1       1.251   2.390   0.000  1.00  0.00           O\n"
    "ATOM      5  CB  ALA A   1       1.988  -0.773  -1.199  1.00  0.00           C\n"
    "END\n";

/* A list of eight structures where the third holds only water and the
 * seventh does not exist: the error names the third, at any thread count. */
static void test_source_lowest_error(void)
{
    write_tmp("good.pdb", kResidue);
    write_tmp("water.pdb", "HETATM    1  O   HOH A   1       0.000   0.000   0.000  1.00  0.00"
                           "           O\nEND\n");
    const char *list = write_tmp("list.txt", "good.pdb\ngood.pdb\nwater.pdb\ngood.pdb\n"
                                             "good.pdb\ngood.pdb\nmissing.pdb\ngood.pdb\n");
    mm_policy p;
    mm_track_opts to;
    mm_policy_default(&p);
    mm_track_opts_default(&to);
    for (int threads = 1; threads <= 2; threads++) {
        set_threads(threads);
        mm_source *src = NULL;
        mm_tracking_result *res = NULL;
        mm_err err;
        CHECK(mm_source_open(&list, 1, NULL, NULL, &src, &err) == MM_OK);
        int rc = src ? mm_source_track(src, "list", &p, &to, NULL, NULL, &res, &err) : -1;
        CHECK(rc != MM_OK);
        CHECK(res == NULL);
        CHECK_MSG(strstr(err.msg, "water.pdb") != NULL, "%s", err.msg);
        mm_source_free(src);
    }
}

/* A probe of -2 Å makes every radius negative, so every frame fails its
 * analysis, and the seventh of the list fails to load: loading stops at
 * the seventh, but the frames before it are analysed and the first one's
 * error wins over the later loading error. */
static void test_source_analysis_before_load(void)
{
    write_tmp("good.pdb", kResidue);
    const char *list = write_tmp("list.txt", "good.pdb\ngood.pdb\ngood.pdb\ngood.pdb\n"
                                             "good.pdb\ngood.pdb\nmissing.pdb\ngood.pdb\n");
    mm_policy p;
    mm_track_opts to;
    mm_policy_default(&p);
    mm_track_opts_default(&to);
    p.probe = -2;
    for (int threads = 1; threads <= 2; threads++) {
        set_threads(threads);
        mm_source *src = NULL;
        mm_tracking_result *res = NULL;
        mm_err err;
        CHECK(mm_source_open(&list, 1, NULL, NULL, &src, &err) == MM_OK);
        int rc = src ? mm_source_track(src, "list", &p, &to, NULL, NULL, &res, &err) : -1;
        CHECK_INT(rc, MM_EINVAL);
        CHECK_MSG(strstr(err.msg, "good.pdb: alpha shape") != NULL, "%s", err.msg);
        mm_source_free(src);
    }
}

static size_t count_lines(const char *text)
{
    size_t n = 0;
    for (; *text; text++)
        n += *text == '\n';
    return n;
}

/* Three frames of the cavity moved rigidly: one track present in all three,
 * its lining the 26 atoms, and the reports say the same. */
static void test_spheres_and_report(void)
{
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_mol_create("lattice", "pdb", &m, &err) == MM_OK);
    mm_selection sel = {26, calloc(26, sizeof(size_t)), 26, 0, 0, 0, 0, 0};
    uint64_t keys[26];
    for (int i = 0; i < 26; i++) {
        mm_atom a;
        memset(&a, 0, sizeof a);
        snprintf(a.name, sizeof a.name, "C%d", i % 100);
        snprintf(a.resname, sizeof a.resname, "LAT");
        snprintf(a.chain, sizeof a.chain, "A");
        a.resseq = 1 + i / 10;
        a.icode = ' ';
        mm_mol_add_atom(m, &a, &err);
        sel.atom[i] = (size_t)i;
    }
    uint64_t *k = NULL;
    CHECK(mm_tracking_keys(m, &sel, &k, &err) == MM_OK);
    for (int i = 0; k && i < 26; i++)
        keys[i] = k[i];
    CHECK(k && k[3] == mm_track_atom_key("A", 1, ' ', "C3"));
    free(k);
    mm_spheres *sph[3] = {cavity(0), cavity(0.3), cavity(-0.2)};
    mm_track_opts to;
    mm_track_opts_default(&to);
    mm_tracking_result *r = NULL;
    CHECK(mm_tracking_spheres(sph, 3, keys, m, &sel, "lattice", 0, &to, &r, &err) == MM_OK);
    if (r) {
        CHECK_INT(r->nframes, 3);
        CHECK_INT(r->tracks->n, 1);
        CHECK_INT(r->tracks->tracks[0].n_present, 3);
        CHECK_STR(r->frames[2].label, "frame 3");
        CHECK_INT(r->frames[1].topo->n_voids, 1);
        CHECK_INT(r->frames[1].topo->voids[0].n_lining, 26);
        CHECK_STR(r->frames[1].lining[0][25].name, "C25");
        json_t *j = mm_report_tracking_json(r);
        CHECK(j && json_integer_value(json_object_get(j, "frames_count")) == 3);
        CHECK(j && json_array_size(json_object_get(j, "tracks")) == 1);
        json_t *v = json_array_get(json_object_get(json_array_get(json_object_get(j, "frames"),
                                                                  0), "voids"), 0);
        CHECK(json_array_size(json_object_get(v, "atoms")) == 26);
        CHECK_STR(json_string_value(json_array_get(json_object_get(v, "lining_residues"), 2)),
                  "LAT 3:A");
        json_decref(j);
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        CHECK(mm_report_tracking_write_csv(r, f) == 0);
        fclose(f);
        CHECK_INT(count_lines(buf), 1 + 3);
        free(buf);
        f = open_memstream(&buf, &len);
        CHECK(mm_report_tracking_write_pdb(r, f, &err) == MM_OK);
        fclose(f);
        CHECK_INT(count_lines(buf), 3 * 3 + 1);  /* MODEL, the track's atom, ENDMDL; END */
        free(buf);
    }
    mm_tracking_result_free(r);
    for (int i = 0; i < 3; i++)
        mm_spheres_free(sph[i]);
    free(sel.atom);
    mm_mol_free(m);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/mm_test_tracking_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 1;
    RUN(test_lowest_error);
    RUN(test_source_lowest_error);
    RUN(test_source_analysis_before_load);
    RUN(test_spheres_and_report);
    const char *names[] = {"good.pdb", "water.pdb", "list.txt"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", tmpdir, names[i]);
        unlink(path);
    }
    rmdir(tmpdir);
    return check_report();
}
