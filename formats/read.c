#include "formats/read.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "formats/cif.h"
#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/pdb.h"
#include "formats/psf.h"
#include "formats/xyz.h"

typedef int (*reader_fn)(mm_lines *r, mm_mol **out, mm_err *err);

static int read_gro(mm_lines *r, mm_mol **out, mm_err *err)
{
    return mm_gro_read_lines(r, out, NULL, err);
}

/* What molmorph knows of a format.  kind: a structure we read (S), a
 * topology without coordinates (T), a trajectory that formats/source.c reads
 * with a topology (J), or a format we do not read (N, with the advice that
 * says how to convert it).  exts: the file name endings, space-separated
 * (each also with .gz for text formats).  A reader for a new format goes
 * into this one table: set its read function and kind. */
typedef struct format_info {
    const char *name;
    const char *title;
    char kind;
    const char *exts;
    reader_fn read;
    const char *advice;
} format_info;

static const format_info formats[] = {
    {"pdb", "PDB", 'S', ".pdb .ent .pdb1 .pdbqt", mm_pdb_read_lines, NULL},
    {"xyzr", "xyzr spheres", 'S', ".xyzr", mm_xyzr_read_lines, NULL},
    {"xyz", "XYZ", 'S', ".xyz", mm_xyz_read_lines, NULL},
    {"gro", "GROMACS GRO", 'S', ".gro", read_gro, NULL},
    {"psf", "PSF topology (CHARMM/NAMD/X-PLOR)", 'T', ".psf", mm_psf_read_lines,
     "it holds no coordinates: give it as the topology of a trajectory, e.g. "
     "'molmorph track traj.dcd --top FILE.psf'"},
    {"cif", "mmCIF/PDBx", 'S', ".cif .mmcif", NULL, NULL},
    {"bcif", "BinaryCIF", 'N', ".bcif", NULL,
     "download the entry's text mmCIF (.cif) instead, which molmorph reads"},
    {"dcd", "DCD trajectory (CHARMM/NAMD)", 'J', ".dcd", NULL,
     "it holds only coordinates: give its atoms with --top (PDB, mmCIF, GRO or PSF), e.g. "
     "'molmorph track traj.dcd --top top.pdb'"},
    {"xtc", "GROMACS XTC trajectory", 'J', ".xtc", NULL,
     "it holds only coordinates: give its atoms with --top (PDB, mmCIF, GRO or PSF), e.g. "
     "'molmorph track traj.xtc --top conf.gro'"},
    {"trr", "GROMACS TRR trajectory", 'J', ".trr", NULL,
     "it holds only coordinates: give its atoms with --top (PDB, mmCIF, GRO or PSF), e.g. "
     "'molmorph track traj.trr --top conf.gro'"},
    {"tpr", "GROMACS run input (TPR)", 'N', ".tpr", NULL,
     "write its coordinates with 'gmx editconf -f topol.tpr -o conf.pdb' (or conf.gro)"},
    {"top", "GROMACS topology (.top/.itp)", 'N', ".top .itp", NULL,
     "it holds no coordinates: use the .gro or a PDB of the system ('gmx editconf -f topol.tpr "
     "-o conf.pdb')"},
    {"prmtop", "AMBER topology (PRMTOP/parm7)", 'N', ".prmtop .parm7 .top7", NULL,
     "it holds no coordinates: write a PDB with 'cpptraj -p sys.prmtop -y sys.inpcrd -x sys.pdb' "
     "(or 'ambpdb -p sys.prmtop -c sys.inpcrd > sys.pdb')"},
    {"inpcrd", "AMBER coordinates (inpcrd/rst7)", 'N', ".inpcrd .rst7 .restrt .ncrst", NULL,
     "write a PDB with 'cpptraj -p sys.prmtop -y sys.inpcrd -x sys.pdb'"},
    {"netcdf", "AMBER NetCDF trajectory", 'N', ".nc .ncdf .netcdf", NULL,
     "convert it to DCD with 'cpptraj -p sys.prmtop -y traj.nc -x traj.dcd' or MDAnalysis, "
     "then give the DCD with --top"},
    {"hdf5", "HDF5 trajectory (H5MD/MDTraj)", 'N', ".h5 .h5md .hdf5", NULL,
     "convert it to DCD with 'mdconvert traj.h5 -o traj.dcd' or MDAnalysis, then give the DCD "
     "with --top"},
    {"dtr", "Desmond trajectory (DTR)", 'N', ".dtr .stk", NULL,
     "convert it to DCD with VMD's catdcd or MDAnalysis/mdtraj, with a PDB of the system as --top"},
    {"mae", "Maestro structure", 'N', ".mae .maegz .cms", NULL,
     "export a PDB from Maestro, or 'structconvert FILE.mae FILE.pdb' (Schrödinger)"},
    {"mol2", "Tripos MOL2", 'N', ".mol2", NULL, "convert it with 'obabel FILE.mol2 -O FILE.pdb'"},
    {"sdf", "MDL SDF/MOL", 'N', ".sdf .sd .mol", NULL,
     "convert it with 'obabel FILE.sdf -O FILE.pdb' (one model per molecule)"},
    {"crd", "CHARMM coordinates (CRD/COR)", 'N', ".crd .cor", NULL,
     "convert it with 'obabel FILE.crd -O FILE.pdb', or with MDAnalysis"},
    {"lammps", "LAMMPS dump/data", 'N', ".lammpstrj .lammpsdump", NULL,
     "convert it to DCD or PDB with MDAnalysis or OVITO"},
    {"trj", "AMBER ASCII trajectory (mdcrd)", 'N', ".mdcrd .trj", NULL,
     "convert it to DCD with 'cpptraj -p sys.prmtop -y traj.mdcrd -x traj.dcd'"},
};

/* Binary formats by their first bytes (what the extension says loses
 * against these). */
static const struct {
    size_t offset, len;
    const char *bytes;
    const char *format;
} magics[] = {
    {0, 8, "\x54\0\0\0CORD", "dcd"},
    {0, 8, "\0\0\0\x54" "CORD", "dcd"},
    {0, 4, "\0\0\x07\xcb", "xtc"},
    {0, 4, "\0\0\x07\xc9", "trr"},
    {8, 8, "VERSION ", "tpr"},
    {0, 4, "CDF\x01", "netcdf"},
    {0, 4, "CDF\x02", "netcdf"},
    {0, 4, "CDF\x05", "netcdf"},
    {0, 8, "\x89HDF\r\n\x1a\n", "hdf5"},
};

/* Text formats by the start of their first non-blank line. */
static const struct {
    const char *start;
    const char *format;
} openings[] = {
    {"PSF", "psf"}, {"data_", "cif"}, {"@<TRIPOS>", "mol2"}, {"%VERSION", "prmtop"},
    {"%FLAG", "prmtop"}, {"ITEM: TIMESTEP", "lammps"}, {"s_m_m2io_version", "mae"},
};

static const format_info *by_name(const char *name)
{
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++)
        if (!strcmp(formats[i].name, name))
            return &formats[i];
    return NULL;
}

static int ends_with(const char *s, size_t n, const char *suffix, size_t k)
{
    return n >= k && strncasecmp(s + n - k, suffix, k) == 0;
}

/* The table entry whose extension ends path (before a .gz), or NULL. */
static const format_info *by_extension(const char *path)
{
    size_t n = strlen(path);
    if (ends_with(path, n, ".gz", 3))
        n -= 3;
    while (n && path[n - 1] == '/')
        n--;
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++) {
        const char *e = formats[i].exts;
        while (*e) {
            size_t k = strcspn(e, " ");
            if (ends_with(path, n, e, k))
                return &formats[i];
            e += k + (e[k] == ' ');
        }
    }
    return NULL;
}

const char *mm_read_format_from_name(const char *path)
{
    if (strcmp(path, "-") == 0)
        return "pdb";
    const format_info *f = by_extension(path);
    return f ? f->name : NULL;
}

static const format_info *by_magic(const char *data, size_t len)
{
    for (size_t i = 0; i < sizeof magics / sizeof magics[0]; i++)
        if (len >= magics[i].offset + magics[i].len
            && !memcmp(data + magics[i].offset, magics[i].bytes, magics[i].len))
            return by_name(magics[i].format);
    return NULL;
}

/* Counts the numbers on a line (stopping at the first non-number). */
static int count_numbers(const char *s)
{
    int k = 0;
    for (;;) {
        char *end;
        while (*s == ' ' || *s == '\t')
            s++;
        if (!*s)
            return k;
        strtod(s, &end);
        if (end == s || (*end && *end != ' ' && *end != '\t'))
            return k;
        k++;
        s = end;
    }
}

/* The first non-blank line of data into line (NUL-terminated, at most n-1
 * bytes, without its line ending); 0 when there is none. */
static int first_line(const char *data, size_t len, char *line, size_t n)
{
    size_t i = 0;
    while (i < len) {
        size_t j = i;
        while (j < len && data[j] != '\n')
            j++;
        size_t k = j - i < n - 1 ? j - i : n - 1;
        memcpy(line, data + i, k);
        line[k] = '\0';
        if (k && line[k - 1] == '\r')
            line[k - 1] = '\0';
        if (line[strspn(line, " \t")])
            return 1;
        i = j + 1;
    }
    return 0;
}

static int contains(const char *data, size_t len, const char *s)
{
    size_t k = strlen(s);
    for (size_t i = 0; i + k <= len; i++)
        if (data[i] == s[0] && !memcmp(data + i, s, k))
            return 1;
    return 0;
}

/* Guesses a text format from the input's first block, which the reader
 * lends without consuming: the input is read only once, so a pipe or FIFO
 * loses nothing. */
static const format_info *sniff_text(const char *data, size_t len)
{
    char line[1024];
    if (!first_line(data, len, line, sizeof line))
        return by_name("pdb");
    if (mm_cif_sniff(data, len))
        return by_name("cif");
    const char *p = line + strspn(line, " \t");
    for (size_t i = 0; i < sizeof openings / sizeof openings[0]; i++)
        if (!strncmp(p, openings[i].start, strlen(openings[i].start)))
            return by_name(openings[i].format);
    if (contains(data, len, "\nM  END") || contains(data, len, " V2000")
        || contains(data, len, " V3000"))
        return by_name("sdf");
    if (mm_gro_sniff(data, len))
        return by_name("gro");
    int k = count_numbers(p);
    if (k == 1 && strchr(p, '.') == NULL)
        return by_name("xyz");
    return by_name(k == 4 ? "xyzr" : "pdb");
}

/* The format of an opened input: --format, else its magic bytes, else its
 * name, else its text.  NULL only for an unknown --format. */
static const format_info *choose(mm_lines *r, const char *path, const char *format, mm_err *err,
                                 int *rc)
{
    const char *data;
    size_t len;
    *rc = MM_OK;
    if (format)
        return by_name(format);
    if ((*rc = mm_lines_peek(r, &data, &len, err)))
        return NULL;
    const format_info *f = by_magic(data, len);
    if (!f && !strcmp(path, "-"))
        return by_name(mm_cif_sniff(data, len) ? "cif" : "pdb");
    if (!f)
        f = by_extension(path);
    return f ? f : sniff_text(data, len);
}

/* The message for an input that is not a structure we read. */
static int refuse(const char *path, const format_info *f, mm_err *err)
{
    if (f->kind == 'N')
        return mm_err_set(err, MM_EUNSUP, "%s: %s is a format molmorph does not read; %s", path,
                          f->title, f->advice);
    return mm_err_set(err, MM_EUNSUP, "%s: a %s: %s", path, f->title, f->advice);
}

/* "+label" (any format; label ids when it is mmCIF) and "cif+label" set
 * the mmCIF option; the rest of the string names the format. */
static const char *split_format(const char *format, mm_cif_options *opt)
{
    static const char suffix[] = "+label";
    size_t n = format ? strlen(format) : 0, k = sizeof suffix - 1;
    opt->label_ids = 0;
    if (n < k || strcmp(format + n - k, suffix))
        return format;
    opt->label_ids = 1;
    return n == k ? NULL : strncmp(format, "cif", 3) == 0 && n == k + 3 ? "cif" : format;
}

/* Reads path with the readers of the kinds in `kinds`. */
static int read_kinds(const char *path, const char *format, const char *kinds, mm_mol **out,
                      mm_err *err)
{
    mm_cif_options copt;
    format = split_format(format, &copt);
    int rc;
    mm_lines *r;
    const format_info *f = format ? NULL : by_extension(path);
    struct stat st;
    /* A Desmond trajectory is a folder, which the line reader refuses. */
    if (f && f->kind == 'N' && stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return refuse(path, f, err);
    if ((rc = mm_lines_open(path, &r, err)))
        return rc;
    f = choose(r, path, format, err, &rc);
    if (!rc && !f)
        rc = mm_err_set(err, MM_EINVAL, "%s: unknown format '%s' (pdb, cif, xyz, xyzr, gro, psf)",
                        path, format);
    else if (!rc && !strcmp(f->name, "cif"))
        rc = mm_cif_read_lines(r, &copt, out, err);
    else if (!rc && (!f->read || !strchr(kinds, f->kind)))
        rc = refuse(path, f, err);
    else if (!rc)
        rc = f->read(r, out, err);
    mm_lines_close(r);
    return rc;
}

int mm_read(const char *path, const char *format, mm_mol **out, mm_err *err)
{
    return read_kinds(path, format, "S", out, err);
}

int mm_read_topology(const char *path, const char *format, mm_mol **out, mm_err *err)
{
    return read_kinds(path, format, "ST", out, err);
}

int mm_read_detect(const char *path, const char *format, const char **name, mm_err *err)
{
    int rc;
    mm_lines *r;
    mm_cif_options copt;
    format = split_format(format, &copt);
    const format_info *f = format ? by_name(format) : by_extension(path);
    struct stat st;
    if (format) {
        *name = f ? f->name : format;
        return MM_OK;
    }
    /* A pipe, FIFO or device can be read only once: mm_read sniffs it. */
    if (!strcmp(path, "-") || stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
        *name = f ? f->name : "";
        return MM_OK;
    }
    if ((rc = mm_lines_open(path, &r, err)))
        return rc;
    f = choose(r, path, NULL, err, &rc);
    mm_lines_close(r);
    if (!rc)
        *name = f->name;
    return rc;
}
