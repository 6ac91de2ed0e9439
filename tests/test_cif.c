/* mmCIF (formats/cif.h): the reader's id rules (author/label, widths that
 * are refused rather than cut), content sniffing, the writer's quoting
 * read back by the reader, the gzip stream, the --chain rule of
 * core/select.h for multi-character ids, and the PDB writer's refusal of
 * ids it cannot hold.  tests/test_cif.py compares all of it with gemmi. */
#include <unistd.h>
#include <zlib.h>

#include "check.h"
#include "core/select.h"
#include "formats/cif.h"
#include "formats/pdb.h"
#include "formats/read.h"

static char tmpdir[256];

static const char *write_tmp(const char *name, const char *text)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "wb");
    fputs(text, f);
    fclose(f);
    return path;
}

#define HEADER                                                                          \
    "data_t\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"     \
    "_atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n"    \
    "_atom_site.label_asym_id\n_atom_site.label_seq_id\n_atom_site.pdbx_PDB_ins_code\n" \
    "_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n_atom_site.occupancy\n" \
    "_atom_site.B_iso_or_equiv\n_atom_site.pdbx_formal_charge\n_atom_site.auth_seq_id\n" \
    "_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n"

/* Three chains, author ids A, B and AB over label ids C, D, E; the water
 * has no label_seq_id; model 2 repeats one atom.  Chain A has 2 atoms, B 1
 * and AB 2, so that "AB" read as A and B would count 3. */
static const char three_chains[] = HEADER
    "ATOM 1 N N . ALA C 1 ? 1 2 3 1 10 ? 5 A 1\n"
    "ATOM 2 C CA . ALA D 1 A 2 2 3 0.5 11 ? 6 B 1\n"
    "HETATM 3 FE FE B HEM12 E . ? 3 2 3 1 12 2 900 AB 1\n"
    "HETATM 4 O O . HOH E . B 4 2 3 1 13 ? 901 AB 1\n"
    "ATOM 6 C C . ALA C 1 ? 1 3 3 1 10 ? 5 A 1\n"
    "ATOM 5 N N . ALA C 1 ? 1.5 2 3 1 10 -1 5 A 7\n";

static void test_ids(void)
{
    mm_mol *m = NULL;
    mm_err err;
    const char *path = write_tmp("three.cif", three_chains);
    CHECK(mm_read(path, NULL, &m, &err) == MM_OK);
    if (!m)
        return;
    CHECK_STR(m->format, "cif");
    CHECK_INT(m->nmodels, 2);
    CHECK_INT(m->models[1].number, 7);
    CHECK_INT(m->models[0].count, 5);
    CHECK_STR(m->atoms[2].chain, "AB");
    CHECK_STR(m->atoms[2].resname, "HEM12");
    CHECK_STR(m->atoms[2].element, "Fe");
    CHECK_INT(m->atoms[2].charge, 2);
    CHECK_INT(m->atoms[2].altloc, 'B');
    CHECK_INT(m->atoms[2].hetatm, 1);
    CHECK_INT(m->atoms[2].resseq, 900);
    CHECK_INT(m->atoms[1].icode, 'A');
    CHECK(fabs(m->atoms[1].occupancy - 0.5) < 1e-12 && fabs(m->atoms[1].bfactor - 11) < 1e-12);
    CHECK_INT(m->atoms[5].charge, -1);
    mm_mol_free(m);
    m = NULL;
    CHECK(mm_read(path, "+label", &m, &err) == MM_OK);
    if (!m)
        return;
    CHECK_STR(m->atoms[0].chain, "C");
    CHECK_INT(m->atoms[1].resseq, 1);   /* label_seq_id */
    CHECK_INT(m->atoms[1].icode, ' ');  /* a label_seq_id needs no icode */
    CHECK_INT(m->atoms[3].resseq, 901); /* no label_seq_id: the author number */
    CHECK_INT(m->atoms[3].icode, 'B');
    mm_mol_free(m);
}

static void expect_error(const char *name, const char *text, int code, const char *needle)
{
    mm_mol *m = NULL;
    mm_err err;
    mm_err_clear(&err);
    const char *path = write_tmp(name, text);
    int rc = mm_read(path, "cif", &m, &err);
    CHECK_MSG(rc == code, "%s: status %d, want %d (%s)", name, rc, code, err.msg);
    CHECK_MSG(strstr(err.msg, needle) != NULL, "%s: message '%s' lacks '%s'", name, err.msg, needle);
    CHECK(strncmp(err.msg, path, strlen(path)) == 0);
    CHECK(m == NULL);
}

static void test_bad(void)
{
    expect_error("long_chain.cif", HEADER "ATOM 1 N N . ALA C 1 ? 1 2 3 1 10 ? 5 ABCDE 1\n",
                 MM_EPARSE, "chain id longer than 4");
    expect_error("long_res.cif", HEADER "ATOM 1 N N . ALANIN C 1 ? 1 2 3 1 10 ? 5 A 1\n",
                 MM_EPARSE, "residue name longer than 5");
    expect_error("bad_x.cif", HEADER "ATOM 1 N N . ALA C 1 ? x 2 3 1 10 ? 5 A 1\n", MM_EPARSE,
                 "Cartn_x is not a number 'x'");
    expect_error("bad_seq.cif", HEADER "ATOM 1 N N . ALA C 1 ? 1 2 3 1 10 ? 5.5 A 1\n",
                 MM_EPARSE, "residue number");
    expect_error("short_row.cif", HEADER "ATOM 1 N N . ALA C 1 ? 1 2 3 1 10 ? 5 A\n",
                 MM_EPARSE, ":2: Wrong number of values");  /* gemmi: the loop's line */
    expect_error("no_atoms.cif", "data_x\n_cell.length_a 10\n", MM_EEMPTY, "no _atom_site");
}

static void test_sniff(void)
{
    CHECK(mm_cif_sniff("# a comment\n\n  data_1ABC\n", 24));
    CHECK(!mm_cif_sniff("HEADER    data_\n", 16));
    CHECK(!mm_cif_sniff("", 0));
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_read(write_tmp("noext", three_chains), NULL, &m, &err) == MM_OK);
    CHECK(m && strcmp(m->format, "cif") == 0);
    mm_mol_free(m);
}

/* Ids that need quotes come back as they were. */
static void test_write_quotes(void)
{
    static const char *const names[] = {"O5'", "'X", "\"Y", "A B", "_N", "?", "#1", "."};
    enum { N = sizeof names / sizeof names[0] };
    mm_atom atoms[N];
    memset(atoms, 0, sizeof atoms);
    for (int i = 0; i < N; i++) {
        snprintf(atoms[i].name, sizeof atoms[i].name, "%s", names[i]);
        snprintf(atoms[i].resname, sizeof atoms[i].resname, i == 1 ? "loop_" : "HEM12");
        snprintf(atoms[i].chain, sizeof atoms[i].chain, "XYZW");
        snprintf(atoms[i].element, sizeof atoms[i].element, "C");
        atoms[i].xyz[0] = i;
        atoms[i].occupancy = 1;
    }
    mm_err err;
    char path[512];
    snprintf(path, sizeof path, "%s/quotes.cif", tmpdir);
    FILE *f = fopen(path, "w");
    CHECK(mm_cif_write(f, "q", atoms, N, NULL, NULL, 2, &err) == MM_OK);
    fclose(f);
    mm_mol *m = NULL;
    CHECK_MSG(mm_read(path, NULL, &m, &err) == MM_OK, "%s\n", err.msg);
    if (!m)
        return;
    CHECK_INT(m->nmodels, 2);
    CHECK_INT(m->natoms, 2 * N);
    for (int i = 0; i < N && (size_t)i < m->natoms; i++) {
        CHECK_STR(m->atoms[i].name, names[i]);
        CHECK_STR(m->atoms[i].chain, "XYZW");
        CHECK_STR(m->atoms[i].resname, i == 1 ? "loop_" : "HEM12");
        CHECK(m->atoms[N + i].xyz[0] == i);
    }
    mm_mol_free(m);
    snprintf(atoms[0].name, sizeof atoms[0].name, "a' \"");
    f = fopen(path, "w");
    CHECK(mm_cif_write(f, "q", atoms, 1, NULL, NULL, 1, &err) == MM_EINVAL);
    fclose(f);
}

static void test_gzip_stream(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/g.gz", tmpdir);
    FILE *f = fopen(path, "wb"), *g = NULL;
    mm_err err;
    CHECK(mm_cif_gzip_open(f, &g, &err) == MM_OK);
    for (int i = 0; i < 20000; i++)
        fprintf(g, "line %d\n", i);
    CHECK(fclose(g) == 0);
    fclose(f);
    gzFile z = gzopen(path, "rb");
    char buf[64];
    int n = 0, ok = 1;
    while (gzgets(z, buf, sizeof buf)) {
        char want[64];
        snprintf(want, sizeof want, "line %d\n", n++);
        ok &= strcmp(buf, want) == 0;
    }
    gzclose(z);
    CHECK(ok);
    CHECK_INT(n, 20000);
}

static size_t kept(const mm_mol *m, const char *chains)
{
    mm_policy p;
    mm_selection *s = NULL;
    mm_err err;
    mm_policy_default(&p);
    p.keep_water = 1;
    p.chains = chains;
    p.allow_empty = 1;
    if (mm_select(m, &p, &s, &err))
        return (size_t)-1;
    size_t n = s->n;
    mm_selection_free(s);
    return n;
}

/* core/select.h's rule: commas list whole ids; a word without commas is
 * one id when the model has it, else one-character ids. */
static void test_chain_rule(void)
{
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_read(write_tmp("three2.cif", three_chains), NULL, &m, &err) == MM_OK);
    if (!m)
        return;
    CHECK_INT(kept(m, "AB"), 2);   /* the chain AB, not A and B */
    CHECK_INT(kept(m, "A,B"), 3);
    CHECK_INT(kept(m, "A,AB"), 4);
    CHECK_INT(kept(m, "BA"), 3);   /* no chain BA: B and A */
    CHECK_INT(kept(m, "Q"), 0);
    mm_mol_free(m);
}

static void test_pdb_refuses(void)
{
    mm_mol *m = NULL;
    mm_err err;
    CHECK(mm_read(write_tmp("three3.cif", three_chains), NULL, &m, &err) == MM_OK);
    if (!m)
        return;
    char path[512];
    snprintf(path, sizeof path, "%s/out.pdb", tmpdir);
    FILE *f = fopen(path, "w");
    CHECK(mm_pdb_write(f, m->atoms, 2, NULL, 1, 0, &err) == MM_OK);  /* chains A and B fit */
    mm_err_clear(&err);
    CHECK(mm_pdb_write(f, m->atoms, 3, NULL, 1, 0, &err) == MM_EINVAL);
    CHECK(strstr(err.msg, "chain id of more than 1") && strstr(err.msg, ".cif"));
    mm_atom a = m->atoms[0];
    snprintf(a.resname, sizeof a.resname, "HEM12");
    CHECK(mm_pdb_write(f, &a, 1, NULL, 1, 0, &err) == MM_EINVAL);
    CHECK(strstr(err.msg, "residue name of more than 4") && strstr(err.msg, ".cif"));
    fclose(f);
    mm_mol_free(m);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/mm_test_cif_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 2;
    RUN(test_ids);
    RUN(test_bad);
    RUN(test_sniff);
    RUN(test_write_quotes);
    RUN(test_gzip_stream);
    RUN(test_chain_rule);
    RUN(test_pdb_refuses);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmpdir);
    return check_report();
}
