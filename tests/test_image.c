/* tests/test_image.c — viz/image: writers, readers, animations, mosaics and
 * comparison, checked by reading files back through OpenImageIO and, where
 * openimageio-tools is installed, through its `iinfo` (a program we did not
 * write) for the frame count and rate of GIFs.
 */
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "core/err.h"
#include "viz/gif.h"
#include "viz/image.h"

static char tmpdir[] = "/tmp/mm-test-image-XXXXXX";

static const char *tmp_path(const char *name)
{
    static char buf[512];
    snprintf(buf, sizeof buf, "%s/%s", tmpdir, name);
    return buf;
}

/* Files in the scratch folder whose name contains `part`. */
static int count_files(const char *part)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    int n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d)))
        if (strstr(e->d_name, part))
            n++;
    closedir(d);
    return n;
}

/* A gradient with a distinct value in every channel, alpha varying too. */
static unsigned char *gradient(int w, int h)
{
    unsigned char *px = malloc((size_t)w * h * 4);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            unsigned char *p = px + ((size_t)y * w + x) * 4;
            p[0] = (unsigned char)(x * 255 / (w - 1));
            p[1] = (unsigned char)(y * 255 / (h - 1));
            p[2] = (unsigned char)((x * 7 + y * 13) & 255);
            p[3] = (unsigned char)(128 + (x + y) % 128);
        }
    return px;
}

static unsigned char *solid(int w, int h, unsigned char r, unsigned char g,
                            unsigned char b)
{
    unsigned char *px = malloc((size_t)w * h * 4);
    for (size_t i = 0; i < (size_t)w * h; i++) {
        px[4 * i] = r;
        px[4 * i + 1] = g;
        px[4 * i + 2] = b;
        px[4 * i + 3] = 255;
    }
    return px;
}

static void roundtrip(const char *name, double tol)
{
    mm_err err;
    int w = 64, h = 48;
    unsigned char *px = gradient(w, h);
    const char *path = tmp_path(name);
    CHECK_MSG(mm_image_write(path, w, h, 4, px, &err) == MM_OK, "%s: %s", name,
              err.msg);
    mm_image *im = NULL;
    CHECK_MSG(mm_image_read(path, &im, &err) == MM_OK, "%s: %s", name, err.msg);
    if (im) {
        CHECK_INT(im->width, w);
        CHECK_INT(im->height, h);
        CHECK_INT(im->channels, 4);
        mm_image ref = {w, h, 4, px};
        mm_image_diff d;
        CHECK_INT(mm_image_compare(&ref, im, tol, &d, &err), MM_OK);
        CHECK_MSG(d.max_abs <= tol, "%s: max diff %g", name, d.max_abs);
        CHECK_INT(d.n_differ, 0);
        /* the top-left pixel is black-ish in red, the bottom-right full red */
        CHECK_INT(im->px[0], 0);
        CHECK_INT(im->px[((size_t)(h - 1) * w + (w - 1)) * 4], 255);
        CHECK_INT(im->px[((size_t)(h - 1) * w) * 4 + 1], 255);
    }
    mm_image_free(im);
    free(px);
}

/* 1 when two files hold the same bytes. */
static int same_bytes(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        same = ca == cb;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* The same pixels give byte-identical files (no timestamps, no hash order):
 * each format is written, a second passes, and it is written again. */
static void test_deterministic(void)
{
    static const char *ext[] = {"png", "tif", "exr", "gif"};
    mm_err err;
    char first[4][512];
    unsigned char *px = gradient(32, 24);
    for (int i = 0; i < 4; i++) {
        char name[64];
        snprintf(name, sizeof name, "det1.%s", ext[i]);
        snprintf(first[i], sizeof first[i], "%s", tmp_path(name));
        CHECK_INT(mm_image_write(first[i], 32, 24, 4, px, &err), MM_OK);
    }
    sleep(1);
    for (int i = 0; i < 4; i++) {
        char name[64];
        snprintf(name, sizeof name, "det2.%s", ext[i]);
        CHECK_INT(mm_image_write(tmp_path(name), 32, 24, 4, px, &err), MM_OK);
        CHECK_MSG(same_bytes(first[i], tmp_path(name)), "%s files differ", ext[i]);
    }
    free(px);
}

static void test_roundtrip(void)
{
    roundtrip("a.png", 0.0);
    roundtrip("a.tif", 0.0);
    roundtrip("a.exr", 0.0);  /* half floats hold k/255 to better than 1/510 */
    CHECK_INT(count_files(".tmp-"), 0);
}

/* Differences the test builds by hand, so the expected numbers are known. */
static void test_compare(void)
{
    mm_err err;
    int w = 10, h = 10;
    unsigned char *a = solid(w, h, 100, 100, 100), *b = solid(w, h, 100, 100, 100);
    b[4 * 3 + 0] = 110;        /* pixel 3: +10 red */
    b[4 * 3 + 1] = 97;         /*          -3 green */
    b[4 * 57 + 2] = 101;       /* pixel 57: +1 blue */
    mm_image ia = {w, h, 4, a}, ib = {w, h, 4, b};
    mm_image_diff d;
    CHECK_INT(mm_image_compare(&ia, &ib, 0.0, &d, &err), MM_OK);
    CHECK_INT(d.n_differ, 2);
    CHECK_NEAR(d.fraction, 0.02, 1e-12);
    CHECK_NEAR(d.max_abs, 10.0, 1e-4);
    CHECK_NEAR(d.mean_abs, 14.0 / (w * h * 4), 1e-4);
    CHECK_INT(mm_image_compare(&ia, &ib, 2.0, &d, &err), MM_OK);
    CHECK_INT(d.n_differ, 1);
    CHECK_INT(mm_image_compare(&ia, &ib, 10.0, &d, &err), MM_OK);
    CHECK_INT(d.n_differ, 0);
    CHECK_INT(mm_image_compare(&ia, &ia, 0.0, &d, &err), MM_OK);
    CHECK_INT(d.n_differ, 0);
    CHECK_NEAR(d.max_abs, 0.0, 0.0);
    mm_image ic = {w, h - 1, 4, a};
    CHECK_INT(mm_image_compare(&ia, &ic, 0.0, &d, &err), MM_EINVAL);
    free(a);
    free(b);
}

/* `iinfo -v` output for a file, or NULL when iinfo is missing. */
static char *iinfo(const char *path)
{
    char cmd[1024];
    if (access("/usr/bin/iinfo", X_OK) != 0)
        return NULL;
    snprintf(cmd, sizeof cmd, "/usr/bin/iinfo -v -a '%s' 2>&1", path);
    FILE *p = popen(cmd, "r");
    if (!p)
        return NULL;
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    size_t n;
    while ((n = fread(buf + len, 1, cap - 1 - len, p)) > 0)
        len += n;
    buf[len] = '\0';
    pclose(p);
    return buf;
}

static const unsigned char frame_rgb[6][3] = {
    {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}, {0, 255, 255}, {255, 0, 255},
};

static void test_gif(void)
{
    mm_err err;
    int w = 40, h = 30;
    unsigned char *frames[6];
    for (int i = 0; i < 6; i++)
        frames[i] = solid(w, h, frame_rgb[i][0], frame_rgb[i][1], frame_rgb[i][2]);
    const char *path = tmp_path("anim.gif");
    CHECK_MSG(mm_image_write_gif(path, w, h, 6, (const unsigned char *const *)frames,
                                 12.5, &err) == MM_OK, "gif: %s", err.msg);
    int n = 0;
    CHECK_INT(mm_image_count_subimages(path, &n, &err), MM_OK);
    CHECK_INT(n, 6);
    mm_image *im = NULL;
    CHECK_INT(mm_image_read(path, &im, &err), MM_OK);
    if (im) {
        CHECK_INT(im->width, w);
        CHECK_INT(im->height, h);
        CHECK(im->channels >= 3);
        const unsigned char *mid = im->px + ((size_t)(h / 2) * w + w / 2) * im->channels;
        CHECK(mid[0] > 250 && mid[1] < 5 && mid[2] < 5);  /* frame 0 is red */
    }
    mm_image_free(im);
    char *info = iinfo(path);
    if (info) {
        CHECK_MSG(strstr(info, "6 subimages") != NULL, "iinfo: %s", info);
        CHECK_MSG(strstr(info, "(12.5)") != NULL, "iinfo: %s", info);
        free(info);
    } else {
        fprintf(stderr, "  (iinfo not installed: install openimageio-tools)\n");
    }
    CHECK_INT(count_files(".tmp-"), 0);
    for (int i = 0; i < 6; i++)
        free(frames[i]);
}

/* The GIF encoder (viz/gif.c) against giflib, through OpenImageIO's reader:
 * 250 colours on a 5-bit grid are kept exactly (every one its own palette
 * entry) under noise that makes the LZW table fill and restart several
 * times; a gradient whose colours fill the whole RGB cube comes back within
 * the error a 256-colour palette allows (cells about 256/256^(1/3) = 40
 * levels wide: a mean error near 10, at most about 20 in a well-cut cell,
 * which the ordered dither, as wide as the cell, spreads to a mean near 17
 * and at most a cell and a half; test_gif_banding checks what it buys). */
static void gif_case(const char *name, const unsigned char *px, int w, int h, double tol_max,
                     double tol_mean)
{
    mm_err err;
    const unsigned char *frames[1] = {px};
    const char *path = tmp_path(name);
    CHECK_MSG(mm_image_write_gif(path, w, h, 1, frames, 10, &err) == MM_OK, "%s", err.msg);
    mm_image *im = NULL;
    CHECK_INT(mm_image_read(path, &im, &err), MM_OK);
    if (!im)
        return;
    CHECK_INT(im->width, w);
    CHECK_INT(im->height, h);
    double worst = 0, sum = 0;
    for (size_t i = 0; i < (size_t)w * h; i++)
        for (int c = 0; c < 3; c++) {
            double d = fabs((double)im->px[i * im->channels + c] - px[4 * i + c]);
            worst = d > worst ? d : worst;
            sum += d;
        }
    CHECK_MSG(worst <= tol_max, "%s: largest difference %.0f", name, worst);
    CHECK_MSG(sum / (3.0 * w * h) <= tol_mean, "%s: mean difference %.2f", name,
              sum / (3.0 * w * h));
    mm_image_free(im);
}

static void test_gif_encoder(void)
{
    int w = 200, h = 150;
    unsigned char *noise = malloc((size_t)w * h * 4), colours[250][3];
    uint32_t s = 12345;
    for (int k = 0; k < 250; k++)
        for (int c = 0; c < 3; c++) {
            s = s * 1664525u + 1013904223u;
            colours[k][c] = (unsigned char)(((s >> 24) & 31) * 8 + 4);
        }
    for (size_t i = 0; i < (size_t)w * h; i++) {
        s = s * 1664525u + 1013904223u;
        memcpy(noise + 4 * i, colours[(s >> 16) % 250], 3);
        noise[4 * i + 3] = 255;
    }
    gif_case("noise.gif", noise, w, h, 0.0, 0.0);
    unsigned char *grad = gradient(320, 240);
    gif_case("gradient.gif", grad, 320, 240, 64.0, 18.0);
    free(noise);
    free(grad);
}

/* Banding on a gradient test scene: a smooth two-channel ramp (4096 bins of
 * the encoder's histogram, so the 256-colour palette must merge them)
 * written by viz/gif.c with and without its ordered dither, decoded by
 * giflib through OpenImageIO.  Without the dither the ramp falls into flat
 * bands (long runs of one colour along a row, and 8x8 block means off by
 * up to half a palette step); with it the runs are short, the block means
 * follow the source and more distinct colours are used. */
typedef struct band_stats {
    size_t colours, longest_run;
    double block_err;   /* largest |mean over an 8x8 block - source mean|, levels */
} band_stats;

/* Statistics away from a margin of M pixels: at the ramp's ends the
 * palette (box means) cannot reach 0 and 255, with or without a dither. */
#define M 32
static band_stats banding(const char *name, const unsigned char *src, int w, int h, int dither)
{
    band_stats st = {0, 0, 0};
    mm_err err;
    mm_gif *g = NULL;
    const char *path = tmp_path(name);
    CHECK_INT(mm_gif_open(path, w, h, 10, &g, &err), MM_OK);
    mm_gif_set_dither(g, dither);
    CHECK_INT(mm_gif_add(g, src, &err), MM_OK);
    CHECK_INT(mm_gif_close(g, &err), MM_OK);
    mm_image *im = NULL;
    CHECK_INT(mm_image_read(path, &im, &err), MM_OK);
    if (!im)
        return st;
    static unsigned char seen[(1 << 24) / 8];
    memset(seen, 0, sizeof seen);
    for (int y = 0; y < h; y++) {
        size_t run = 0;
        for (int x = 0; x < w; x++) {
            const unsigned char *p = im->px + ((size_t)y * w + x) * im->channels;
            uint32_t k = (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
            st.colours += !(seen[k >> 3] >> (k & 7) & 1);
            seen[k >> 3] |= (unsigned char)(1u << (k & 7));
            const unsigned char *q = p - im->channels;
            run = x > M && !memcmp(p, q, 3) ? run + 1 : 1;
            if (y >= M && y < h - M && x < w - M)
                st.longest_run = run > st.longest_run ? run : st.longest_run;
        }
    }
    for (int by = M; by + 8 <= h - M; by += 8)
        for (int bx = M; bx + 8 <= w - M; bx += 8)
            for (int c = 0; c < 3; c++) {
                double a = 0, b = 0;
                for (int y = by; y < by + 8; y++)
                    for (int x = bx; x < bx + 8; x++) {
                        a += im->px[((size_t)y * w + x) * im->channels + c];
                        b += src[((size_t)y * w + x) * 4 + c];
                    }
                double e = fabs(a - b) / 64.0;
                st.block_err = e > st.block_err ? e : st.block_err;
            }
    mm_image_free(im);
    return st;
}

#undef M

static void test_gif_banding(void)
{
    int w = 512, h = 256;
    unsigned char *px = malloc((size_t)w * h * 4);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            unsigned char *p = px + ((size_t)y * w + x) * 4;
            p[0] = (unsigned char)(x * 255 / (w - 1));
            p[1] = (unsigned char)(y * 255 / (h - 1));
            p[2] = 96;
            p[3] = 255;
        }
    band_stats flat = banding("band_flat.gif", px, w, h, 0);
    band_stats dith = banding("band_dith.gif", px, w, h, 1);
    printf("gif banding: undithered %zu colours, run %zu px, block error %.2f; "
           "dithered %zu colours, run %zu px, block error %.2f\n", flat.colours,
           flat.longest_run, flat.block_err, dith.colours, dith.longest_run, dith.block_err);
    /* A run of one colour is still legitimate where the ramp passes a
     * palette colour exactly; a band is the whole palette step (32 px). */
    CHECK_MSG(flat.longest_run >= 28 && flat.block_err >= 4.0,
              "the undithered ramp bands (run %zu, block error %.2f)", flat.longest_run,
              flat.block_err);
    CHECK_MSG(dith.longest_run <= 20, "no flat band in the dithered ramp (run %zu)",
              dith.longest_run);
    CHECK_MSG(dith.block_err <= 2.0,
              "dithered block means follow the ramp: %.2f vs %.2f", dith.block_err,
              flat.block_err);
    CHECK_MSG(dith.colours >= flat.colours, "colours %zu vs %zu", dith.colours, flat.colours);
    banding("band_dith2.gif", px, w, h, 1);
    CHECK_MSG(same_bytes(tmp_path("band_dith.gif"), tmp_path("band_dith2.gif")),
              "the dithered GIF has the same bytes on a second run");
    free(px);
}

static void test_anim_stream(void)
{
    mm_err err;
    int w = 16, h = 16;
    unsigned char *f = solid(w, h, 10, 20, 30);
    mm_anim *a = NULL;
    const char *path = tmp_path("stream.gif");
    CHECK_INT(mm_anim_open(path, w, h, 10, &a, &err), MM_OK);
    for (int i = 0; i < 3; i++)
        CHECK_INT(mm_anim_add(a, f, &err), MM_OK);
    struct stat st;
    CHECK(stat(path, &st) != 0);  /* nothing at the target until closed */
    CHECK_INT(mm_anim_close(a, &err), MM_OK);
    int n = 0;
    CHECK_INT(mm_image_count_subimages(path, &n, &err), MM_OK);
    CHECK_INT(n, 3);
    /* an abandoned animation leaves nothing behind */
    a = NULL;
    const char *gone = tmp_path("abandoned.gif");
    CHECK_INT(mm_anim_open(gone, w, h, 10, &a, &err), MM_OK);
    CHECK_INT(mm_anim_add(a, f, &err), MM_OK);
    mm_anim_free(a);
    CHECK(stat(gone, &st) != 0);
    CHECK_INT(count_files(".tmp-"), 0);
    /* no frames: an error and no file */
    a = NULL;
    CHECK_INT(mm_anim_open(gone, w, h, 10, &a, &err), MM_OK);
    CHECK_INT(mm_anim_close(a, &err), MM_EEMPTY);
    CHECK(stat(gone, &st) != 0);
    CHECK_INT(mm_anim_open(tmp_path("x.png"), w, h, 10, &a, &err), MM_EUNSUP);
    CHECK_INT(mm_anim_open(path, w, h, 0, &a, &err), MM_EINVAL);
    CHECK_INT(count_files(".tmp-"), 0);
    free(f);
}

static void test_strip(void)
{
    mm_err err;
    int w = 8, h = 6;
    unsigned char *frames[5];
    for (int i = 0; i < 5; i++)
        frames[i] = solid(w, h, frame_rgb[i][0], frame_rgb[i][1], frame_rgb[i][2]);
    mm_image *m = NULL;
    CHECK_INT(mm_image_mosaic(w, h, 5, (const unsigned char *const *)frames, 3, &m,
                              &err), MM_OK);
    if (m) {
        CHECK_INT(m->width, 3 * w);
        CHECK_INT(m->height, 2 * h);
        for (int cell = 0; cell < 6; cell++) {
            int cx = (cell % 3) * w + w / 2, cy = (cell / 3) * h + h / 2;
            const unsigned char *p = m->px + ((size_t)cy * m->width + cx) * 4;
            if (cell < 5)
                CHECK_MSG(memcmp(p, frame_rgb[cell], 3) == 0, "cell %d", cell);
            else
                CHECK(p[0] == 255 && p[1] == 255 && p[2] == 255);
        }
        const char *path = tmp_path("strip.png");
        CHECK_INT(mm_image_write_strip(path, w, h, 5,
                                       (const unsigned char *const *)frames, 3, &err),
                  MM_OK);
        mm_image *back = NULL;
        CHECK_INT(mm_image_read(path, &back, &err), MM_OK);
        mm_image_diff d;
        if (back)
            CHECK_INT(mm_image_compare(m, back, 0.0, &d, &err), MM_OK);
        if (back)
            CHECK_INT(d.n_differ, 0);
        mm_image_free(back);
    }
    mm_image_free(m);
    m = NULL;
    CHECK_INT(mm_image_mosaic(w, h, 5, (const unsigned char *const *)frames, 0, &m,
                              &err), MM_OK);
    if (m)
        CHECK(m->width == 5 * w && m->height == h);
    mm_image_free(m);
    for (int i = 0; i < 5; i++)
        free(frames[i]);
}

static void test_errors(void)
{
    mm_err err;
    unsigned char px[16] = {0};
    CHECK_INT(mm_image_write("/nonexistent-dir/x.png", 2, 2, 4, px, &err), MM_EIO);
    CHECK_INT(mm_image_write(tmp_path("x.unknownext"), 2, 2, 4, px, &err), MM_EUNSUP);
    CHECK_INT(count_files("unknownext"), 0);
    CHECK_INT(mm_image_write(tmp_path("y.png"), 0, 2, 4, px, &err), MM_EINVAL);
    CHECK_INT(mm_image_write(tmp_path("y.png"), 2, 2, 2, px, &err), MM_EINVAL);
    mm_image *im = NULL;
    CHECK_INT(mm_image_read(tmp_path("missing.png"), &im, &err), MM_EIO);
    CHECK(im == NULL);
    CHECK(strstr(err.msg, "missing.png") != NULL);
    /* an existing file is replaced whole */
    const char *path = tmp_path("replace.png");
    unsigned char *a = solid(4, 4, 1, 2, 3), *b = solid(4, 4, 200, 100, 50);
    CHECK_INT(mm_image_write(path, 4, 4, 4, a, &err), MM_OK);
    CHECK_INT(mm_image_write(path, 4, 4, 4, b, &err), MM_OK);
    CHECK_INT(mm_image_read(path, &im, &err), MM_OK);
    if (im)
        CHECK(im->px[0] == 200 && im->px[1] == 100 && im->px[2] == 50);
    mm_image_free(im);
    mm_image_free(NULL);
    mm_anim_free(NULL);
    free(a);
    free(b);
}

static void remove_tmpdir(void)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    char path[1024];
    if (!d)
        return;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.' && (e->d_name[1] == '\0' ||
                                    (e->d_name[1] == '.' && e->d_name[2] == '\0')))
            continue;
        snprintf(path, sizeof path, "%s/%s", tmpdir, e->d_name);
        unlink(path);
    }
    closedir(d);
    rmdir(tmpdir);
}

int main(void)
{
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    RUN(test_roundtrip);
    RUN(test_compare);
    RUN(test_deterministic);
    RUN(test_gif);
    RUN(test_gif_encoder);
    RUN(test_gif_banding);
    RUN(test_anim_stream);
    RUN(test_strip);
    RUN(test_errors);
    if (!getenv("MM_KEEP")) remove_tmpdir();
    return check_report();
}
