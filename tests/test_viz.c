/* tests/test_viz.c — viz/scene, viz/xvfb and viz/palette.
 *
 * Renders are checked by content against analytic geometry, never against
 * stored images: a sphere's silhouette against its projected area under the
 * camera the scene reports, colours against the input colours modulo
 * shading, positions against the projection of the centres.  Runs headless:
 * when DISPLAY is unset it starts its own Xvfb through viz/xvfb.
 */
#include <dlfcn.h>
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "core/err.h"
#include "viz/image.h"
#include "viz/palette.h"
#include "viz/chart.h"
#include "viz/scene.h"
#include "viz/session.h"
#include "viz/xvfb.h"

#define W 640
#define H 480

static unsigned char *render(mm_scene *s)
{
    mm_err err;
    unsigned char *px = malloc((size_t)W * H * 4);
    int rc = mm_scene_render_rgba(s, px, &err);
    CHECK_MSG(rc == MM_OK, "render: %s", err.msg);
    if (rc != MM_OK) {
        free(px);
        return NULL;
    }
    return px;
}

static const unsigned char *pixel(const unsigned char *px, int x, int y)
{
    return px + ((size_t)y * W + (size_t)x) * 4;
}

static int is_background(const unsigned char *p, int bg)
{
    return abs(p[0] - bg) <= 2 && abs(p[1] - bg) <= 2 && abs(p[2] - bg) <= 2;
}

typedef struct blob {
    size_t count;
    double cx, cy;  /* centroid */
} blob;

/* Pixels that pass `keep`, with their centroid. */
static blob find_blob(const unsigned char *px, int (*keep)(const unsigned char *))
{
    blob b = {0, 0.0, 0.0};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            if (keep(pixel(px, x, y))) {
                b.count++;
                b.cx += x + 0.5;
                b.cy += y + 0.5;
            }
    if (b.count) {
        b.cx /= (double)b.count;
        b.cy /= (double)b.count;
    }
    return b;
}

static int not_white(const unsigned char *p) { return !is_background(p, 255); }
static int reddish(const unsigned char *p) { return p[0] > p[1] + 60 && p[0] > p[2] + 60; }
static int bluish(const unsigned char *p) { return p[2] > p[0] + 60 && p[2] > p[1] + 60; }
static int greenish(const unsigned char *p) { return p[1] > p[0] + 60 && p[1] > p[2] + 60; }

static double dist3(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The radius in pixels of the silhouette of a sphere of radius r centred on
 * the focal point: a cone of half-angle asin(r/d) seen through a vertical
 * field of view, or r over the parallel scale. */
static double projected_radius(const mm_camera *cam, double r)
{
    if (cam->parallel)
        return r / cam->parallel_scale * (H / 2.0);
    double d = dist3(cam->position, cam->focal);
    double half = cam->view_angle * M_PI / 360.0;
    return (H / 2.0) * tan(asin(r / d)) / tan(half);
}

/* Least-squares fit p = k*c + s*(255,255,255): the colour c under diffuse
 * shading k plus a white specular highlight s.  Returns the RMS residual. */
static double shading_fit(const unsigned char *p, const unsigned char c[3],
                          double *k, double *s)
{
    double a11 = 0, a12 = 0, a22 = 3.0 * 255 * 255, b1 = 0, b2 = 0;
    for (int i = 0; i < 3; i++) {
        a11 += (double)c[i] * c[i];
        a12 += (double)c[i] * 255;
        b1 += (double)c[i] * p[i];
        b2 += 255.0 * p[i];
    }
    double det = a11 * a22 - a12 * a12;
    *k = (b1 * a22 - a12 * b2) / det;
    *s = (a11 * b2 - a12 * b1) / det;
    double res = 0;
    for (int i = 0; i < 3; i++) {
        double e = p[i] - (*k * c[i] + *s * 255.0);
        res += e * e;
    }
    return sqrt(res / 3.0);
}

static mm_scene *new_scene(int parallel)
{
    mm_scene_opts o;
    mm_scene *s = NULL;
    mm_err err;
    mm_scene_opts_default(&o);
    o.parallel = parallel;
    int rc = mm_scene_create(&o, &s, &err);
    CHECK_MSG(rc == MM_OK, "create: %s", err.msg);
    return s;
}

static void one_sphere_case(int parallel)
{
    mm_err err;
    mm_scene *s = new_scene(parallel);
    double c[3] = {1.0, 2.0, 3.0}, r = 5.0;
    mm_sphere_style st;
    mm_sphere_style_default(&st);
    st.rgb[0] = 200, st.rgb[1] = 60, st.rgb[2] = 30;
    int layer = -1;
    CHECK_INT(mm_scene_add_spheres(s, 1, c, &r, &st, &layer, &err), MM_OK);
    CHECK_INT(layer, 0);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    unsigned char *px = render(s);
    mm_camera cam;
    CHECK_INT(mm_scene_get_camera(s, &cam, &err), MM_OK);
    if (px) {
        double rho = projected_radius(&cam, r);
        double expect = M_PI * rho * rho;
        blob b = find_blob(px, not_white);
        CHECK_MSG(fabs((double)b.count - expect) < 0.01 * expect,
                  "disc %zu px, analytic %.0f (rho %.1f)", b.count, expect, rho);
        CHECK_NEAR(b.cx, W / 2.0, 0.5);
        CHECK_NEAR(b.cy, H / 2.0, 0.5);
        /* the silhouette edge sits at the analytic radius on all four sides */
        CHECK(!is_background(pixel(px, W / 2 + (int)(rho - 2), H / 2), 255));
        CHECK(is_background(pixel(px, W / 2 + (int)(rho + 2), H / 2), 255));
        CHECK(!is_background(pixel(px, W / 2, H / 2 - (int)(rho - 2)), 255));
        CHECK(is_background(pixel(px, W / 2, H / 2 - (int)(rho + 2)), 255));
        double k, sp;
        double res = shading_fit(pixel(px, W / 2, H / 2), st.rgb, &k, &sp);
        CHECK_MSG(res < 6.0 && k > 0.6 && k < 1.2 && sp >= -0.02 && sp < 0.4,
                  "centre colour: k %.2f s %.2f residual %.1f", k, sp, res);
    }
    free(px);
    mm_scene_free(s);
}

static void test_one_sphere(void)
{
    one_sphere_case(0);
    one_sphere_case(1);
}

static int not_black(const unsigned char *p) { return !is_background(p, 0); }

/* The light kit and a black background change the shading, never the
 * silhouette. */
static void test_lights_background(void)
{
    mm_err err;
    size_t count[2] = {0, 0};
    unsigned char centre[2][3];
    for (int k = 0; k < 2; k++) {
        mm_scene_opts o;
        mm_scene *s = NULL;
        mm_scene_opts_default(&o);
        o.parallel = 1;
        o.lights = k ? MM_LIGHTS_KIT : MM_LIGHTS_HEADLIGHT;
        o.background = k ? MM_BG_BLACK : MM_BG_WHITE;
        CHECK_INT(mm_scene_create(&o, &s, &err), MM_OK);
        double c[3] = {0, 0, 0}, r = 3;
        mm_scene_add_spheres(s, 1, c, &r, NULL, NULL, &err);
        unsigned char *px = render(s);
        if (px) {
            count[k] = find_blob(px, k ? not_black : not_white).count;
            memcpy(centre[k], pixel(px, W / 2 - 30, H / 2 - 30), 3);
            CHECK(is_background(pixel(px, 2, 2), k ? 0 : 255));
        }
        free(px);
        mm_scene_free(s);
    }
    CHECK_MSG(count[0] > 0 && labs((long)count[0] - (long)count[1]) < 0.01 * count[0],
              "silhouettes %zu vs %zu", count[0], count[1]);
    CHECK(memcmp(centre[0], centre[1], 3) != 0);
}

static void test_two_spheres(void)
{
    mm_err err;
    mm_scene *s = new_scene(1);
    double xyz[6] = {-4, 0, 0, 4, 0, 0}, r[2] = {3, 3};
    unsigned char rgb[6] = {220, 30, 30, 30, 30, 220};
    mm_sphere_style st;
    mm_sphere_style_default(&st);
    st.rgb8 = rgb;
    CHECK_INT(mm_scene_add_spheres(s, 2, xyz, r, &st, NULL, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    unsigned char *px = render(s);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    if (px) {
        blob red = find_blob(px, reddish), blue = find_blob(px, bluish);
        double rho = projected_radius(&cam, 3.0), off = projected_radius(&cam, 4.0);
        CHECK_MSG(red.count > 0.8 * M_PI * rho * rho, "red %zu", red.count);
        CHECK_MSG(blue.count > 0.8 * M_PI * rho * rho, "blue %zu", blue.count);
        CHECK_NEAR(red.cx, W / 2.0 - off, 2.0);   /* x grows to the right */
        CHECK_NEAR(blue.cx, W / 2.0 + off, 2.0);
        CHECK_NEAR(red.cy, H / 2.0, 1.0);
        CHECK_NEAR(blue.count, red.count, 0.01 * red.count);
        int layer = -1;
        size_t idx = 99;
        CHECK_INT(mm_scene_pick(s, (int)(W / 2.0 + off), H / 2, &layer, &idx, &err),
                  MM_OK);
        CHECK_INT(layer, 0);
        CHECK_INT(idx, 1);
        CHECK_INT(mm_scene_pick(s, W / 2, 5, &layer, &idx, &err), MM_EEMPTY);
    }
    free(px);
    mm_scene_free(s);
}

/* A small green sphere hidden behind a large red one, then moved in front. */
static void test_depth(void)
{
    mm_err err;
    mm_scene *s = new_scene(0);
    double xyz[6] = {0, 0, 0, 0, 0, -6}, r[2] = {4, 1.5};
    unsigned char rgb[6] = {220, 30, 30, 30, 200, 30};
    float rgbf[6];
    for (int i = 0; i < 6; i++)
        rgbf[i] = rgb[i] / 255.0f;
    mm_sphere_style st;
    mm_sphere_style_default(&st);
    st.rgbf = rgbf;
    int layer;
    CHECK_INT(mm_scene_add_spheres(s, 2, xyz, r, &st, &layer, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    mm_scene_freeze_camera(s, 1);
    unsigned char *px = render(s);
    if (px) {
        CHECK_INT(find_blob(px, greenish).count, 0);
        CHECK(reddish(pixel(px, W / 2, H / 2)));
    }
    free(px);
    xyz[5] = 5.0;  /* in front of the red sphere now */
    CHECK_INT(mm_scene_update_spheres(s, layer, 2, xyz, NULL, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_X, NULL, &err), MM_OK);  /* frozen */
    px = render(s);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    if (px) {
        /* the near green sphere's silhouette, from its distance to the eye */
        double d = cam.position[2] - 5.0;
        double rho = (H / 2.0) * tan(asin(1.5 / d)) / tan(cam.view_angle * M_PI / 360.0);
        CHECK(greenish(pixel(px, W / 2, H / 2)));
        CHECK(greenish(pixel(px, W / 2 + (int)rho - 3, H / 2)));
        CHECK(greenish(pixel(px, W / 2, H / 2 - (int)rho + 3)));
        CHECK(reddish(pixel(px, W / 2 + (int)rho + 3, H / 2)));
        CHECK(reddish(pixel(px, W / 2, H / 2 - (int)rho - 3)));
    }
    free(px);
    mm_scene_free(s);
}

/* Frozen camera, spheres moved: the disc moves by the projected offset. */
static void test_update_positions(void)
{
    mm_err err;
    mm_scene *s = new_scene(1);
    double c[3] = {0, 0, 0}, r = 2.0;
    int layer;
    CHECK_INT(mm_scene_add_spheres(s, 1, c, &r, NULL, &layer, &err), MM_OK);
    double bounds[6] = {-10, 10, -10, 10, -10, 10};
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, bounds, &err), MM_OK);
    mm_scene_freeze_camera(s, 1);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    double px_per_unit = (H / 2.0) / cam.parallel_scale;
    for (int f = 0; f < 3; f++) {
        c[0] = 3.0 * f;
        c[1] = -2.0 * f;
        CHECK_INT(mm_scene_update_spheres(s, layer, 1, c, NULL, &err), MM_OK);
        CHECK_INT(mm_scene_frame(s, MM_VIEW_BEST, NULL, &err), MM_OK);
        unsigned char *px = render(s);
        if (!px)
            continue;
        blob b = find_blob(px, not_white);
        CHECK_NEAR(b.cx, W / 2.0 + c[0] * px_per_unit, 0.5);
        CHECK_NEAR(b.cy, H / 2.0 - c[1] * px_per_unit, 0.5);
        free(px);
    }
    mm_scene_free(s);
}

static void test_rerender_identical(void)
{
    mm_err err;
    mm_scene *s = new_scene(0);
    enum { N = 200 };
    double xyz[3 * N], r[N];
    unsigned char rgb[3 * N];
    uint32_t seed = 12345;
    for (int i = 0; i < N; i++) {
        for (int k = 0; k < 3; k++) {
            seed = seed * 1664525u + 1013904223u;
            xyz[3 * i + k] = ((seed >> 8) % 2000) / 100.0 - 10.0;
        }
        r[i] = 1.0 + (i % 3) * 0.3;
        mm_palette_category((size_t)i, rgb + 3 * i);
    }
    mm_sphere_style st;
    mm_sphere_style_default(&st);
    st.rgb8 = rgb;
    int layer;
    CHECK_INT(mm_scene_add_spheres(s, N, xyz, r, &st, &layer, &err), MM_OK);
    unsigned char *a = render(s), *b = render(s);
    if (a && b) {
        mm_image ia = {W, H, 4, a}, ib = {W, H, 4, b};
        mm_image_diff d;
        CHECK_INT(mm_image_compare(&ia, &ib, 0.0, &d, &err), MM_OK);
        CHECK_INT(d.n_differ, 0);
        CHECK_NEAR(d.max_abs, 0.0, 0.0);
        mm_scene_freeze_camera(s, 1);
        xyz[0] += 1.0;
        mm_scene_update_spheres(s, layer, N, xyz, NULL, &err);
        unsigned char *c = render(s);
        if (c) {
            mm_image ic = {W, H, 4, c};
            CHECK_INT(mm_image_compare(&ia, &ic, 0.0, &d, &err), MM_OK);
            CHECK_MSG(d.n_differ > 0, "moving a sphere changed nothing");
        }
        free(c);
    }
    free(a);
    free(b);
    mm_scene_free(s);
}

/* A ring of 24 points on a circle of radius 10 (plus its centre, point 24),
 * the 24 edges around it and the 24 triangles of the fan. */
enum { RING = 24 };

static void make_ring(double *xyz, size_t *edges, size_t *tris)
{
    for (int i = 0; i < RING; i++) {
        double a = 2 * M_PI * i / RING;
        xyz[3 * i] = 10 * cos(a);
        xyz[3 * i + 1] = 10 * sin(a);
        xyz[3 * i + 2] = 0;
        edges[2 * i] = (size_t)i;
        edges[2 * i + 1] = (size_t)((i + 1) % RING);
        tris[3 * i] = RING;
        tris[3 * i + 1] = (size_t)i;
        tris[3 * i + 2] = (size_t)((i + 1) % RING);
    }
    xyz[3 * RING] = xyz[3 * RING + 1] = xyz[3 * RING + 2] = 0;
}

/* Every one of 72 rays from the centre crosses a line pixel between the
 * chord's inner distance R cos(pi/24) and R. */
static void check_ring_pixels(const unsigned char *px, double R)
{
    int hits = 0;
    for (int k = 0; k < 72; k++) {
        double a = 2 * M_PI * (k + 0.5) / 72;
        for (double t = R * cos(M_PI / RING) - 3; t <= R + 3; t += 0.5) {
            int x = (int)(W / 2.0 + t * cos(a)), y = (int)(H / 2.0 - t * sin(a));
            if (!is_background(pixel(px, x, y), 255)) {
                hits++;
                break;
            }
        }
    }
    CHECK_INT(hits, 72);
    CHECK(is_background(pixel(px, W / 2, H / 2), 255));
    blob b = find_blob(px, not_white);
    CHECK_MSG(b.count < 2 * M_PI * R * 6, "ring covers %zu px", b.count);
    CHECK_NEAR(b.cx, W / 2.0, 1.0);
    CHECK_NEAR(b.cy, H / 2.0, 1.0);
}

static void test_ring_skeleton(void)
{
    mm_err err;
    mm_scene *s = new_scene(1);
    double xyz[3 * (RING + 1)];
    size_t edges[2 * RING], tris[3 * RING];
    make_ring(xyz, edges, tris);
    mm_skeleton_style st;
    mm_skeleton_style_default(&st);
    st.edge_width = 3;
    int layer;
    CHECK_INT(mm_scene_add_skeleton(s, RING, xyz, RING, edges, 0, NULL, &st,
                                    &layer, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    unsigned char *px = render(s);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    if (px)
        check_ring_pixels(px, 10.0 / cam.parallel_scale * (H / 2.0));
    free(px);
    CHECK_INT(mm_scene_set_skeleton(s, layer, RING + 1, xyz, RING, edges, RING,
                                    tris, &err), MM_OK);
    px = render(s);
    if (px) {
        const unsigned char *c = pixel(px, W / 2 + 20, H / 2 + 20);
        /* steel-blue faces at opacity 0.35 over white: blue stays highest */
        CHECK_MSG(c[2] < 250 && c[2] > c[0] && c[0] < 235, "face pixel %d %d %d",
                  c[0], c[1], c[2]);
    }
    free(px);
    size_t bad[2] = {0, 99};
    CHECK_INT(mm_scene_set_skeleton(s, layer, RING, xyz, 1, bad, 0, NULL, &err),
              MM_EINVAL);
    mm_scene_free(s);
}

/* Points spread in a tilted plane: the best view looks along its normal. */
static void test_best_view(void)
{
    mm_err err;
    mm_scene *s = new_scene(0);
    enum { N = 60 };
    double xyz[3 * N], r[N];
    double u[3] = {1 / sqrt(2.0), 1 / sqrt(2.0), 0}, v[3] = {0, 0, 1};
    for (int i = 0; i < N; i++) {
        double a = 7.0 * cos(0.7 * i) * (1 + i % 5), b = 3.0 * sin(1.3 * i);
        for (int k = 0; k < 3; k++)
            xyz[3 * i + k] = a * u[k] + b * v[k];
        r[i] = 1.0;
    }
    CHECK_INT(mm_scene_add_spheres(s, N, xyz, r, NULL, NULL, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_BEST, NULL, &err), MM_OK);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    double d[3], n = dist3(cam.position, cam.focal);
    for (int k = 0; k < 3; k++)
        d[k] = (cam.position[k] - cam.focal[k]) / n;
    double normal[3] = {1 / sqrt(2.0), -1 / sqrt(2.0), 0};
    double dot = d[0] * normal[0] + d[1] * normal[1] + d[2] * normal[2];
    CHECK_MSG(fabs(dot) > 0.999, "view direction . normal = %f", dot);
    /* most spread (along u) is horizontal, so up is along v */
    double up = cam.up[2];
    CHECK_MSG(fabs(up) > 0.99, "view up %f %f %f", cam.up[0], cam.up[1], cam.up[2]);
    mm_scene_free(s);
}

/* Bonds and translucent voids draw, and bad arguments are refused. */
static void test_bonds_voids_errors(void)
{
    mm_err err;
    mm_scene *s = new_scene(1);
    double xyz[6] = {-6, 0, 0, 6, 0, 0}, r[2] = {1, 1};
    int layer, voids;
    CHECK_INT(mm_scene_add_spheres(s, 2, xyz, r, NULL, &layer, &err), MM_OK);
    size_t pair[2] = {0, 1};
    unsigned char black[3] = {0, 0, 0};
    CHECK_INT(mm_scene_set_bonds(s, layer, 1, pair, 0.4, black, &err), MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    unsigned char *px = render(s);
    if (px) {
        const unsigned char *mid = pixel(px, W / 2, H / 2);
        CHECK_MSG(mid[0] < 120 && mid[1] < 120 && mid[2] < 120,
                  "bond pixel %d %d %d", mid[0], mid[1], mid[2]);
    }
    free(px);
    double vc[3] = {0, 0, 3}, vr = 2.0;
    CHECK_INT(mm_scene_add_voids(s, 1, vc, &vr, NULL, 0.5, &voids, &err), MM_OK);
    px = render(s);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    if (px) {
        /* the void is translucent: the bond shows through it, and the void
         * over white is paler than the void colour, over black darker */
        unsigned char vrgb[3];
        mm_palette_void(vrgb);
        int dx = (int)(1.2 / cam.parallel_scale * (H / 2.0));
        const unsigned char *on = pixel(px, W / 2 + dx, H / 2);
        const unsigned char *off = pixel(px, W / 2 + dx, H / 2 + dx);
        CHECK_MSG(on[0] + on[1] + on[2] + 150 < off[0] + off[1] + off[2],
                  "over bond %d %d %d, over white %d %d %d", on[0], on[1], on[2],
                  off[0], off[1], off[2]);
        CHECK_MSG(off[1] > vrgb[1] + 20 && off[1] < 235 && off[0] > off[1] + 40,
                  "void over white %d %d %d", off[0], off[1], off[2]);
        CHECK_MSG(on[0] < vrgb[0] - 40 && on[0] > on[1] + 20,
                  "void over bond %d %d %d", on[0], on[1], on[2]);
    }
    free(px);
    int l2;
    size_t idx;
    CHECK_INT(mm_scene_pick(s, W / 2, H / 2, &l2, &idx, &err), MM_EEMPTY);
    CHECK_INT(mm_scene_show(s, voids, 0, &err), MM_OK);
    size_t badpair[2] = {0, 2};
    CHECK_INT(mm_scene_set_bonds(s, layer, 1, badpair, 0.4, NULL, &err), MM_EINVAL);
    CHECK_INT(mm_scene_update_spheres(s, layer, 1, xyz, NULL, &err), MM_EINVAL);
    double badr = -1;
    CHECK_INT(mm_scene_add_spheres(s, 1, xyz, &badr, NULL, NULL, &err), MM_EINVAL);
    CHECK(strstr(err.msg, "radius") != NULL);
    CHECK_INT(mm_scene_add_spheres(s, 0, xyz, r, NULL, NULL, &err), MM_EEMPTY);
    CHECK_INT(mm_scene_frame(s, 17, NULL, &err), MM_EINVAL);
    CHECK_INT(mm_scene_update_spheres(s, 5, 2, xyz, NULL, &err), MM_EINVAL);
    mm_scene_free(s);
    mm_scene_free(NULL);
}

/* A void of opacity a over white shows a*C + (1-a)*255, C being the same
 * pixel drawn opaque: over-the-top compositing of one surface. */
static void test_void_opacity(void)
{
    mm_err err;
    double ops[3] = {1.0, 0.5, 0.2};
    unsigned char full[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        mm_scene *s = new_scene(1);
        double c[3] = {0, 0, 0}, r = 2;
        CHECK_INT(mm_scene_add_voids(s, 1, c, &r, NULL, ops[k], NULL, &err), MM_OK);
        unsigned char *px = render(s);
        if (px) {
            const unsigned char *p = pixel(px, W / 2 + 100, H / 2);
            if (k == 0)
                memcpy(full, p, 3);
            for (int ch = 0; ch < 3; ch++) {
                double want = ops[k] * full[ch] + (1 - ops[k]) * 255.0;
                CHECK_MSG(fabs(p[ch] - want) <= 3.0, "opacity %.1f channel %d: "
                          "%d, want %.1f", ops[k], ch, p[ch], want);
            }
        }
        free(px);
        mm_scene_free(s);
    }
}

static void test_chart(void)
{
    enum { N = 100 };
    double x[N], y1[N], y2[N];
    for (int i = 0; i < N; i++) {
        x[i] = i * 0.1;
        y1[i] = sin(x[i]);
        y2[i] = 0.5 * cos(x[i]);
    }
    mm_plot_series sr[2] = {{"rmsd", N, x, y1, NULL}, {"beta1", N, x, y2, NULL}};
    mm_plot p = {"test chart", "time (ps)", "value", W, H, 2, sr, 3.0, 0, 0, NULL, 0};
    unsigned char *px = malloc((size_t)W * H * 4);
    mm_err err;
    CHECK_INT(mm_plot_lines(&p, px, &err), MM_OK);
    size_t ink = 0, near[2] = {0, 0};
    unsigned char c[2][3];
    mm_palette_category(0, c[0]);
    mm_palette_category(1, c[1]);
    for (size_t i = 0; i < (size_t)W * H; i++) {
        const unsigned char *q = px + 4 * i;
        ink += !is_background(q, 255);
        for (int k = 0; k < 2; k++)
            if (abs(q[0] - c[k][0]) + abs(q[1] - c[k][1]) + abs(q[2] - c[k][2]) < 40)
                near[k]++;
    }
    CHECK_MSG(ink > (size_t)W * H / 100 && ink < (size_t)W * H / 2, "ink %zu", ink);
    CHECK_MSG(near[0] > 100 && near[1] > 100, "series pixels %zu %zu", near[0],
              near[1]);
    if (getenv("MM_VIZ_KEEP"))
        mm_image_write("test_chart.png", W, H, 4, px, &err);
    sr[1].n = 0;
    CHECK_INT(mm_plot_lines(&p, px, &err), MM_EEMPTY);
    free(px);
}

/* Whole-number ticks: integers only, inside the range, at most 12, evenly
 * spaced by 1, 2 or 5 times a power of ten, and none for a bad range. */
static void test_integer_ticks(void)
{
    static const double range[][2] = {{0, 3}, {0, 0.5}, {1, 98}, {0, 29},
                                      {-7, 7}, {0, 12345}, {5, 5}};
    double t[64];
    for (size_t r = 0; r < sizeof range / sizeof range[0]; r++) {
        double lo = range[r][0], hi = range[r][1];
        size_t n = mm_plot_integer_ticks(lo, hi, t, 64);
        CHECK_MSG(n >= 1 && n <= 12, "[%g, %g]: %zu ticks", lo, hi, n);
        double step = n > 1 ? t[1] - t[0] : 1, mant = step;
        while (mant >= 10)
            mant /= 10;
        CHECK_MSG(mant == 1 || mant == 2 || mant == 5, "[%g, %g]: step %g", lo, hi, step);
        for (size_t k = 0; k < n && k < 64; k++) {
            CHECK(t[k] == floor(t[k]) && t[k] >= lo && t[k] <= hi);
            if (k > 0)
                CHECK(t[k] - t[k - 1] == step);
        }
    }
    CHECK_INT(mm_plot_integer_ticks(0, 0.5, t, 64), 1); /* just 0: never 0.5 */
    CHECK_INT(mm_plot_integer_ticks(0, 3, t, 64), 4);
    CHECK_INT(mm_plot_integer_ticks(3, 1, t, 64), 0);
    CHECK_INT(mm_plot_integer_ticks(0, NAN, t, 64), 0);
}

typedef struct session_log {
    int frames, help, picks, ticks;
    size_t picked;
    double time, lod;
    double xyz[6], r[2];
    int layer;
} session_log;

static int on_key(void *user, mm_scene *s, const char *key)
{
    session_log *log = user;
    if (strcmp(key, "Right") == 0) {
        log->frames++;
        log->xyz[0] += 0.5;
        mm_scene_update_spheres(s, log->layer, 2, log->xyz, NULL, NULL);
    }
    return 0;
}

static int on_pick(void *user, mm_scene *s, int layer, size_t index)
{
    session_log *log = user;
    (void)s;
    (void)layer;
    log->picks++;
    log->picked = index;
    return 0;
}

static int on_time(void *user, mm_scene *s, double t)
{
    (void)s;
    ((session_log *)user)->time = t;
    return 0;
}

static int on_lod(void *user, mm_scene *s, double v)
{
    (void)s;
    ((session_log *)user)->lod = v;
    return 0;
}

static int on_tick(void *user, mm_scene *s)
{
    (void)s;
    /* a safety net: close after 15 s if the script never reaches "q" */
    return ++((session_log *)user)->ticks > 150;
}

static void on_help(void *user, const char *text)
{
    session_log *log = user;
    if (strstr(text, "rotate") && strstr(text, "step"))
        log->help++;
}

static void test_interact(void)
{
    mm_scene_opts o;
    mm_scene *s = NULL;
    mm_err err;
    mm_scene_opts_default(&o);
    o.offscreen = 0;
    o.parallel = 1;
    CHECK_INT(mm_scene_create(&o, &s, &err), MM_OK);
    session_log log = {0, 0, 0, 0, 0, -1.0, -1.0, {-4, 0, 0, 4, 0, 0}, {3, 3}, 0};
    CHECK_INT(mm_scene_add_spheres(s, 2, log.xyz, log.r, NULL, &log.layer, &err),
              MM_OK);
    CHECK_INT(mm_scene_frame(s, MM_VIEW_Z, NULL, &err), MM_OK);
    mm_camera cam;
    mm_scene_get_camera(s, &cam, &err);
    int right_x = (int)(W / 2.0 + 4.0 / cam.parallel_scale * (H / 2.0));
    char script[128];
    snprintf(script, sizeof script, "Right h pick:%d,%d Right time:0.25 lod:3 q",
             right_x, H / 2);
    mm_interact cb;
    mm_interact_default(&cb);
    cb.user = &log;
    cb.on_key = on_key;
    cb.on_pick = on_pick;
    cb.on_time = on_time;
    cb.on_lod = on_lod;
    cb.lod_max = 5;
    cb.on_tick = on_tick;
    cb.tick_ms = 100;
    cb.on_help = on_help;
    cb.help = "  Right          step one frame\n";
    cb.script = script;
    CHECK_INT(mm_scene_interact(s, &cb, &err), MM_OK);
    CHECK_INT(log.frames, 2);
    CHECK_INT(log.help, 1);
    CHECK_INT(log.picks, 1);
    CHECK_INT(log.picked, 1);
    CHECK_NEAR(log.time, 0.25, 1e-9);
    CHECK_NEAR(log.lod, 3.0, 1e-9);
    CHECK_MSG(log.ticks <= 150, "window closed by the safety timer");
    mm_scene_free(s);
    mm_scene *off = new_scene(0);
    CHECK_INT(mm_scene_interact(off, &cb, &err), MM_EINVAL);
    mm_scene_free(off);
}

static int process_alive(pid_t pid) { return kill(pid, 0) == 0 || errno != ESRCH; }

static void test_xvfb(void)
{
    mm_xvfb x;
    mm_xvfb_opts o;
    mm_err err;
    char before[256], lock[64];
    const char *d = getenv("DISPLAY");
    snprintf(before, sizeof before, "%s", d ? d : "");
    mm_xvfb_opts_default(&o);
    o.force = 1;
    o.width = 320;
    o.height = 240;
    CHECK_INT(mm_xvfb_start(&x, &o, &err), MM_OK);
    CHECK(x.pid > 0);
    CHECK(x.display >= 0);
    char want[32];
    snprintf(want, sizeof want, ":%d", x.display);
    CHECK_STR(getenv("DISPLAY") ? getenv("DISPLAY") : "", want);
    /* -displayfd servers make no lock file; the display's socket is theirs */
    snprintf(lock, sizeof lock, "/tmp/.X11-unix/X%d", x.display);
    struct stat sb;
    CHECK(stat(lock, &sb) == 0);
    CHECK(process_alive(x.pid));
    pid_t pid = x.pid;
    /* the private server renders */
    mm_scene *s = new_scene(1);
    double c[3] = {0, 0, 0}, r = 1;
    mm_scene_add_spheres(s, 1, c, &r, NULL, NULL, &err);
    unsigned char *px = render(s);
    free(px);
    mm_scene_free(s);
    CHECK_INT(mm_xvfb_stop(&x, &err), MM_OK);
    CHECK(!process_alive(pid));
    CHECK(stat(lock, &sb) != 0);
    d = getenv("DISPLAY");
    CHECK_STR(d ? d : "", before);
    CHECK_INT(mm_xvfb_stop(&x, &err), MM_OK);
    /* no Xvfb on PATH: the message says what to install */
    char *path = strdup(getenv("PATH") ? getenv("PATH") : "");
    setenv("PATH", "/nonexistent", 1);
    CHECK_INT(mm_xvfb_start(&x, &o, &err), MM_EUNSUP);
    CHECK_STR(err.msg, "Xvfb not found: install it with `apt-get install xvfb`");
    setenv("PATH", path, 1);
    free(path);
}

/* CIE 1976 colour difference of two sRGB colours (D65 white). */
static double srgb_linear(double u)
{
    return u > 0.04045 ? pow((u + 0.055) / 1.055, 2.4) : u / 12.92;
}

static double lab_f(double t)
{
    return t > 0.008856 ? cbrt(t) : 7.787 * t + 16.0 / 116.0;
}

static void to_lab(const unsigned char c[3], double lab[3])
{
    double r = srgb_linear(c[0] / 255.0), g = srgb_linear(c[1] / 255.0),
           b = srgb_linear(c[2] / 255.0);
    double X = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
    double Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    double Z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
    lab[0] = 116.0 * lab_f(Y) - 16.0;
    lab[1] = 500.0 * (lab_f(X) - lab_f(Y));
    lab[2] = 200.0 * (lab_f(Y) - lab_f(Z));
}

static double delta_e(const unsigned char a[3], const unsigned char b[3])
{
    double la[3], lb[3];
    to_lab(a, la);
    to_lab(b, lb);
    return sqrt((la[0] - lb[0]) * (la[0] - lb[0]) + (la[1] - lb[1]) * (la[1] - lb[1]) +
                (la[2] - lb[2]) * (la[2] - lb[2]));
}

static void test_palette(void)
{
    unsigned char a[3], b[3];
    CHECK_INT(mm_palette_element("FE", a), 1);
    CHECK_INT(mm_palette_element(" fe", b), 1);
    CHECK(memcmp(a, b, 3) == 0);
    CHECK_INT(mm_palette_element_z(26, b), 1);
    CHECK(memcmp(a, b, 3) == 0);
    CHECK_INT(mm_palette_element("Xx", a), 0);
    CHECK_INT(mm_palette_element_z(0, b), 0);
    CHECK(memcmp(a, b, 3) == 0);
    /* oxygen red, nitrogen blue, carbon grey: the convention chemists read */
    mm_palette_element("O", a);
    CHECK(a[0] > 200 && a[1] < 50 && a[2] < 50);
    mm_palette_element("N", a);
    CHECK(a[2] > 200 && a[0] < 100);
    mm_palette_element("C", a);
    CHECK(a[0] == a[1] && a[1] == a[2]);
    int close_pairs = 0;
    double worst = 1e9;
    for (size_t i = 0; i < 400; i++) {
        mm_palette_category(i, a);
        mm_palette_category(i + 1, b);
        double e = delta_e(a, b);
        worst = e < worst ? e : worst;
        close_pairs += e < 15.0;
    }
    CHECK_MSG(close_pairs == 0, "closest neighbours: delta E %.1f", worst);
    double prev = -1;
    int monotone = 1;
    for (int l = 0; l < 7; l++) {
        mm_palette_level(l, 7, a);
        double lum = 0.2126 * a[0] + 0.7152 * a[1] + 0.0722 * a[2];
        monotone &= lum > prev;
        prev = lum;
    }
    CHECK(monotone);
    mm_palette_chain('A', a);
    mm_palette_chain('B', b);
    CHECK(memcmp(a, b, 3) != 0);
}

/* Mesa's software GL driver is loaded and unloaded with every X connection
 * that creates a context, and each load leaves a few small blocks behind in
 * code that is gone by exit, which LeakSanitizer (make test SAN=1) reports
 * but can neither name nor suppress.  Keeping the driver loaded, as any
 * long-running viewer does, leaves nothing to report; if it is elsewhere,
 * nothing is pinned and nothing else changes. */
static void pin_gl_driver(void)
{
    static const char *const paths[] = {
        "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so",
        "/usr/lib/aarch64-linux-gnu/dri/swrast_dri.so",
        "/usr/lib/dri/swrast_dri.so",
    };
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++)
        if (dlopen(paths[i], RTLD_NOW | RTLD_NODELETE))
            return;
}

int main(void)
{
    mm_xvfb x;
    mm_err err;
    pin_gl_driver();
    RUN(test_palette);
    if (mm_xvfb_start(&x, NULL, &err) != MM_OK) {
        fprintf(stderr, "test_viz: %s\n", err.msg);
        check_failed_++;
        return check_report();
    }
    RUN(test_one_sphere);
    RUN(test_lights_background);
    RUN(test_two_spheres);
    RUN(test_depth);
    RUN(test_update_positions);
    RUN(test_rerender_identical);
    RUN(test_ring_skeleton);
    RUN(test_best_view);
    RUN(test_bonds_voids_errors);
    RUN(test_void_opacity);
    RUN(test_chart);
    RUN(test_integer_ticks);
    RUN(test_interact);
    RUN(test_xvfb);
    mm_xvfb_stop(&x, NULL);
    return check_report();
}
