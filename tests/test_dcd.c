/* DCD reader: synthetic files in both byte orders, with and without unit
 * cells, truncated and fixed-atom files, headers whose cell or 4-D flag the
 * body contradicts; the real adk_dims.dcd (when ../shared/data is present),
 * whose header claims 500 frames while the file holds 98 (a warning), and its
 * excerpt in tests/data, written by MDAnalysis. */
#include <unistd.h>

#include "check.h"
#include "formats/dcd.h"

static char path[256];

static void fill(double *xyz, size_t n, size_t frames)
{
    for (size_t i = 0; i < 3 * n * frames; i++)
        xyz[i] = (double)(float)(0.25 * (double)i - 7.5);
}

static void roundtrip(int swap, int cells)
{
    enum { N = 7, F = 5 };
    double xyz[3 * N * F], back[3 * N], cell[6], c[6 * F];
    mm_dcd *d;
    mm_err err;
    fill(xyz, N, F);
    for (int k = 0; k < F; k++) {
        double one[6] = {50 + k, 60, 70, 90, 100, 120};
        memcpy(c + 6 * k, one, sizeof one);
    }
    CHECK(mm_dcd_write(path, N, F, xyz, cells ? c : NULL, swap, &err) == MM_OK);
    CHECK(mm_dcd_open(path, &d, &err) == MM_OK);
    CHECK_INT(mm_dcd_natoms(d), N);
    CHECK_INT(mm_dcd_nframes(d), F);
    CHECK_INT(mm_dcd_has_cell(d), cells);
    CHECK_INT(mm_dcd_truncated(d), 0);
    for (size_t k = 0; k < F; k++) {
        CHECK(mm_dcd_read_frame(d, k, back, cell, &err) == MM_OK);
        CHECK(memcmp(back, xyz + 3 * N * k, sizeof back) == 0);
        if (cells) {
            CHECK_NEAR(cell[0], 50.0 + (double)k, 1e-12);
            CHECK_NEAR(cell[3], 90, 1e-12);
            CHECK_NEAR(cell[5], 120, 1e-12);
        }
    }
    CHECK(mm_dcd_read_frame(d, F, back, NULL, &err) == MM_EINVAL);
    mm_dcd_close(d);
}

static void test_truncated_and_bad(void)
{
    enum { N = 4, F = 3 };
    double xyz[3 * N * F];
    mm_dcd *d = NULL;
    mm_err err;
    fill(xyz, N, F);
    CHECK(mm_dcd_write(path, N, F, xyz, NULL, 0, &err) == MM_OK);
    FILE *f = fopen(path, "r+b");
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fclose(f);
    CHECK(truncate(path, size - 10) == 0);
    CHECK(mm_dcd_open(path, &d, &err) == MM_OK);
    CHECK_INT(mm_dcd_nframes(d), F - 1);
    CHECK_INT(mm_dcd_truncated(d), 1);
    CHECK_MSG(mm_dcd_warning(d) && strstr(mm_dcd_warning(d), "last frame is cut short"), "%s",
              mm_dcd_warning(d) ? mm_dcd_warning(d) : "no warning");
    mm_dcd_close(d);
    /* Fixed atoms: NAMNF is icntrl[8], at byte 4 + 4 + 32. */
    CHECK(mm_dcd_write(path, N, F, xyz, NULL, 0, &err) == MM_OK);
    f = fopen(path, "r+b");
    int namnf = 2;
    fseek(f, 40, SEEK_SET);
    fwrite(&namnf, 4, 1, f);
    fclose(f);
    d = NULL;
    CHECK(mm_dcd_open(path, &d, &err) == MM_EUNSUP);
    CHECK(strstr(err.msg, "fixed atoms") != NULL);
    CHECK(d == NULL);
    f = fopen(path, "wb");
    fputs("ATOM this is not a DCD file at all\n", f);
    fclose(f);
    CHECK(mm_dcd_open(path, &d, &err) == MM_EPARSE);
    CHECK(strstr(err.msg, "not a DCD") != NULL);
    CHECK(mm_dcd_open("/nonexistent.dcd", &d, &err) == MM_EIO);
}

/* Sets icntrl[k] (k = 10: cells, 11: 4 dimensions) of the file at path. */
static void set_flag(int k, int v)
{
    FILE *f = fopen(path, "r+b");
    fseek(f, 8 + 4 * k, SEEK_SET);
    fwrite(&v, 4, 1, f);
    fclose(f);
}

/* A header whose layout the body does not follow is an error naming the
 * frame; a whole number of frames under the claimed 4-D layout can only be
 * caught by the header's frame count, which then warns. */
static void test_layout(void)
{
    enum { N = 7 };
    double xyz[3 * N * 5], c[6 * 5];
    mm_dcd *d = NULL;
    mm_err err;
    fill(xyz, N, 5);
    for (int k = 0; k < 6 * 5; k++)
        c[k] = 90;
    CHECK(mm_dcd_write(path, N, 5, xyz, NULL, 0, &err) == MM_OK);
    set_flag(11, 1);   /* 15 records of 3-D frames read as frames of 4 */
    CHECK(mm_dcd_open(path, &d, &err) == MM_EPARSE);
    CHECK_MSG(strstr(err.msg, "4 dimensions") && strstr(err.msg, "frame 4"), "%s", err.msg);
    CHECK(d == NULL);
    CHECK(mm_dcd_write(path, N, 4, xyz, NULL, 0, &err) == MM_OK);
    set_flag(11, 1);   /* 12 records: 3 whole 4-D frames, the header says 4 */
    CHECK(mm_dcd_open(path, &d, &err) == MM_OK);
    CHECK(d && mm_dcd_nframes(d) == 3);
    CHECK(d && mm_dcd_warning(d) && strstr(mm_dcd_warning(d), "claims 4 frames, the file holds 3"));
    mm_dcd_close(d);
    d = NULL;
    CHECK(mm_dcd_write(path, N, 5, xyz, NULL, 0, &err) == MM_OK);
    set_flag(10, 1);   /* a cell record announced but absent */
    CHECK(mm_dcd_open(path, &d, &err) == MM_EPARSE);
    CHECK_MSG(strstr(err.msg, "record 1 holds 28 bytes") != NULL, "%s", err.msg);
    CHECK(mm_dcd_write(path, N, 5, xyz, c, 0, &err) == MM_OK);
    set_flag(10, 0);   /* cell records present but not announced */
    CHECK(mm_dcd_open(path, &d, &err) == MM_EPARSE);
    CHECK_MSG(strstr(err.msg, "holds 48 bytes") != NULL, "%s", err.msg);
    CHECK(d == NULL);
    /* A consistent file has no warning. */
    CHECK(mm_dcd_write(path, N, 5, xyz, c, 0, &err) == MM_OK);
    CHECK(mm_dcd_open(path, &d, &err) == MM_OK);
    CHECK(d && mm_dcd_warning(d) == NULL);
    mm_dcd_close(d);
}

static void test_adk(void)
{
    mm_dcd *d;
    mm_err err;
    const char *full = check_shared("adk/adk_dims.dcd", "the full 98-frame adk_dims.dcd");
    if (!full)
        return;
    if (mm_dcd_open(full, &d, &err) != MM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    CHECK_INT(mm_dcd_natoms(d), 3341);
    CHECK_INT(mm_dcd_nframes(d), 98);
    CHECK_INT(mm_dcd_header_frames(d), 500);
    CHECK_INT(mm_dcd_truncated(d), 0);
    CHECK(mm_dcd_warning(d) && strcmp(mm_dcd_warning(d), "the header claims 500 frames, the file "
                                      "holds 98") == 0);
    double *xyz = malloc(3 * 3341 * sizeof *xyz);
    CHECK(mm_dcd_read_frame(d, 97, xyz, NULL, &err) == MM_OK);
    CHECK(mm_dcd_read_frame(d, 0, xyz, NULL, &err) == MM_OK);
    free(xyz);
    mm_dcd_close(d);
}

/* The excerpt in tests/data (frames 1, 11, ..., 91, 98 of adk_dims.dcd,
 * written by MDAnalysis: tests/data/make_excerpt.py) is a whole DCD with a
 * zeroed unit cell; with the full file beside it, each of its frames is
 * that frame of the full file to the float. */
static void test_adk_excerpt(void)
{
    mm_dcd *d, *full = NULL;
    mm_err err;
    if (mm_dcd_open(check_data("adk/adk_dims_excerpt.dcd"), &d, &err) != MM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    CHECK_INT(mm_dcd_natoms(d), 3341);
    CHECK_INT(mm_dcd_nframes(d), 11);
    CHECK_INT(mm_dcd_header_frames(d), 11);
    CHECK_INT(mm_dcd_truncated(d), 0);
    const char *path_full = check_shared("adk/adk_dims.dcd", "excerpt frames against the full adk_dims.dcd");
    if (path_full && mm_dcd_open(path_full, &full, &err) != MM_OK)
        CHECK_MSG(0, "%s", err.msg);
    double *xyz = malloc(2 * 3 * 3341 * sizeof *xyz), cell[6];
    for (size_t k = 0; xyz && k < 11; k++) {
        CHECK(mm_dcd_read_frame(d, k, xyz, cell, &err) == MM_OK);
        if (!full)
            continue;
        size_t src = k < 10 ? 10 * k : 97, diff = 0;
        CHECK(mm_dcd_read_frame(full, src, xyz + 3 * 3341, NULL, &err) == MM_OK);
        for (size_t i = 0; i < 3 * 3341; i++)
            diff += xyz[i] != xyz[3 * 3341 + i];
        CHECK_MSG(diff == 0, "excerpt frame %zu: %zu coordinates differ from frame %zu", k + 1, diff, src + 1);
    }
    free(xyz);
    mm_dcd_close(full);
    mm_dcd_close(d);
}

static void test_swapped(void) { roundtrip(1, 0); }
static void test_native(void) { roundtrip(0, 0); }
static void test_cells(void) { roundtrip(0, 1); }
static void test_cells_swapped(void) { roundtrip(1, 1); }

int main(void)
{
    snprintf(path, sizeof path, "/tmp/mm_test_dcd_%d.dcd", (int)getpid());
    RUN(test_native);
    RUN(test_swapped);
    RUN(test_cells);
    RUN(test_cells_swapped);
    RUN(test_truncated_and_bad);
    RUN(test_layout);
    RUN(test_adk);
    RUN(test_adk_excerpt);
    unlink(path);
    return check_report();
}
