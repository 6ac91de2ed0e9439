#include "formats/traj.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "formats/xdr.h"

static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static double angle_deg(const double *u, const double *v, double lu, double lv)
{
    double c = dot3(u, v) / (lu * lv);
    c = c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c;
    return acos(c) * 180.0 / M_PI;
}

int mm_traj_cell_from_box(const double box[9], double cell[6])
{
    double len[3];
    memset(cell, 0, 6 * sizeof *cell);
    for (int i = 0; i < 3; i++) {
        len[i] = sqrt(dot3(box + 3 * i, box + 3 * i));
        if (!(len[i] > 0.0) || !isfinite(len[i]))
            return 0;
    }
    for (int i = 0; i < 3; i++)
        cell[i] = len[i];
    cell[3] = angle_deg(box + 3, box + 6, len[1], len[2]);
    cell[4] = angle_deg(box, box + 6, len[0], len[2]);
    cell[5] = angle_deg(box, box + 3, len[0], len[1]);
    return 1;
}

int mm_traj_box_from_cell(const double cell[6], double box[9])
{
    memset(box, 0, 9 * sizeof *box);
    for (int i = 0; i < 6; i++)
        if (!(cell[i] > 0.0) || !isfinite(cell[i]) || (i >= 3 && cell[i] >= 180.0))
            return 0;
    double r = M_PI / 180.0;
    double ca = cos(cell[3] * r), cb = cos(cell[4] * r), cg = cos(cell[5] * r);
    double sg = sin(cell[5] * r);
    /* A right angle gives cos = 6e-17 from the conversion; snap it to 0 so a
     * rectangular box stays exactly rectangular. */
    ca = fabs(ca) < 1e-12 ? 0.0 : ca;
    cb = fabs(cb) < 1e-12 ? 0.0 : cb;
    cg = fabs(cg) < 1e-12 ? 0.0 : cg;
    box[0] = cell[0];
    box[3] = cell[1] * cg;
    box[4] = cell[1] * sg;
    box[6] = cell[2] * cb;
    box[7] = cell[2] * (ca - cb * cg) / sg;
    double zz = 1.0 - cb * cb - ((ca - cb * cg) / sg) * ((ca - cb * cg) / sg);
    box[8] = cell[2] * sqrt(zz > 0.0 ? zz : 0.0);
    return 1;
}

int mm_xdr_open(const char *path, FILE **f, off_t *size, mm_err *err)
{
    struct stat st;
    FILE *g = fopen(path, "rb");
    if (!g)
        return mm_err_set(err, MM_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (fstat(fileno(g), &st) != 0 || S_ISDIR(st.st_mode)) {
        fclose(g);
        return mm_err_set(err, MM_EIO, "%s: is a directory or cannot be read, not a trajectory",
                          path);
    }
    *f = g;
    *size = st.st_size;
    return MM_OK;
}
