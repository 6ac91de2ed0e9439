/* formats/write: the extension table (longest match, any case, the mask,
 * stdout and devices), the gzip stream (zlib reads back exactly the plain
 * file's bytes), the streaming DCD (its header patched to the frames
 * written, its topology beside it), the PDB model limit, 80-column records,
 * and nothing left behind by a discarded writer. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <zlib.h>

#include "formats/dcd.h"
#include "formats/pdb.h"
#include "formats/write.h"
#include "tests/check.h"

static char tmpdir[64];

static const char *at(const char *name)
{
    static char buf[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

static int files_in_dir(void)
{
    DIR *d = opendir(tmpdir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    if (d)
        closedir(d);
    return n;
}

static void test_table(void)
{
    const mm_write_format *f = NULL;
    mm_err err;
    CHECK(mm_write_format_of("a/b.PDB.GZ", MM_WRITE_STRUCTURES, MM_WRITE_PDB, "x", &f, &err) == 0);
    CHECK(f && f->kind == MM_WRITE_PDB && f->gzip);
    CHECK(mm_write_format_of("m.cif", MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, "x", &f, &err) == 0
          && f->kind == MM_WRITE_CIF && !f->gzip);
    CHECK(mm_write_format_of("-", MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, "x", &f, &err) == 0
          && f->kind == MM_WRITE_PDB && !f->gzip);
    CHECK(mm_write_format_of(NULL, MM_WRITE_BIT(MM_WRITE_TEXT), MM_WRITE_TEXT, "x", &f, &err) == 0
          && f->kind == MM_WRITE_TEXT);
    CHECK(mm_write_format_of("m.dcd", MM_WRITE_STRUCTURES, MM_WRITE_PDB, "voids --pdb", &f, &err)
          == MM_EINVAL);
    CHECK_MSG(strstr(err.msg, "'.dcd'") && strstr(err.msg, ".pdb, .pdb.gz, .cif, .cif.gz, .mmcif, .mmcif.gz, .xyz"),
              "%s", err.msg);
    CHECK(mm_write_format_of("m.gz", MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, "x", &f, &err) == MM_EINVAL);
    CHECK(mm_write_format_of("dir.d/m", MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, "x", &f, &err)
          == MM_EINVAL);
    CHECK_MSG(strstr(err.msg, "without an extension"), "%s", err.msg);
    const char *dev = at("null");
    CHECK(mknod(dev, S_IFCHR | 0666, makedev(1, 3)) == 0);
    CHECK(mm_write_format_of(dev, MM_WRITE_BIT(MM_WRITE_CSV), MM_WRITE_CSV, "x", &f, &err) == 0
          && f->kind == MM_WRITE_CSV);
    unlink(dev);
    char top[64];
    CHECK(mm_write_topology_path("run.1/out.dcd", top, sizeof top, &err) == 0);
    CHECK_STR(top, "run.1/out.pdb");
    CHECK(mm_write_topology_path("run.1/out", top, sizeof top, &err) == 0);
    CHECK_STR(top, "run.1/out.pdb");
}

/* Two chains (A polymer with a HETATM residue inside, B polymer) and a ligand. */
static void make_atoms(mm_atom *a, size_t n)
{
    memset(a, 0, n * sizeof *a);
    for (size_t i = 0; i < n; i++) {
        snprintf(a[i].name, sizeof a[i].name, "CA");
        snprintf(a[i].element, sizeof a[i].element, "C");
        snprintf(a[i].resname, sizeof a[i].resname, i == 1 ? "SEP" : "ALA");
        snprintf(a[i].chain, sizeof a[i].chain, i < 3 || i == 5 ? "A" : "B");
        a[i].icode = ' ';
        a[i].altloc = ' ';
        a[i].resseq = (int)i + 1;
        a[i].hetatm = i == 1 || i == 5;
        a[i].occupancy = 1;
        a[i].xyz[0] = 1.5 * (double)i;
    }
}

static char *slurp_gz(const char *path, size_t *n)
{
    gzFile g = gzopen(path, "rb");
    char *buf = malloc(1 << 20);
    int k = g && buf ? gzread(g, buf, 1 << 20) : -1;
    if (g)
        gzclose(g);
    *n = k > 0 ? (size_t)k : 0;
    return buf;
}

static int write_frames(const char *path, const mm_write_format *f, const mm_atom *a, size_t n,
                        size_t hint, size_t frames, mm_err *err)
{
    mm_write_traj *w = NULL;
    mm_write_traj_opts o = {hint, 1, NULL};
    double xyz[3 * 8];
    int rc = mm_write_traj_open(path, f, a, n, &o, NULL, &w, err);
    for (size_t k = 0; !rc && k < frames; k++) {
        for (size_t i = 0; i < 3 * n; i++)
            xyz[i] = (double)k + 0.25 * (double)i;
        rc = mm_write_traj_frame(w, xyz, NULL, err);
    }
    if (rc) {
        mm_write_traj_discard(w);
        return rc;
    }
    return mm_write_traj_close(w, err);
}

static void test_pdb_and_gzip(void)
{
    mm_atom a[6];
    make_atoms(a, 6);
    mm_err err;
    const mm_write_format *fp, *fz;
    CHECK(mm_write_format_of("t.pdb", MM_WRITE_STRUCTURES, MM_WRITE_PDB, "x", &fp, &err) == 0);
    CHECK(mm_write_format_of("t.pdb.gz", MM_WRITE_STRUCTURES, MM_WRITE_PDB, "x", &fz, &err) == 0);
    CHECK(write_frames(at("t.pdb"), fp, a, 6, 3, 3, &err) == MM_OK);
    CHECK(write_frames(at("t.pdb.gz"), fz, a, 6, 3, 3, &err) == MM_OK);
    size_t np, nz;
    char *plain = slurp_gz(at("t.pdb"), &np), *unz = slurp_gz(at("t.pdb.gz"), &nz);
    CHECK(np > 0 && np == nz && !memcmp(plain, unz, np));
    FILE *raw = fopen(at("t.pdb.gz"), "rb");
    CHECK(raw && fgetc(raw) == 0x1f && fgetc(raw) == 0x8b);
    if (raw)
        fclose(raw);
    /* every record 80 columns; TER after atom 3 (A's last ATOM, the SEP at
     * 2 stays inside) and after atom 5 (B), none after the ligand */
    int lines = 0, short_lines = 0, ter = 0, ter_after[2] = {0, 0};
    char prev[96] = "";
    for (char *s = plain, *e; s < plain + np; s = e + 1, lines++) {
        e = memchr(s, '\n', (size_t)(plain + np - s));
        if (!e)
            break;
        short_lines += e - s != 80;
        if (!strncmp(s, "TER", 3) && ter < 2)
            ter_after[ter++] = atoi(prev + 22);
        else if (!strncmp(s, "TER", 3))
            ter++;
        memcpy(prev, s, 80);
    }
    CHECK_INT(short_lines, 0);
    CHECK_INT(ter, 6);  /* two per model */
    CHECK_INT(ter_after[0], 3);
    CHECK_INT(ter_after[1], 5);
    free(plain);
    free(unz);
    CHECK(write_frames(at("big.pdb"), fp, a, 1, MM_PDB_MAX_MODELS + 1, 0, &err) == MM_EINVAL);
    CHECK_MSG(strstr(err.msg, ".dcd") && strstr(err.msg, ".cif"), "%s", err.msg);
    CHECK(access(at("big.pdb"), F_OK) != 0);
    CHECK(write_frames(at("big.pdb"), fp, a, 1, 0, MM_PDB_MAX_MODELS + 1, &err) == MM_EINVAL);
    CHECK(access(at("big.pdb"), F_OK) != 0);
    CHECK(write_frames(at("max.pdb"), fp, a, 1, 0, MM_PDB_MAX_MODELS, &err) == MM_OK);
}

static void test_dcd(void)
{
    mm_atom a[6];
    make_atoms(a, 6);
    mm_err err;
    const mm_write_format *f;
    CHECK(mm_write_format_of("t.dcd", MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, "x", &f, &err) == 0);
    /* the caller said 5 frames and wrote 3: the header is patched */
    CHECK(write_frames(at("t.dcd"), f, a, 6, 5, 3, &err) == MM_OK);
    mm_dcd *d = NULL;
    CHECK(mm_dcd_open(at("t.dcd"), &d, &err) == MM_OK);
    if (d) {
        CHECK_INT(mm_dcd_nframes(d), 3);
        CHECK_INT(mm_dcd_header_frames(d), 3);
        CHECK(mm_dcd_warning(d) == NULL);
        double xyz[18];
        CHECK(mm_dcd_read_frame(d, 2, xyz, NULL, &err) == MM_OK);
        CHECK_NEAR(xyz[17], 2 + 0.25 * 17, 1e-6);
        mm_dcd_close(d);
    }
    CHECK(access(at("t.pdb"), F_OK) == 0);
    /* no stdout for a DCD, and a discarded writer leaves nothing */
    CHECK(write_frames("-", f, a, 6, 1, 1, &err) == MM_EINVAL);
    unlink(at("t.dcd"));
    unlink(at("t.pdb"));
    int before = files_in_dir();
    mm_write_traj *w;
    mm_write_traj_opts o = {2, 0, NULL};
    CHECK(mm_write_traj_open(at("gone.dcd"), f, a, 6, &o, NULL, &w, &err) == MM_OK);
    CHECK(mm_write_traj_frame(w, NULL, NULL, &err) == MM_OK);
    mm_write_traj_discard(w);
    CHECK_INT(files_in_dir(), before);
}

static void cleanup(void)
{
    static const char *const names[] = {"t.pdb", "t.pdb.gz", "max.pdb", "t.dcd", "t.pdb"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++)
        unlink(at(names[i]));
    rmdir(tmpdir);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/mm_write_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 1;
    RUN(test_table);
    RUN(test_pdb_and_gzip);
    RUN(test_dcd);
    cleanup();
    return check_report();
}
