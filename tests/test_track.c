/* Void tracking on synthetic cases with known events: a box of spheres with
 * two cavities whose separating wall shrinks (merge) and comes back (split),
 * whose face opens a hole to the outside (opens) and closes it (closes); and
 * rigid motions, under which every void stays on one track. */
#include "check.h"
#include "core/build.h"
#include "core/track.h"

/* A 7×3×3 lattice (spacing 1 Å, radius 0.75 Å) with the interior line
 * y = z = 1 empty except the wall at x = 3: two cavities. */
static mm_spheres *box(double wall_r, double face_r)
{
    mm_spheres *s;
    mm_err err;
    size_t n = 0;
    mm_spheres_create(7 * 3 * 3, &s, &err);
    for (int x = 0; x < 7; x++)
        for (int y = 0; y < 3; y++)
            for (int z = 0; z < 3; z++) {
                int interior = y == 1 && z == 1 && x > 0 && x < 6;
                if (interior && x != 3)
                    continue;
                double r = 0.75;
                if (interior)
                    r = wall_r;
                if (x == 1 && y == 0 && z == 1)
                    r = face_r;
                s->xyz[3 * n] = x;
                s->xyz[3 * n + 1] = y;
                s->xyz[3 * n + 2] = z;
                s->r[n] = r;
                n++;
            }
    s->n = n;
    return s;
}

static int has_event(const mm_tracks *t, size_t frame, int type)
{
    for (size_t i = 0; i < t->n; i++)
        for (size_t e = 0; e < t->tracks[i].n_events; e++)
            if (t->tracks[i].events[e].frame == frame && t->tracks[i].events[e].type == type)
                return 1;
    return 0;
}

static void rigid(mm_spheres *s, double deg, double shift)
{
    double c = cos(deg * M_PI / 180), sn = sin(deg * M_PI / 180);
    for (size_t i = 0; i < s->n; i++) {
        double x = s->xyz[3 * i], z = s->xyz[3 * i + 2];
        s->xyz[3 * i] = c * x + sn * z + shift;
        s->xyz[3 * i + 2] = -sn * x + c * z - 0.5 * shift;
        s->xyz[3 * i + 1] += 0.3 * shift;
    }
}

static void test_events(void)
{
    const double walls[5] = {0.75, 0.05, 0.75, 0.75, 0.75};
    const double faces[5] = {0.75, 0.75, 0.75, 0.05, 0.75};
    mm_frame_topo *f[5];
    mm_tracks *t;
    mm_err err;
    mm_track_opts o;
    mm_track_opts_default(&o);
    for (int k = 0; k < 5; k++) {
        mm_spheres *s = box(walls[k], faces[k]);
        CHECK(mm_track_analyze(s, NULL, &f[k], &err) == MM_OK);
        mm_spheres_free(s);
    }
    CHECK_INT(f[0]->n_voids, 2);
    CHECK_INT(f[1]->n_voids, 1);
    CHECK_INT(f[2]->n_voids, 2);
    CHECK_INT(f[3]->n_voids, 1);
    CHECK_INT(f[4]->n_voids, 2);
    CHECK(mm_track_link(f, 5, &o, &t, &err) == MM_OK);
    CHECK(has_event(t, 1, MM_EVENT_MERGES));
    CHECK(has_event(t, 1, MM_EVENT_ABSORBS));
    CHECK(has_event(t, 2, MM_EVENT_SPLITS));
    CHECK(has_event(t, 3, MM_EVENT_OPENS));
    CHECK(has_event(t, 4, MM_EVENT_CLOSES));
    CHECK(!has_event(t, 3, MM_EVENT_VANISHES));
    /* The void that opened and closed is one track present in 4 frames. */
    size_t reopened = 0;
    for (size_t i = 0; i < t->n; i++)
        if (t->tracks[i].n_events >= 2 && t->tracks[i].events[t->tracks[i].n_events - 1].type == MM_EVENT_CLOSES)
            reopened = t->tracks[i].n_present;
    CHECK_INT(reopened, 4);
    mm_tracks_free(t);
    for (int k = 0; k < 5; k++)
        mm_frame_topo_free(f[k]);
}

static void test_rigid(void)
{
    enum { F = 6 };
    mm_frame_topo *f[F];
    mm_tracks *t;
    mm_err err;
    mm_track_opts o;
    mm_track_opts_default(&o);
    for (int k = 0; k < F; k++) {
        mm_spheres *s = box(0.75, 0.75);
        rigid(s, 17.0 * k, 1.5 * k);
        CHECK(mm_track_analyze(s, NULL, &f[k], &err) == MM_OK);
        mm_spheres_free(s);
    }
    CHECK(mm_track_link(f, F, &o, &t, &err) == MM_OK);
    CHECK_INT(t->n, 2);
    for (size_t i = 0; i < t->n; i++) {
        CHECK_INT(t->tracks[i].n_present, F);
        CHECK_INT(t->tracks[i].n_events, 1);
    }
    /* The volume integration follows the cells, so it may move within its 1%. */
    CHECK_NEAR(f[0]->voids[0].volume, f[F - 1]->voids[0].volume, 0.01 * f[0]->voids[0].volume);
    mm_tracks_free(t);
    for (int k = 0; k < F; k++)
        mm_frame_topo_free(f[k]);
}

/* A C60 cage whose atoms swell until they fill the cavity, then shrink
 * back: the void vanishes (its place is inside the union) and reappears on
 * the same track. */
static void test_reappears(void)
{
    const double radii[3] = {1.7, 3.7, 1.7};
    mm_frame_topo *f[3];
    mm_tracks *t;
    mm_err err;
    mm_mol *m;
    CHECK(mm_build_c60(1.44, &m, &err) == MM_OK);
    for (int k = 0; k < 3; k++) {
        mm_spheres *s;
        mm_spheres_create(m->natoms, &s, &err);
        for (size_t i = 0; i < m->natoms; i++) {
            memcpy(s->xyz + 3 * i, m->atoms[i].xyz, 3 * sizeof(double));
            s->r[i] = radii[k];
        }
        CHECK(mm_track_analyze(s, NULL, &f[k], &err) == MM_OK);
        mm_spheres_free(s);
    }
    CHECK_INT(f[0]->n_voids, 1);
    CHECK_INT(f[1]->n_voids, 0);
    CHECK_INT(f[2]->n_voids, 1);
    CHECK(mm_track_link(f, 3, NULL, &t, &err) == MM_OK);
    CHECK_INT(t->n, 1);
    CHECK(has_event(t, 1, MM_EVENT_VANISHES));
    CHECK(has_event(t, 2, MM_EVENT_REAPPEARS));
    CHECK_INT(t->tracks[0].n_present, 2);
    mm_tracks_free(t);
    for (int k = 0; k < 3; k++)
        mm_frame_topo_free(f[k]);
    mm_mol_free(m);
}

/* The linker fed one frame at a time, each frame freed once the next is
 * linked (under AddressSanitizer a read of an old frame fails), gives the
 * tracks and events of mm_track_link on all frames kept. */
static void test_streamed(void)
{
    const double walls[5] = {0.75, 0.05, 0.75, 0.75, 0.75};
    const double faces[5] = {0.75, 0.75, 0.75, 0.05, 0.75};
    mm_frame_topo *f[5], *prev = NULL;
    mm_tracks *all, *one;
    mm_track_linker *L;
    mm_err err;
    for (int k = 0; k < 5; k++) {
        mm_spheres *s = box(walls[k], faces[k]);
        CHECK(mm_track_analyze(s, NULL, &f[k], &err) == MM_OK);
        mm_spheres_free(s);
    }
    CHECK(mm_track_link(f, 5, NULL, &all, &err) == MM_OK);
    for (int k = 0; k < 5; k++)
        mm_frame_topo_free(f[k]);
    CHECK(mm_track_linker_create(NULL, &L, &err) == MM_OK);
    for (int k = 0; k < 5; k++) {
        mm_frame_topo *cur;
        mm_spheres *s = box(walls[k], faces[k]);
        CHECK(mm_track_analyze(s, NULL, &cur, &err) == MM_OK);
        mm_spheres_free(s);
        CHECK(mm_track_linker_add(L, cur, &err) == MM_OK);
        mm_frame_topo_free(prev);
        prev = cur;
    }
    CHECK(mm_track_linker_finish(L, &one, &err) == MM_OK);
    mm_frame_topo_free(prev);
    mm_track_linker_free(L);
    CHECK_INT(one->n, all->n);
    for (size_t i = 0; i < one->n && i < all->n; i++) {
        CHECK_INT(one->tracks[i].n_events, all->tracks[i].n_events);
        CHECK_INT(one->tracks[i].n_present, all->tracks[i].n_present);
        for (size_t e = 0; e < one->tracks[i].n_events && e < all->tracks[i].n_events; e++) {
            CHECK_INT(one->tracks[i].events[e].type, all->tracks[i].events[e].type);
            CHECK_INT(one->tracks[i].events[e].frame, all->tracks[i].events[e].frame);
        }
    }
    mm_tracks_free(one);
    mm_tracks_free(all);
}

int main(void)
{
    RUN(test_events);
    RUN(test_rigid);
    RUN(test_reappears);
    RUN(test_streamed);
    return check_report();
}
