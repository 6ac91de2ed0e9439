/* Bonds: the empty cases (no atoms, atoms without any bond, CONECT records
 * but no selected atom) return no bonds and no error; under SAN=1 they
 * prove no NULL array reaches qsort (UBSan aborts the test if it does). */
#include "check.h"
#include "core/bonds.h"
#include "core/build.h"

static void test_empty(void)
{
    mm_mol *m;
    mm_err err;
    CHECK(mm_build_polyala(2, -57, -47, &m, &err) == MM_OK);
    CHECK(mm_mol_add_conect(m, m->atoms[0].serial, m->atoms[1].serial, &err) == MM_OK);
    mm_bond *b = (mm_bond *)&b;
    size_t nb = 99, idx[2] = {0, 0};
    CHECK(mm_bonds_infer(m, idx, 0, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 0);
    free(b);
    /* One atom: nothing to bond, nothing to sort. */
    nb = 99;
    CHECK(mm_bonds_infer(m, idx, 1, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 0);
    free(b);
    /* The CONECT pair itself: one covalent bond (distance and CONECT agree). */
    idx[1] = 1;
    CHECK(mm_bonds_infer(m, idx, 2, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 1);
    CHECK(nb == 1 && b[0].i == 0 && b[0].j == 1);
    free(b);
    mm_mol_free(m);
}

/* n carbons at one point and one carbon 1.5 Å away: the duplicates are not
 * bonded to each other (closer than 0.4 Å), each is bonded to the
 * neighbour, so n bonds, counted here from the definition. */
static void test_coincident(void)
{
    enum { N = 3000 };
    mm_mol *m;
    mm_err err;
    CHECK(mm_mol_create("coincident", "xyz", &m, &err) == MM_OK);
    size_t *idx = malloc((N + 1) * sizeof *idx);
    for (size_t i = 0; i <= N; i++) {
        mm_atom a;
        memset(&a, 0, sizeof a);
        snprintf(a.name, sizeof a.name, "C");
        snprintf(a.element, sizeof a.element, "C");
        a.xyz[0] = i == N ? 1.5 : 0.0;
        CHECK(mm_mol_add_atom(m, &a, &err) == MM_OK);
        idx[i] = i;
    }
    mm_bond *b;
    size_t nb;
    CHECK(mm_bonds_infer(m, idx, N + 1, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, N);
    int ok = 1;
    for (size_t k = 0; k < nb && ok; k++)
        ok = b[k].i == k && b[k].j == N;
    CHECK(ok);
    free(b);
    free(idx);
    mm_mol_free(m);
}

/* Particles bonded on both sides only: 4 bonded A atoms (a chain) each
 * copied c times against 4c B atoms in a chain.  Bonding every copy to every
 * neighbour copy would give 3c² bonds; both-sided bonds are the B chain's
 * bonds whose ends map onto bonded A atoms (particles k, k+1 where the run
 * of A copies changes), counted here by brute force: 3 whatever c. */
static size_t join_count(size_t c, size_t *brute)
{
    size_t n = 4 * c, *pa = malloc(n * sizeof *pa), *pb = malloc(n * sizeof *pb);
    mm_bond ba[3], *bb = malloc((n - 1) * sizeof *bb), *out;
    for (size_t i = 0; i < 3; i++)
        ba[i] = (mm_bond){i, i + 1, MM_BOND_COVALENT};
    for (size_t k = 0; k + 1 < n; k++)
        bb[k] = (mm_bond){k, k + 1, MM_BOND_COVALENT};
    for (size_t k = 0; k < n; k++) {
        pa[k] = k / c;          /* c copies of each A atom, in runs */
        pb[k] = k;
    }
    size_t nout = 0;
    mm_err err;
    CHECK(mm_bonds_join(n, pa, pb, 4, ba, 3, n, bb, n - 1, &out, &nout, &err) == MM_OK);
    *brute = 0;
    for (size_t k = 0; k + 1 < n; k++)   /* B-bonded pairs are k, k+1 only */
        *brute += pa[k + 1] == pa[k] + 1;
    int sorted = 1;
    for (size_t k = 0; k < nout; k++)
        sorted &= out[k].i < out[k].j && pa[out[k].j] == pa[out[k].i] + 1
                  && out[k].j == out[k].i + 1;
    CHECK(sorted);
    free(out);
    free(pa);
    free(pb);
    free(bb);
    return nout;
}

static void test_join(void)
{
    size_t brute, n1 = join_count(1000, &brute);
    CHECK_INT(n1, brute);
    CHECK_INT(n1, 3);
    size_t n4 = join_count(4000, &brute);
    CHECK_INT(n4, brute);
    /* One-to-one pairs keep every bond bonded at both ends. */
    size_t pa[3] = {0, 1, 2}, pb[3] = {2, 1, 0};
    mm_bond ba[2] = {{0, 1, MM_BOND_COVALENT}, {1, 2, MM_BOND_CA}};
    mm_bond bb[1] = {{1, 2, MM_BOND_COVALENT}}, *out;
    size_t nout;
    mm_err err;
    CHECK(mm_bonds_join(3, pa, pb, 3, ba, 2, 3, bb, 1, &out, &nout, &err) == MM_OK);
    CHECK(nout == 1 && out[0].i == 0 && out[0].j == 1 && out[0].kind == MM_BOND_COVALENT);
    free(out);
}

int main(void)
{
    RUN(test_empty);
    RUN(test_coincident);
    RUN(test_join);
    return check_report();
}
