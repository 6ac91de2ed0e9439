"""tests/test_match_oracle.py — `molmorph morph`'s pairs against pairs
computed here with gemmi and Biopython.

(a) Names: AdK closed -> open (hydrogens to drop), CHK1 3ot3 -> 5opb
    (mutated residues) and 2yex -> 4hyi (alternate locations on both
    sides).  The atom policy is applied here to gemmi's atoms (first model,
    no water, no hydrogens, of alternate locations the most occupied, ties
    to the first in the file); `molmorph spheres` must list exactly those
    atoms (matched by coordinates), which maps the report's 0-based pair
    indices to atoms; the pairs must be exactly the atoms with the same
    chain, residue number, insertion code, residue name and atom name (k-th
    occurrence with k-th occurrence when a key repeats).
(b) Sequence: CHK1 3ot3 -> 5opb.  The residues we align must be those of
    Biopython's PairwiseAligner (global, BLOSUM62, open -10, extend -0.5,
    end gaps free) on the chains' one-letter sequences; when the two
    differ, ours must reach the same optimal score under Biopython's
    matrix (a tie).  Inside aligned residues the atoms pair by name, and
    nothing else pairs (the two ligands differ).
Prints "N passed, N failed"; exits non-zero on failure.
"""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
from Bio.Align import PairwiseAligner, substitution_matrices
from oracle import check, report, rescore, symmetric_pairs_ok, data, skipped, MOLMORPH  # noqa: E402

WATER = {"HOH", "WAT", "H2O", "DOD", "TIP3", "TIP4", "TIP", "SOL", "SPC", "T3P", "T4P"}



def coord_key(xyz):
    return tuple(int(round(v * 1000)) for v in xyz)


CHARMM_HIS = {"HSD", "HSE", "HSP"}


def amino(resname):
    """An amino acid by gemmi's table, or CHARMM's names for histidine."""
    t = gemmi.find_tabulated_residue(resname)
    return resname in CHARMM_HIS or bool(t and t.is_amino_acid())


def hydrogen(res, at):
    """gemmi's element, except in amino acids, whose heavy atoms never have
    a name starting with H or D: CHARMM files (AdK) have no element columns
    and left-justified names (HT1, HB1), which gemmi reads as X or Hg."""
    if amino(res.name):
        return at.name.lstrip("0123456789")[:1] in ("H", "D")
    return at.is_hydrogen()


def policy_atoms(path):
    """The atoms the policy keeps, in file order (serial numbers), each a
    dict with its identity and coordinates."""
    st = gemmi.read_structure(path)
    atoms = []
    for ch in st[0]:
        for res in ch:
            for at in res:
                atoms.append({"chain": ch.name, "resseq": res.seqid.num,
                              "icode": res.seqid.icode, "resname": res.name,
                              "name": at.name, "altloc": at.altloc, "occ": at.occ,
                              "serial": at.serial, "hydrogen": hydrogen(res, at),
                              "xyz": (at.pos.x, at.pos.y, at.pos.z)})
    atoms.sort(key=lambda a: a["serial"])
    best = {}
    for i, a in enumerate(atoms):
        if a["altloc"] == "\0":
            continue
        ident = (a["chain"], a["resseq"], a["icode"], a["name"])
        if ident not in best or a["occ"] > atoms[best[ident]]["occ"]:
            best[ident] = i
    keep = []
    for i, a in enumerate(atoms):
        if a["altloc"] != "\0" and best[(a["chain"], a["resseq"], a["icode"], a["name"])] != i:
            continue
        if a["resname"] in WATER or a["hydrogen"]:
            continue
        keep.append(a)
    return keep


def spheres_as_atoms(path, tmp):
    """Our policy order: `molmorph spheres` matched to gemmi's policy atoms
    by coordinates.  Returns the list of atoms in our order (None when the
    two sets differ)."""
    out = os.path.join(tmp, "s.xyzr")
    p = subprocess.run([MOLMORPH, "spheres", path, "-o", out], capture_output=True)
    check(p.returncode == 0, "molmorph spheres %s" % path)
    ours = [coord_key(map(float, l.split()[:3])) for l in open(out) if l.strip()]
    theirs = policy_atoms(path)
    by_xyz = {coord_key(a["xyz"]): a for a in theirs}
    check(len(by_xyz) == len(theirs), "%s: policy atoms have distinct coordinates" % path)
    same = len(ours) == len(theirs) and sorted(ours) == sorted(by_xyz)
    check(same, "%s: molmorph keeps %d atoms, the policy here %d" % (path, len(ours), len(theirs)))
    if not same:
        return None
    order = [by_xyz[k] for k in ours]
    check(all(order[i]["serial"] < order[i + 1]["serial"] for i in range(len(order) - 1)),
          "%s: spheres are in file order" % path)
    return order


def morph_report(a, b, mode, tmp):
    rep = os.path.join(tmp, "r.json")
    p = subprocess.run([MOLMORPH, "morph", a, b, "--match", mode, "--frames", "2", "-q",
                        "-o", os.path.join(tmp, "m.pdb"), "--report", rep, "--no-timing"],
                       capture_output=True)
    check(p.returncode == 0, "morph %s %s --match %s: %s" % (a, b, mode, p.stderr.decode()))
    return json.load(open(rep)) if p.returncode == 0 else None


def key(a):
    return (a["chain"], a["resseq"], a["icode"], a["resname"], a["name"])


def name_pairs(sa, sb, keep=lambda a: True):
    """Same-named atoms: the k-th occurrence of a key in A with its k-th in B."""
    where = {}
    for j, at in enumerate(sb):
        if keep(at):
            where.setdefault(key(at), []).append(j)
    seen = {}
    pairs = set()
    for i, at in enumerate(sa):
        if not keep(at):
            continue
        k = key(at)
        n = seen.get(k, 0)
        seen[k] = n + 1
        if n < len(where.get(k, [])):
            pairs.add((i, where[k][n]))
    return pairs


def test_names(a, b):
    pa, pb = data(a), data(b)
    if not (pa and pb):
        return skipped(f"names {a} -> {b}")
    with tempfile.TemporaryDirectory() as tmp:
        sa, sb = spheres_as_atoms(pa, tmp), spheres_as_atoms(pb, tmp)
        r = morph_report(pa, pb, "names", tmp)
    if sa is None or sb is None or r is None:
        return
    check(r["match"]["mode"] == "names", "%s: mode names" % a)
    ours = {tuple(p) for p in r["pairs"]}
    check(len(ours) == len(r["pairs"]), "%s: no pair twice" % a)
    theirs = name_pairs(sa, sb)
    ok, nsw, why = symmetric_pairs_ok(ours, theirs, sa, sb, r["transform"])
    check(ok, "%s -> %s: %d pairs, gemmi %d: %s" % (a, b, len(ours), len(theirs), why))
    check(nsw == r["match"]["symmetric_swaps"], "%s: report counts %d swapped twins, %d differ" %
          (a, r["match"]["symmetric_swaps"], nsw))
    print("names %s -> %s: %d pairs agree with gemmi (%d and %d atoms) up to %d symmetric "
          "twins, each swap closer" % (a, b, len(theirs), len(sa), len(sb), nsw))


def is_amino(a):
    return amino(a["resname"])


def residues(s):
    """Amino-acid residues in order: (id, one-letter code)."""
    out = []
    for a in s:
        rid = (a["chain"], a["resseq"], a["icode"])
        if is_amino(a) and (not out or out[-1][0] != rid):
            code = "H" if a["resname"] in CHARMM_HIS else \
                gemmi.find_tabulated_residue(a["resname"]).one_letter_code.upper()
            out.append((rid, code if code.isalpha() else "X"))
    return out


def test_sequence(a, b):
    pa, pb = data(a), data(b)
    if not (pa and pb):
        return skipped(f"sequence {a} -> {b}")
    with tempfile.TemporaryDirectory() as tmp:
        sa, sb = spheres_as_atoms(pa, tmp), spheres_as_atoms(pb, tmp)
        r = morph_report(pa, pb, "sequence", tmp)
    if sa is None or sb is None or r is None:
        return
    check(r["match"]["mode"] == "sequence", "%s: mode sequence" % a)
    ra, rb = residues(sa), residues(sb)
    qa, qb = "".join(c for _, c in ra), "".join(c for _, c in rb)
    ia = {rid: i for i, (rid, _) in enumerate(ra)}
    ib = {rid: i for i, (rid, _) in enumerate(rb)}
    rid = lambda x: (x["chain"], x["resseq"], x["icode"])
    ours = set()
    for i, j in r["pairs"]:
        if is_amino(sa[i]) and is_amino(sb[j]):
            ours.add((ia[rid(sa[i])], ib[rid(sb[j])]))
    al = PairwiseAligner()
    al.mode = "global"
    al.substitution_matrix = substitution_matrices.load("BLOSUM62")
    al.open_gap_score = -10
    al.extend_gap_score = -0.5
    al.end_gap_score = 0.0
    best = al.align(qa, qb)[0]
    theirs = set()
    for (s0, e0), (s1, e1) in zip(*best.aligned):
        theirs.update((s0 + k, s1 + k) for k in range(e0 - s0))
    opt = al.score(qa, qb)
    check(abs(best.score - opt) < 1e-9, "Biopython's first alignment is optimal")
    monotone = sorted(ours) == sorted(ours, key=lambda p: p[1]) and \
        len({i for i, _ in ours}) == len(ours) == len({j for _, j in ours})
    check(monotone, "%s -> %s: our aligned residues form an alignment" % (a, b))
    mine = rescore(qa, qb, ours, al.substitution_matrix, 10, 0.5)
    check(ours == theirs or abs(mine - opt) < 1e-9,
          "%s -> %s: %d residues aligned, Biopython %d; ours scores %.1f, optimum %.1f" % (
              a, b, len(ours), len(theirs), mine, opt))
    check(r["match"]["sequence"]["residues_aligned"] == len(ours),
          "report's residues_aligned %d vs %d" % (r["match"]["sequence"]["residues_aligned"],
                                                  len(ours)))
    # Atoms: by name inside our aligned residues, nothing else (the
    # ligands differ, so no non-polymer pair either).
    by_res_a, by_res_b = {}, {}
    for i, at in enumerate(sa):
        if is_amino(at):
            by_res_a.setdefault(ia[rid(at)], []).append(i)
    for j, at in enumerate(sb):
        if is_amino(at):
            by_res_b.setdefault(ib[rid(at)], []).append(j)
    expect = set()
    for x, y in ours:
        names_b = {sb[j]["name"]: j for j in by_res_b[y]}
        expect.update((i, names_b[sa[i]["name"]]) for i in by_res_a[x] if sa[i]["name"] in names_b)
    got = {tuple(p) for p in r["pairs"]}
    ok, nsw, why = symmetric_pairs_ok(got, expect, sa, sb, r["transform"])
    check(ok, "%s -> %s: %d atom pairs, by name inside aligned residues %d: %s" % (
        a, b, len(got), len(expect), why))
    print("sequence %s -> %s: %d residues aligned (Biopython %d%s), score %.1f (optimum %.1f), "
          "%d atom pairs" % (a, b, len(ours), len(theirs),
                             ", same" if ours == theirs else ", a tie", mine, opt, len(got)))


def main():
    test_names("adk/adk_closed.pdb", "adk/adk_open.pdb")
    test_names("chk1/3ot3.pdb", "chk1/5opb.pdb")
    test_names("chk1/2yex.pdb", "chk1/4hyi.pdb")
    test_sequence("chk1/3ot3.pdb", "chk1/5opb.pdb")
    return report()


if __name__ == "__main__":
    sys.exit(main())
