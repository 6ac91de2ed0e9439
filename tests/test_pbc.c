/* Periodic boundaries (core/pbc.h): the box of a cell, the minimum image
 * against its definition (the shortest of all lattice translates, found by
 * enumeration), molecules wrapped into a box and made whole again, whole
 * crystal structures left bit for bit, placeholder cells ignored, and the
 * stretched-bond check of inputs without a box. */
#include "check.h"
#include "core/bonds.h"
#include "core/build.h"
#include "core/pbc.h"
#include "formats/read.h"

/* The shortest d + n·H over |n_k| <= 8, by enumeration. */
static double brute_min(const mm_pbc_box *b, const double d[3])
{
    double best = HUGE_VAL;
    for (int i = -8; i <= 8; i++)
        for (int j = -8; j <= 8; j++)
            for (int k = -8; k <= 8; k++) {
                double v[3];
                for (int c = 0; c < 3; c++)
                    v[c] = d[c] + i * b->h[0][c] + j * b->h[1][c] + k * b->h[2][c];
                double l = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                best = l < best ? l : best;
            }
    return sqrt(best);
}

static double len(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static void test_box(void)
{
    mm_pbc_box b;
    const double ortho[6] = {10, 20, 30, 90, 90, 90};
    CHECK(mm_pbc_box_from_cell(ortho, &b));
    /* Exactly diagonal: 90° gives zero off-diagonal terms, not 6e-16. */
    CHECK(b.h[1][0] == 0 && b.h[2][0] == 0 && b.h[2][1] == 0);
    CHECK(b.h[0][0] == 10 && b.h[1][1] == 20 && b.h[2][2] == 30);
    CHECK_NEAR(b.width[0], 10, 1e-12);
    CHECK_NEAR(b.width[2], 30, 1e-12);
    /* A hexagonal cell: |b| = 20, b at 120° from a, the width across a's
     * faces is |b| sin 120°... of the area: V / |b × c| = a sin γ. */
    const double hex[6] = {20, 20, 30, 90, 90, 120};
    CHECK(mm_pbc_box_from_cell(hex, &b));
    CHECK_NEAR(len(b.h[1]), 20, 1e-12);
    CHECK_NEAR(b.h[1][0], -10, 1e-12);
    CHECK_NEAR(b.width[0], 20 * sin(M_PI / 3), 1e-12);
    CHECK_NEAR(b.width[2], 30, 1e-12);
    /* The rhombic dodecahedron GROMACS writes (80 80 80 60 60 90): c has
     * length 80 at 60° from a and b. */
    const double dod[6] = {80, 80, 80, 60, 60, 90};
    CHECK(mm_pbc_box_from_cell(dod, &b));
    CHECK_NEAR(len(b.h[2]), 80, 1e-9);
    CHECK_NEAR(b.h[2][0], 40, 1e-9);
    CHECK_NEAR(b.h[2][1], 40, 1e-9);
    CHECK_NEAR(b.h[2][2], 40 * sqrt(2), 1e-9);
    /* Placeholders and impossible cells are no box. */
    const double one[6] = {1, 1, 1, 90, 90, 90}, zero[6] = {0, 10, 10, 90, 90, 90},
                 thin[6] = {5, 50, 50, 90, 90, 90}, flat[6] = {10, 10, 10, 90, 90, 180},
                 bad[6] = {10, 10, 10, 10, 10, 150};
    CHECK(!mm_pbc_box_from_cell(one, &b));
    CHECK(!mm_pbc_box_from_cell(zero, &b));
    CHECK(!mm_pbc_box_from_cell(thin, &b));
    CHECK(!mm_pbc_box_from_cell(flat, &b));
    CHECK(!mm_pbc_box_from_cell(bad, &b));
}

static void test_min_image_analytic(void)
{
    mm_pbc_box b;
    int s[3];
    double v[3];
    const double ortho[6] = {10, 20, 30, 90, 90, 90};
    mm_pbc_box_from_cell(ortho, &b);
    double d[3] = {9, -11, 44};
    mm_pbc_min_image(&b, d, v, s);
    CHECK(s[0] == -1 && s[1] == 1 && s[2] == -1);
    CHECK_NEAR(v[0], -1, 1e-12);
    CHECK_NEAR(v[1], 9, 1e-12);
    CHECK_NEAR(v[2], 14, 1e-12);
    /* Hexagonal: 0.9 (a + b) is 0.1 (a + b) from the lattice point a + b,
     * and |a + b| = |a| = 20 at γ = 120°, so the image is 2 Å long. */
    const double hex[6] = {20, 20, 30, 90, 90, 120};
    mm_pbc_box_from_cell(hex, &b);
    for (int c = 0; c < 3; c++)
        d[c] = 0.9 * (b.h[0][c] + b.h[1][c]);
    mm_pbc_min_image(&b, d, v, s);
    CHECK(s[0] == -1 && s[1] == -1 && s[2] == 0);
    CHECK_NEAR(len(v), 2, 1e-12);
    /* Dodecahedron: 0.6 c is nearer its image -0.4 c (32 Å) than itself. */
    const double dod[6] = {80, 80, 80, 60, 60, 90};
    mm_pbc_box_from_cell(dod, &b);
    for (int c = 0; c < 3; c++)
        d[c] = 0.6 * b.h[2][c];
    mm_pbc_min_image(&b, d, v, s);
    CHECK(s[0] == 0 && s[1] == 0 && s[2] == -1);
    CHECK_NEAR(len(v), 32, 1e-9);
}

/* Against enumeration, for random vectors in skewed boxes, where rounding
 * the fractional coordinates alone is not always the nearest image. */
static void test_min_image_brute(void)
{
    static const double cells[][6] = {{80, 80, 80, 60, 60, 90},  {30, 40, 50, 70, 80, 110},
                                      {50, 50, 50, 109.47, 109.47, 109.47},
                                      {20, 20, 60, 90, 90, 120}, {25, 31, 47, 62, 75, 58}};
    unsigned long seed = 12345;
    int worse = 0, longer = 0;
    for (size_t c = 0; c < sizeof cells / sizeof cells[0]; c++) {
        mm_pbc_box b;
        CHECK(mm_pbc_box_from_cell(cells[c], &b));
        for (int t = 0; t < 400; t++) {
            double d[3], v[3], w[3];
            int s[3];
            for (int k = 0; k < 3; k++) {
                seed = seed * 6364136223846793005UL + 1442695040888963407UL;
                d[k] = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 120;
            }
            mm_pbc_min_image(&b, d, v, s);
            for (int k = 0; k < 3; k++)
                w[k] = d[k] + s[0] * b.h[0][k] + s[1] * b.h[1][k] + s[2] * b.h[2][k];
            worse += fabs(len(v) - brute_min(&b, d)) > 1e-9;
            longer += fabs(len(w) - len(v)) > 1e-9;
        }
    }
    CHECK_INT(worse, 0);
    CHECK_INT(longer, 0);
}

/* Wraps every atom of m into the box (fractional coordinates in [0, 1)),
 * after moving the molecule by off. */
static void wrap_all(mm_mol *m, const mm_pbc_box *b, const double off[3])
{
    for (size_t i = 0; i < m->natoms; i++) {
        double x[3], f[3];
        for (int c = 0; c < 3; c++)
            x[c] = m->atoms[i].xyz[c] + off[c];
        for (int k = 0; k < 3; k++) {
            f[k] = x[0] * b->inv[0][k] + x[1] * b->inv[1][k] + x[2] * b->inv[2][k];
            f[k] -= floor(f[k]);
        }
        for (int c = 0; c < 3; c++)
            m->atoms[i].xyz[c] = f[0] * b->h[0][c] + f[1] * b->h[1][c] + f[2] * b->h[2][c];
    }
}

/* A 14-residue helix (21 Å long: shorter than the box, as a molecule must
 * be not to meet its own image), wrapped into boxes through which it passes, comes back
 * whole: every atom is its original position plus the one translation that
 * took the first atom (the root) to its wrapped place. */
static void unwrap_case(const double cell[6], const double off[3])
{
    mm_mol *orig, *m;
    mm_err err;
    mm_pbc_box b;
    mm_pbc_stats st = {0, 0, 0};
    CHECK(mm_build_polyala(14, -57, -47, &orig, &err) == MM_OK);
    CHECK(mm_build_polyala(14, -57, -47, &m, &err) == MM_OK);
    CHECK(mm_pbc_box_from_cell(cell, &b));
    double c0[3] = {0, 0, 0}, at[3];
    for (size_t i = 0; i < m->natoms; i++)
        for (int c = 0; c < 3; c++)
            c0[c] += m->atoms[i].xyz[c] / (double)m->natoms;
    for (int c = 0; c < 3; c++)
        at[c] = off[c] - c0[c];
    wrap_all(m, &b, at);
    size_t far = 0;
    for (size_t i = 1; i < m->natoms; i++) {
        double d[3];
        for (int c = 0; c < 3; c++)
            d[c] = m->atoms[i].xyz[c] - m->atoms[i - 1].xyz[c];
        far += len(d) > 5;
    }
    CHECK_MSG(far > 0, "the fixture is not broken");
    memcpy(m->cell, cell, sizeof m->cell);
    m->has_cell = 1;
    CHECK(mm_pbc_unwrap_model(m, 1, NULL, &st, &err) == MM_OK);
    CHECK_INT(st.molecules, 1);
    CHECK_INT(st.frames, 1);
    CHECK(st.atoms > 0 && st.atoms < m->natoms);
    double t[3], worst = 0;
    for (int c = 0; c < 3; c++)
        t[c] = m->atoms[0].xyz[c] - orig->atoms[0].xyz[c];
    for (size_t i = 0; i < m->natoms; i++)
        for (int c = 0; c < 3; c++) {
            double e = fabs(m->atoms[i].xyz[c] - orig->atoms[i].xyz[c] - t[c]);
            worst = e > worst ? e : worst;
        }
    CHECK_NEAR(worst, 0, 1e-9);
    /* A second pass has nothing left to do. */
    mm_pbc_stats again = {0, 0, 0};
    CHECK(mm_pbc_unwrap_model(m, 1, NULL, &again, &err) == MM_OK);
    CHECK_INT(again.atoms, 0);
    mm_mol_free(orig);
    mm_mol_free(m);
}

static void test_unwrap(void)
{
    const double ortho[6] = {35, 32, 38, 90, 90, 90}, tric[6] = {40, 37, 43, 75, 80, 100},
                 dod[6] = {40, 40, 40, 60, 60, 90};
    /* Centred on a corner, on an edge, on a face: pieces in 8, 4, 2 places. */
    const double off1[3] = {0, 0, 0}, off2[3] = {0, 1, 20}, off3[3] = {20, 20, 1};
    unwrap_case(ortho, off1);
    unwrap_case(tric, off2);
    unwrap_case(dod, off3);
}

/* Crystal structures are whole: their CRYST1 moves nothing, bit for bit;
 * an NMR entry's CRYST1 1 1 1 is no box at all. */
static void whole_unchanged(const char *path)
{
    mm_mol *m;
    mm_err err;
    if (!path || mm_read(path, NULL, &m, &err) != MM_OK) {
        CHECK_MSG(0, "cannot read %s", path ? path : "(null)");
        return;
    }
    size_t n = m->natoms;
    double *before = malloc(3 * n * sizeof *before + 1);
    for (size_t i = 0; i < n; i++)
        memcpy(before + 3 * i, m->atoms[i].xyz, 3 * sizeof *before);
    mm_pbc_stats st = {0, 0, 0};
    for (size_t k = 1; k <= m->nmodels; k++)
        CHECK(mm_pbc_unwrap_model(m, (int)k, NULL, &st, &err) == MM_OK);
    size_t changed = 0;
    for (size_t i = 0; i < n; i++)
        changed += memcmp(before + 3 * i, m->atoms[i].xyz, 3 * sizeof *before) != 0;
    CHECK_MSG(changed == 0 && st.atoms == 0, "%s: %zu atoms moved", path, changed);
    free(before);
    mm_mol_free(m);
}

static void test_crystal_whole(void)
{
    static const char *const local[] = {"pdb/1ATP.pdb", "pdb/1UYD.pdb", "chk1/5opb.pdb",
                                        "chk1/3ot3.pdb", "adk/adk_open.pdb",
                                        "odd/nmr_neopetrosiamide.pdb", "odd/CONECT2TER.pdb",
                                        "odd/xl_serial.pdb", "odd/cryst_then_model.pdb"};
    static const char *const shared[] = {"pdb/1g50.pdb", "pdb/4bdf.pdb", "pdb/2P0R.pdb",
                                         "chk1/2yex.pdb", "chk1/4hyi.pdb", "chk1/5oq5.pdb",
                                         "chk1/3tki.pdb", "chk1/4rvk.pdb", "chk1/3pa3.pdb",
                                         "chk1/3pa4.pdb", "chk1/5opu.pdb",
                                         "gromacs/cobrotoxin.pdb"};
    for (size_t k = 0; k < sizeof local / sizeof local[0]; k++)
        whole_unchanged(check_data(local[k]));
    for (size_t k = 0; k < sizeof shared / sizeof shared[0]; k++) {
        const char *p = check_shared(shared[k], shared[k]);
        if (p)
            whole_unchanged(p);
    }
}

/* Without a box: a helix cut in two by 50 Å is reported at the cut, by
 * chain, residue and atom name; a whole one is not. */
static void test_stretched(void)
{
    mm_mol *m;
    mm_err err;
    char msg[800];
    CHECK(mm_build_polyala(20, -57, -47, &m, &err) == MM_OK);
    CHECK_INT(mm_pbc_stretched(m, 1, msg, sizeof msg), 0);
    CHECK_STR(msg, "");
    size_t cut = 0;
    while (cut < m->natoms && m->atoms[cut].resseq < m->atoms[0].resseq + 10)
        cut++;
    for (size_t i = cut; i < m->natoms; i++)
        m->atoms[i].xyz[0] += 50;
    /* The CA–CA and C–N bonds between residues 10 and 11. */
    CHECK_INT(mm_pbc_stretched(m, 1, msg, sizeof msg), 2);
    char want[64];
    snprintf(want, sizeof want, "%s:ALA%d:CA–%s:ALA%d:CA", m->atoms[0].chain,
             m->atoms[cut - 1].resseq, m->atoms[0].chain, m->atoms[cut].resseq);
    CHECK_MSG(strstr(msg, want) != NULL, "%s not in %s", want, msg);
    CHECK_INT(mm_pbc_stretched_warning(m, 1, msg, sizeof msg), 2);
    CHECK_MSG(strncmp(msg, "2 bonds stretched past 4 Å", strlen("2 bonds stretched past 4 Å")) == 0,
              "%s", msg);
    mm_mol_free(m);
}

int main(void)
{
    RUN(test_box);
    RUN(test_min_image_analytic);
    RUN(test_min_image_brute);
    RUN(test_unwrap);
    RUN(test_crystal_whole);
    RUN(test_stretched);
    return check_report();
}
