/* Unit tests of formats/gro, formats/psf, the format table of formats/read
 * and the frame range of formats/source, on small files written here whose
 * answers follow from the format definitions (GROMACS manual: .gro columns
 * and box vector order; CHARMM psffres.src: PSF columns) and from geometry
 * (a triclinic box built from known vectors). */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "formats/dcd.h"
#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/psf.h"
#include "formats/read.h"
#include "formats/source.h"

static char dir[64];

static const char *put(const char *name, const char *text)
{
    static char path[8][256];
    static int k;
    char *p = path[k++ % 8];
    snprintf(p, 256, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    fputs(text, f);
    fclose(f);
    return p;
}

static int read_gro(const char *path, mm_mol **m, mm_gro_frame **fr, mm_err *err)
{
    mm_lines *r;
    int rc = mm_lines_open(path, &r, err);
    if (!rc)
        rc = mm_gro_read_lines(r, m, fr, err);
    mm_lines_close(r);
    return rc;
}

static const char *two_frames =
    "Water t=   2.50000 step= 1250\n"
    "    3\n"
    "    1SOL     OW    1   0.126   1.624   1.679  0.1227 -0.0580  0.0434\n"
    "    1SOL    HW1    2   0.190   1.661   1.747\n"
    "    2NA      NA    3  -0.100   0.000  10.000\n"
    "   1.86206   2.00000   3.00000\n"
    "Water t=   5.00000 step= 2500\n"
    "    3\n"
    "    1SOL     OW    1   0.226   1.624   1.679\n"
    "    1SOL    HW1    2   0.290   1.661   1.747\n"
    "    2NA      NA    3   0.000   0.000   9.000\n"
    "   2.00000   2.00000   2.00000   0.00000   0.00000   1.00000   0.00000   1.00000   1.00000\n";

static void test_gro_frames(void)
{
    mm_mol *m = NULL;
    mm_gro_frame *fr = NULL;
    mm_err err;
    CHECK_INT(read_gro(put("w.gro", two_frames), &m, &fr, &err), MM_OK);
    if (!m)
        return;
    CHECK_INT(m->nmodels, 2);
    CHECK_STR(m->format, "gro");
    CHECK_STR(m->atoms[0].name, "OW");
    CHECK_STR(m->atoms[0].resname, "SOL");
    CHECK_STR(m->atoms[0].element, "O");
    CHECK_STR(m->atoms[1].element, "H");
    CHECK_STR(m->atoms[2].element, "Na");
    CHECK_INT(m->atoms[2].resseq, 2);
    CHECK_NEAR(m->atoms[0].xyz[0], 1.26, 1e-12);       /* nm -> Å */
    CHECK_NEAR(m->atoms[2].xyz[2], 100.0, 1e-12);
    CHECK_NEAR(m->atoms[3].xyz[0], 2.26, 1e-12);
    CHECK(fr[0].has_time && fr[1].has_time);
    CHECK_NEAR(fr[0].time_ps, 2.5, 1e-12);
    CHECK_INT(fr[1].step, 2500);
    CHECK(fr[0].has_cell && m->has_cell);
    CHECK_NEAR(fr[0].cell[0], 18.6206, 1e-9);
    CHECK_NEAR(fr[0].cell[5], 90.0, 1e-9);
    /* a = (2,0,0), b = (1,2,0), c = (1,1,2) nm: |b| = sqrt 5, |c| = sqrt 6,
     * cos alpha = b.c/(|b||c|) = 3/sqrt 30, cos beta = 2/(2 sqrt 6),
     * cos gamma = 2/(2 sqrt 5). */
    CHECK_NEAR(fr[1].cell[0], 20.0, 1e-9);
    CHECK_NEAR(fr[1].cell[1], 10 * sqrt(5), 1e-9);
    CHECK_NEAR(fr[1].cell[2], 10 * sqrt(6), 1e-9);
    CHECK_NEAR(fr[1].cell[3], acos(3 / sqrt(30)) * 180 / M_PI, 1e-9);
    CHECK_NEAR(fr[1].cell[4], acos(1 / sqrt(6)) * 180 / M_PI, 1e-9);
    CHECK_NEAR(fr[1].cell[5], acos(1 / sqrt(5)) * 180 / M_PI, 1e-9);
    free(fr);
    mm_mol_free(m);
}

/* GROMACS widens every coordinate field at higher precision (%10.5f). */
static void test_gro_precision(void)
{
    mm_mol *m = NULL;
    mm_err err;
    const char *p = put("p.gro", "hi-res\n 1\n    1ALA     CA    1   0.12345  -1.00001  10.50000\n"
                                 "   0.00000   0.00000   0.00000\n");
    CHECK_INT(read_gro(p, &m, NULL, &err), MM_OK);
    if (m) {
        CHECK_NEAR(m->atoms[0].xyz[0], 1.2345, 1e-12);
        CHECK_NEAR(m->atoms[0].xyz[1], -10.0001, 1e-12);
        CHECK(!m->has_cell);   /* a zero box is none */
        CHECK_STR(m->atoms[0].element, "C");
    }
    mm_mol_free(m);
}

static void expect_error(const char *name, const char *text, const char *what)
{
    mm_mol *m = NULL;
    mm_err err;
    int rc = read_gro(put(name, text), &m, NULL, &err);
    CHECK_MSG(rc == MM_EPARSE && strstr(err.msg, what), "%s: %d %s", name, rc, err.msg);
    mm_mol_free(m);
}

static void test_gro_errors(void)
{
    expect_error("e1.gro", "t\n 2\n    1SOL     OW    1   0.1   0.2   0.3\n", "e1.gro:3:");
    expect_error("e2.gro", "t\n 1\n    1SOL     OW    1   0.100   0.200   0.300\n", "box line");
    expect_error("e3.gro", "t\n 1\n    xSOL     OW    1   0.100   0.200   0.300\n1 1 1\n",
                 "residue number");
    expect_error("e4.gro", "t\n 1\n    1SOL     OW    1   0.100   0.2x0   0.300\n1 1 1\n",
                 "three coordinates");
    expect_error("e5.gro", "t\n 1\n    1SOL     OW    1   0.100   0.200   0.300\n1 1\n",
                 "3 or 9");
    expect_error("e6.gro", "t\n 1\n    1SOL  OWXYZ    1   0.100   0.200   0.300\n1 1 1\n",
                 "longer than");
    expect_error("e7.gro", "t\nmany\n", "atom count");
    expect_error("e8.gro", "t\n 1\n    1SOL     OW    1   0.100   0.200   0.300  vx\n1 1 1\n",
                 "velocities");
}

static const char *psf_std =
    "PSF\n\n       1 !NTITLE\n* test\n\n"
    "       4 !NATOM\n"
    "       1 PROA 56A  LYS  N     NH3   -0.300000       14.0070           0\n"
    "       2 PROA 56A  LYS  HT1   HC     0.330000       1.00800           0\n"
    "       3      57   ZN   ZN    ZN     2.000000       65.3800           0\n"
    "       4 WAT  1    TIP4 OM    LP     0.000000       0.00000           0\n"
    "\n       3 !NBOND: bonds\n       1       2       2       1       3       4\n"
    "\n       0 !NTHETA: angles\n";

static void test_psf(void)
{
    mm_mol *m = NULL;
    mm_err err;
    CHECK_INT(mm_read_topology(put("s.psf", psf_std), NULL, &m, &err), MM_OK);
    if (!m)
        return;
    CHECK_INT(m->natoms, 4);
    CHECK_STR(m->format, "psf");
    CHECK_STR(m->atoms[0].segid, "PROA");
    CHECK_STR(m->atoms[0].chain, "A");       /* CHARMM-GUI PROA */
    CHECK_INT(m->atoms[0].resseq, 56);
    CHECK_INT(m->atoms[0].icode, 'A');
    CHECK_STR(m->atoms[0].element, "N");
    CHECK_STR(m->atoms[1].element, "H");
    CHECK_STR(m->atoms[2].segid, "");        /* blank segid: read by columns */
    CHECK_STR(m->atoms[2].element, "Zn");
    CHECK_STR(m->atoms[3].chain, "");        /* WAT is no chain */
    CHECK_STR(m->atoms[3].element, "X");     /* a massless lone pair named OM */
    CHECK_STR(m->title, "test");
    CHECK_INT(m->nconect, 2);                /* 1-2 once */
    mm_mol_free(m);
    m = NULL;
    CHECK_INT(mm_read(put("s2.psf", psf_std), NULL, &m, &err), MM_EUNSUP);
    CHECK(strstr(err.msg, "--top") != NULL);
    CHECK(mm_psf_element_from_mass(12.011) && !strcmp(mm_psf_element_from_mass(12.011), "C"));
    CHECK(mm_psf_element_from_mass(3.024) == NULL);   /* repartitioned hydrogen */
    const char *bad = "PSF\n\n 1 !NTITLE\n* t\n\n 1 !NATOM\n"
                      "       1 A    1    ALA  CA   CT1    0.0 12.011 0\n\n 1 !NBOND\n 1 2\n";
    CHECK_INT(mm_read_topology(put("b.psf", bad), NULL, &m, &err), MM_EPARSE);
    CHECK_MSG(strstr(err.msg, "b.psf:10:") != NULL, "%s", err.msg);
}

static void test_detect(void)
{
    const char *name;
    mm_err err;
    static const struct {
        const char *file, *text, *want;
    } cases[] = {
        {"a.dat", "PSF EXT\n", "psf"},
        {"b.dat", "data_1ABC\n", "cif"},
        {"c.dat", "title\n    1\n    1SOL     OW    1   0.126   1.624   1.679\n1 1 1\n", "gro"},
        {"d.dat", "%VERSION  VERSION_STAMP\n", "prmtop"},
        {"e.dat", "3\ncomment\nC 0 0 0\n", "xyz"},
        {"f.dat", "ATOM      1  N   ALA A   1       0.000   0.000   0.000\n", "pdb"},
        {"g.parm7", "anything\n", "prmtop"},
        {"h.pdb", "CDF\x01rest\n", "netcdf"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int rc = mm_read_detect(put(cases[i].file, cases[i].text), NULL, &name, &err);
        CHECK_MSG(rc == MM_OK && !strcmp(name, cases[i].want), "%s: %s", cases[i].file,
                  rc ? err.msg : name);
    }
}

/* The range view against Python's range(start - 1, stop, step). */
static void test_range(void)
{
    char path[256];
    double xyz[3 * 2 * 10];
    mm_err err;
    mm_source *s = NULL;
    for (int i = 0; i < 60; i++)
        xyz[i] = i;
    snprintf(path, sizeof path, "%s/t.dcd", dir);
    CHECK_INT(mm_dcd_write(path, 2, 10, xyz, NULL, 0, &err), MM_OK);
    const char *top = put("t.gro", "t\n 2\n    1SOL     OW    1   0.1   0.2   0.3\n"
                                  "    1SOL    HW1    2   0.1   0.2   0.3\n1 1 1\n");
    const char *paths[] = {path};
    CHECK_INT(mm_source_open(paths, 1, top, NULL, &s, &err), MM_OK);
    if (!s)
        return;
    static const int ranges[][3] = {{1, 0, 1}, {2, 9, 3}, {10, 0, 4}, {3, 3, 1}, {4, 100, 5}};
    for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
        int a = ranges[r][0], b = ranges[r][1], st = ranges[r][2];
        int stop = b == 0 || b > 10 ? 10 : b;
        size_t want = 0;
        CHECK_INT(mm_source_set_range(s, a, b, st, &err), MM_OK);
        for (int k = a - 1; k < stop; k += st, want++) {
            mm_frame f;
            CHECK_INT(mm_source_input_frame(s, want), k);
            if (mm_source_frame(s, want, &f, &err) == MM_OK) {
                CHECK_NEAR(f.mol->atoms[0].xyz[0], 6 * k, 0);
                CHECK(f.has_time && f.step == 1 + k);   /* the writer's ISTART 1, NSAVC 1 */
                mm_frame_release(&f);
            }
        }
        CHECK_INT(mm_source_nframes(s), want);
    }
    CHECK_INT(mm_source_set_range(s, 11, 0, 1, &err), MM_EINVAL);
    CHECK_INT(mm_source_set_range(s, 5, 4, 1, &err), MM_EINVAL);
    mm_source_free(s);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/mm_test_gro_XXXXXX");
    if (!mkdtemp(dir))
        return 1;
    RUN(test_gro_frames);
    RUN(test_gro_precision);
    RUN(test_gro_errors);
    RUN(test_psf);
    RUN(test_detect);
    RUN(test_range);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd)) {
    }
    return check_report();
}
