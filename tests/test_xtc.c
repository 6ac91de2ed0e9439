/* XTC and TRR: our XTC writer read back by our reader within the precision
 * (compressed and plain frames, runs of close atoms that move the
 * difference width up and down, coordinates too far apart for the packed
 * form), seeking in any order, step/time/box; cut and corrupt files give
 * warnings or errors naming the frame, never a crash; hand-made TRR files
 * in single and double precision with and without box, x, v and f; and
 * the trajectory source over an XTC with a PDB topology.  MDAnalysis, which
 * we did not write, checks the same files in tests/test_xtc_mda.py. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "formats/source.h"
#include "formats/trr.h"
#include "formats/xtc.h"

static char path[256];

/* Deterministic coordinates: water-like triples (atoms within 1 Å of their
 * neighbour, so the writer codes runs), with a few far jumps between
 * groups, so the difference width goes up and down. */
static void fill(double *xyz, size_t n, size_t frame, double spread)
{
    uint32_t s = 12345u + (uint32_t)frame * 7919u;
    double base[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            s = s * 1103515245u + 12345u;
            double r = (double)(s >> 8) / 16777216.0;
            if (i % 3 == 0)
                base[k] = (r - 0.5) * spread * (i % 30 == 0 ? 1.0 : 0.1);
            xyz[3 * i + (size_t)k] = base[k] + (i % 3 ? (r - 0.5) * 1.9 : 0.0);
        }
    }
}

static double max_diff(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fabs(a[i] - b[i]) > m ? fabs(a[i] - b[i]) : m;
    return m;
}

static void write_xtc(size_t n, size_t frames, double precision, double spread)
{
    mm_xtc_writer *w;
    mm_err err;
    double *xyz = malloc(3 * n * sizeof *xyz);
    CHECK(mm_xtc_writer_open(path, n, precision, &w, &err) == MM_OK);
    for (size_t k = 0; k < frames; k++) {
        mm_traj_meta m = {(long)(100 * k), 2.5 * (double)k, {0}, {50 + (double)k, 60, 70, 90, 90, 120}, 1};
        fill(xyz, n, k, spread);
        CHECK(mm_xtc_writer_frame(w, xyz, &m, &err) == MM_OK);
    }
    CHECK(mm_xtc_writer_close(w, &err) == MM_OK);
    free(xyz);
}

static void roundtrip(size_t n, double precision, double spread)
{
    enum { F = 6 };
    double *xyz = malloc(3 * n * sizeof *xyz), *back = malloc(3 * n * sizeof *back);
    mm_xtc *x;
    mm_err err;
    write_xtc(n, F, precision, spread);
    CHECK(mm_xtc_open(path, &x, &err) == MM_OK);
    CHECK_INT(mm_xtc_natoms(x), n);
    CHECK_INT(mm_xtc_nframes(x), F);
    CHECK(mm_xtc_warning(x) == NULL);
    /* Backwards, so every frame is reached by seeking. */
    for (size_t j = 0; j < F; j++) {
        size_t k = F - 1 - j;
        mm_traj_meta m;
        fill(xyz, n, k, spread);
        CHECK(mm_xtc_read_frame(x, k, back, &m, &err) == MM_OK);
        double tol = n <= 9 ? 1e-5 * spread : 10.0 * 0.5 / precision * (1 + 1e-6) + 1e-9;
        CHECK_MSG(max_diff(xyz, back, 3 * n) <= tol, "n %zu precision %g frame %zu: %g > %g",
                  n, precision, k, max_diff(xyz, back, 3 * n), tol);
        CHECK_INT(m.step, 100 * (long)k);
        CHECK_NEAR(m.time_ps, 2.5 * (double)k, 1e-6);
        CHECK_INT(m.has_cell, 1);
        CHECK_NEAR(m.cell[0], 50 + (double)k, 1e-4);
        CHECK_NEAR(m.cell[2], 70, 1e-4);
        CHECK_NEAR(m.cell[3], 90, 1e-4);
        CHECK_NEAR(m.cell[5], 120, 1e-4);
    }
    CHECK(mm_xtc_read_frame(x, F, back, NULL, &err) == MM_EINVAL);
    mm_xtc_close(x);
    free(xyz);
    free(back);
}

static void test_roundtrip(void)
{
    roundtrip(3000, 1000.0, 60.0);
    roundtrip(1000, 100.0, 60.0);
    roundtrip(500, 10000.0, 20.0);
    roundtrip(10, 1000.0, 60.0);
}

/* Plain frames (9 atoms or fewer) and frames whose span needs more than 24
 * bits per axis (the unpacked form). */
static void test_small_and_wide(void)
{
    roundtrip(5, 1000.0, 60.0);
    roundtrip(9, 1000.0, 60.0);
    roundtrip(200, 1000.0, 4e5);
}

static void test_writer_refuses(void)
{
    mm_xtc_writer *w;
    mm_err err;
    double xyz[3 * 12] = {0};
    xyz[4] = 1e12;
    CHECK(mm_xtc_writer_open(path, 0, 1000, &w, &err) == MM_EINVAL);
    CHECK(mm_xtc_writer_open(path, 12, -1, &w, &err) == MM_EINVAL);
    CHECK(mm_xtc_writer_open(path, 12, 1000, &w, &err) == MM_OK);
    CHECK(mm_xtc_writer_frame(w, xyz, NULL, &err) == MM_EINVAL);
    CHECK(strstr(err.msg, "atom 2") != NULL);
    xyz[4] = NAN;
    CHECK(mm_xtc_writer_frame(w, xyz, NULL, &err) == MM_EINVAL);
    CHECK(mm_xtc_writer_close(w, &err) == MM_OK);
}

static long file_size(void)
{
    FILE *f = fopen(path, "rb");
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fclose(f);
    return n;
}

static uint32_t get_be(long at)
{
    unsigned char b[4] = {0, 0, 0, 0};
    FILE *f = fopen(path, "rb");
    fseek(f, at, SEEK_SET);
    CHECK(fread(b, 1, 4, f) == 4);
    fclose(f);
    return (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3];
}

static void put_be(long at, uint32_t v)
{
    unsigned char b[4] = {(unsigned char)(v >> 24), (unsigned char)(v >> 16),
                          (unsigned char)(v >> 8), (unsigned char)v};
    FILE *f = fopen(path, "r+b");
    fseek(f, at, SEEK_SET);
    fwrite(b, 1, 4, f);
    fclose(f);
}

/* Where compressed frame k starts, from the byte counts (at offset 88). */
static long frame_at(int k)
{
    long pos = 0;
    for (int i = 0; i < k; i++)
        pos += 92 + (((long)get_be(pos + 88) + 3) & ~3L);
    return pos;
}

static int opens_with(int want, const char *needle)
{
    mm_xtc *x = NULL;
    mm_err err;
    int rc = mm_xtc_open(path, &x, &err);
    int ok = rc == want && (!needle || (rc ? strstr(err.msg, needle) != NULL
                                           : (mm_xtc_warning(x) && strstr(mm_xtc_warning(x), needle))));
    if (!ok)
        printf("  open gave %d (%s), wanted %d with '%s'\n", rc, rc ? err.msg : "", want,
               needle ? needle : "");
    mm_xtc_close(x);
    return ok;
}

static void test_truncated(void)
{
    enum { N = 300, F = 4 };
    write_xtc(N, F, 1000, 60);
    long size = file_size(), last = frame_at(F - 1);
    long cuts[] = {size - 1, size - 50, last + 91, last + 60, last + 1};
    for (size_t c = 0; c < sizeof cuts / sizeof *cuts; c++) {
        write_xtc(N, F, 1000, 60);
        CHECK(truncate(path, cuts[c]) == 0);
        mm_xtc *x;
        mm_err err;
        CHECK(mm_xtc_open(path, &x, &err) == MM_OK);
        CHECK_INT(mm_xtc_nframes(x), F - 1);
        CHECK_INT(mm_xtc_truncated(x), 1);
        CHECK(mm_xtc_warning(x) && strstr(mm_xtc_warning(x), "frame (4, at byte"));
        double xyz[3 * N];
        CHECK(mm_xtc_read_frame(x, F - 2, xyz, NULL, &err) == MM_OK);
        mm_xtc_close(x);
    }
    CHECK(truncate(path, 40) == 0);
    CHECK(opens_with(MM_EEMPTY, "no complete frame"));
    CHECK(truncate(path, 0) == 0);
    CHECK(opens_with(MM_EEMPTY, "no complete frame"));
}

static void test_corrupt_headers(void)
{
    enum { N = 300, F = 4 };
    write_xtc(N, F, 1000, 60);
    put_be(frame_at(2), 1234);
    CHECK(opens_with(MM_EPARSE, "frame 3 (byte"));
    write_xtc(N, F, 1000, 60);
    put_be(frame_at(1) + 4, N + 1);
    CHECK(opens_with(MM_EPARSE, "frame 2 (byte"));
    write_xtc(N, F, 1000, 60);
    put_be(frame_at(1) + 52, N + 1);
    CHECK(opens_with(MM_EPARSE, "atom count is not valid"));
    write_xtc(N, F, 1000, 60);
    put_be(0, 0x4154 << 16 | 0x4f4d);  /* "ATOM" */
    CHECK(opens_with(MM_EPARSE, "not an XTC file"));
    /* A byte count past the end: that frame and the rest are a cut tail. */
    write_xtc(N, F, 1000, 60);
    put_be(frame_at(2) + 88, 0x7ffffff0u);
    CHECK(opens_with(MM_OK, "frame (3,"));
    /* A huge atom count with a few bytes of data is refused before anyone
     * allocates for it. */
    write_xtc(N, F, 1000, 60);
    put_be(4, 0x7fffff00u);
    put_be(52, 0x7fffff00u);
    CHECK(opens_with(MM_EPARSE, "cannot fit in"));
}

/* All atoms at one point: a box of size 1 (1 bit per atom) and runs. */
static void test_degenerate(void)
{
    enum { N = 100 };
    double xyz[3 * N], back[3 * N];
    mm_xtc_writer *w;
    mm_xtc *x;
    mm_err err;
    for (size_t i = 0; i < 3 * N; i++)
        xyz[i] = 12.5;
    CHECK(mm_xtc_writer_open(path, N, 1000, &w, &err) == MM_OK);
    CHECK(mm_xtc_writer_frame(w, xyz, NULL, &err) == MM_OK);
    CHECK(mm_xtc_writer_close(w, &err) == MM_OK);
    CHECK(mm_xtc_open(path, &x, &err) == MM_OK);
    CHECK(mm_xtc_read_frame(x, 0, back, NULL, &err) == MM_OK);
    CHECK(max_diff(xyz, back, 3 * N) < 1e-9);
    mm_xtc_close(x);
}

/* A frame whose coder parameters are impossible fails alone, naming it. */
static void corrupt_field(long off, uint32_t v, const char *needle)
{
    enum { N = 300, F = 4 };
    double xyz[3 * N];
    mm_xtc *x;
    mm_err err;
    write_xtc(N, F, 1000, 60);
    put_be(frame_at(1) + off, v);
    CHECK(mm_xtc_open(path, &x, &err) == MM_OK);
    CHECK(mm_xtc_read_frame(x, 0, xyz, NULL, &err) == MM_OK);
    CHECK(mm_xtc_read_frame(x, 1, xyz, NULL, &err) == MM_EPARSE);
    CHECK_MSG(strstr(err.msg, "frame 2 (byte") && strstr(err.msg, needle), "%s", err.msg);
    CHECK(mm_xtc_read_frame(x, 2, xyz, NULL, &err) == MM_OK);
    mm_xtc_close(x);
}

static void test_corrupt_coder(void)
{
    corrupt_field(84, 3, "small-difference index");
    corrupt_field(84, 200, "small-difference index");
    corrupt_field(56, 0, "precision");
    corrupt_field(56, 0x7fc00000u, "precision");        /* NaN */
    corrupt_field(60, 0x7fffffffu, "coordinate range");  /* minint > maxint */
}

/* Random bytes in the compressed data decode to something or fail with a
 * message; they never read or write out of bounds (the SAN build checks). */
static void test_garbage_data(void)
{
    enum { N = 300, F = 3 };
    double xyz[3 * N];
    int ok = 0, failed = 0;
    uint32_t s = 99;
    for (int trial = 0; trial < 200; trial++) {
        write_xtc(N, F, 1000, 60);
        long at = frame_at(1), len = (long)get_be(at + 88);
        for (int j = 0; j < 1 + trial % 40; j++) {
            s = s * 1103515245u + 12345u;
            put_be(at + 92 + (long)((s >> 8) % (uint32_t)(len - 4)), s ^ 0x5a5a5a5au);
        }
        mm_xtc *x;
        mm_err err;
        CHECK(mm_xtc_open(path, &x, &err) == MM_OK);
        int rc = mm_xtc_read_frame(x, 1, xyz, NULL, &err);
        ok += rc == MM_OK;
        failed += rc == MM_EPARSE && strstr(err.msg, "frame 2") != NULL;
        mm_xtc_close(x);
    }
    CHECK_INT(ok + failed, 200);
    CHECK(failed > 0);
}

/* ---- TRR, written here by hand in GROMACS' layout -------------------- */

static void be_put(FILE *f, uint64_t v, int bytes)
{
    for (int i = bytes - 1; i >= 0; i--)
        fputc((int)(v >> (8 * i)) & 0xff, f);
}

static void put_real(FILE *f, double v, int real)
{
    if (real == 4) {
        float x = (float)v;
        uint32_t u;
        memcpy(&u, &x, 4);
        be_put(f, u, 4);
    } else {
        uint64_t u;
        memcpy(&u, &v, 8);
        be_put(f, u, 8);
    }
}

/* One frame: parts is MM_TRR_BOX | MM_TRR_X | MM_TRR_V | MM_TRR_F; v = x * 2
 * and f = -x. */
static void trr_frame(FILE *f, size_t n, int real, int parts, long step, const double *x)
{
    int32_t blk = (int32_t)(3 * n * (size_t)real);
    int32_t sizes[13] = {0, 0, parts & MM_TRR_BOX ? 9 * real : 0, 0, 0, 0, 0,
                         parts & MM_TRR_X ? blk : 0, parts & MM_TRR_V ? blk : 0,
                         parts & MM_TRR_F ? blk : 0, (int32_t)n, (int32_t)step, 0};
    be_put(f, 1993, 4);
    be_put(f, 13, 4);
    be_put(f, 12, 4);
    fwrite("GMX_trn_file", 1, 12, f);
    for (int i = 0; i < 13; i++)
        be_put(f, (uint32_t)sizes[i], 4);
    put_real(f, 0.5 * (double)step, real);
    put_real(f, 0.0, real);
    double box[9] = {4.5, 0, 0, 0, 5.5, 0, 0, 0, 6.5};
    for (int i = 0; (parts & MM_TRR_BOX) && i < 9; i++)
        put_real(f, box[i], real);
    for (int b = 0; b < 3; b++)
        for (size_t i = 0; (parts & (MM_TRR_X << b)) && i < 3 * n; i++)
            put_real(f, x[i] / 10.0 * (b == 0 ? 1.0 : b == 1 ? 2.0 : -1.0), real);
}

static void trr_case(int real)
{
    enum { N = 50 };
    double x[3 * N], back[3 * N], v[3 * N], fo[3 * N];
    static const int parts[] = {MM_TRR_BOX | MM_TRR_X, MM_TRR_V, MM_TRR_X | MM_TRR_V | MM_TRR_F,
                                MM_TRR_BOX | MM_TRR_X | MM_TRR_F};
    fill(x, N, 0, 30);
    FILE *f = fopen(path, "wb");
    for (int k = 0; k < 4; k++)
        trr_frame(f, N, real, parts[k], 10 * k, x);
    fclose(f);
    mm_trr *t;
    mm_err err;
    mm_traj_meta m;
    CHECK(mm_trr_open(path, &t, &err) == MM_OK);
    CHECK_INT(mm_trr_natoms(t), N);
    CHECK_INT(mm_trr_nframes(t), 4);
    for (int k = 3; k >= 0; k--)
        CHECK_INT(mm_trr_frame_flags(t, (size_t)k) & ~MM_TRR_DOUBLE, parts[k]);
    CHECK_INT(!!(mm_trr_frame_flags(t, 0) & MM_TRR_DOUBLE), real == 8);
    double tol = real == 8 ? 1e-12 : 1e-5;
    CHECK(mm_trr_read_frame(t, 2, back, v, fo, &m, &err) == MM_OK);
    CHECK(max_diff(back, x, 3 * N) < tol);
    for (size_t i = 0; i < 3 * N; i++) {
        CHECK_NEAR(v[i], 2 * x[i], 2 * tol);
        CHECK_NEAR(fo[i], -x[i] / 100.0, tol);
    }
    CHECK_INT(m.step, 20);
    CHECK_NEAR(m.time_ps, 10.0, 1e-12);
    CHECK_INT(m.has_cell, 0);
    CHECK(mm_trr_read_frame(t, 0, back, NULL, NULL, &m, &err) == MM_OK);
    CHECK_INT(m.has_cell, 1);
    CHECK_NEAR(m.cell[0], 45.0, 1e-5);
    CHECK_NEAR(m.cell[2], 65.0, 1e-5);
    CHECK_NEAR(m.cell[4], 90.0, 1e-9);
    CHECK(mm_trr_read_frame(t, 1, back, NULL, NULL, &m, &err) == MM_EINVAL);
    CHECK(strstr(err.msg, "frame 2 holds no coordinates") != NULL);
    CHECK(mm_trr_read_frame(t, 0, back, v, NULL, &m, &err) == MM_EINVAL);
    mm_trr_close(t);
}

static void test_trr(void)
{
    trr_case(4);
    trr_case(8);
}

static int trr_opens(int want, const char *needle)
{
    mm_trr *t = NULL;
    mm_err err;
    int rc = mm_trr_open(path, &t, &err);
    const char *msg = rc ? err.msg : mm_trr_warning(t);
    int ok = rc == want && (!needle || (msg && strstr(msg, needle)));
    if (!ok)
        printf("  TRR open gave %d (%s), wanted %d with '%s'\n", rc, msg ? msg : "", want, needle);
    mm_trr_close(t);
    return ok;
}

static void test_trr_hostile(void)
{
    enum { N = 20 };
    double x[3 * N];
    fill(x, N, 0, 30);
    FILE *f = fopen(path, "wb");
    for (int k = 0; k < 3; k++)
        trr_frame(f, N, 4, MM_TRR_BOX | MM_TRR_X, k, x);
    fclose(f);
    long size = file_size(), fsize = size / 3;
    CHECK(truncate(path, size - 7) == 0);
    CHECK(trr_opens(MM_OK, "frame (3, at byte"));
    CHECK(truncate(path, 2 * fsize + 30) == 0);
    CHECK(trr_opens(MM_OK, "frame (3, at byte"));
    CHECK(truncate(path, 10) == 0);
    CHECK(trr_opens(MM_EEMPTY, "no complete frame"));
    f = fopen(path, "wb");
    for (int k = 0; k < 3; k++)
        trr_frame(f, N, 4, MM_TRR_BOX | MM_TRR_X, k, x);
    fclose(f);
    put_be(fsize + 24 + 4 * 10, N + 1);   /* frame 2's natoms: sizes disagree */
    CHECK(trr_opens(MM_EPARSE, "frame 2 (byte"));
    put_be(fsize + 24 + 4 * 10, N);
    put_be(fsize + 24 + 4 * 7, 0x7ffffff0u);   /* frame 2's x size */
    CHECK(trr_opens(MM_EPARSE, "block sizes"));
    put_be(fsize + 24 + 4 * 7, 12 * N);
    put_be(fsize + 24, 8);   /* an input-record block */
    CHECK(trr_opens(MM_EUNSUP, "frame 2"));
    put_be(fsize + 24, 0);
    put_be(2 * fsize, 7);
    CHECK(trr_opens(MM_EPARSE, "frame 3 (byte"));
    put_be(0, 7);
    CHECK(trr_opens(MM_EPARSE, "not a TRR file"));
    f = fopen(path, "wb");
    trr_frame(f, N, 4, MM_TRR_V, 0, x);
    fclose(f);
    CHECK(trr_opens(MM_EEMPTY, "no frame holds coordinates"));
}

/* The source: an XTC with a PDB topology gives the topology's atoms at the
 * XTC's coordinates, with the frame's box, time and step. */
static void test_source(void)
{
    const char *top = check_data("adk/adk_closed.pdb");
    mm_source *s;
    mm_frame fr;
    mm_err err;
    write_xtc(3341, 3, 1000, 60);
    const char *paths[1] = {path};
    CHECK(mm_source_is_trajectory(path) && !mm_source_is_dcd(path));
    CHECK(mm_source_open(paths, 1, NULL, NULL, &s, &err) == MM_EINVAL);
    CHECK(strstr(err.msg, "an XTC trajectory needs its topology") != NULL);
    CHECK(mm_source_open(paths, 1, top, NULL, &s, &err) == MM_OK);
    CHECK_INT(mm_source_nframes(s), 3);
    CHECK_STR(mm_source_trajectory_format(s), "XTC");
    CHECK(mm_source_frame(s, 2, &fr, &err) == MM_OK);
    double xyz[3 * 3341];
    fill(xyz, 3341, 2, 60);
    CHECK_NEAR(fr.mol->atoms[3340].xyz[2], xyz[3 * 3341 - 1], 0.0051);
    CHECK_STR(fr.mol->atoms[0].name, "N");
    CHECK_INT(fr.has_cell, 1);
    CHECK_NEAR(fr.cell[0], 52, 1e-4);
    CHECK_INT(fr.has_time, 1);
    CHECK_NEAR(fr.time_ps, 5.0, 1e-6);
    CHECK_INT(fr.step, 200);
    CHECK_INT(fr.mol->has_cell, 1);
    mm_frame_release(&fr);
    mm_source_free(s);
}

int main(void)
{
    snprintf(path, sizeof path, "/tmp/mm_test_xtc_%d.xtc", (int)getpid());
    RUN(test_roundtrip);
    RUN(test_small_and_wide);
    RUN(test_writer_refuses);
    RUN(test_truncated);
    RUN(test_corrupt_headers);
    RUN(test_corrupt_coder);
    RUN(test_degenerate);
    RUN(test_garbage_data);
    RUN(test_trr);
    RUN(test_trr_hostile);
    RUN(test_source);
    unlink(path);
    return check_report();
}
