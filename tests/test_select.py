"""Atom selections (--select, core/atomsel.h) and per-input models, frames
and selections (FILE@K, 'FILE{SELECTION}') of morph, track and file lists, against
MDAnalysis.

For each structure and expression, the atoms `molmorph spheres --select`
keeps are MDAnalysis' select_atoms of the same expression (spelled in its
dialect where the two differ), restricted to the atoms our default policy
keeps (so that the altloc, water and hydrogen defaults, tested elsewhere, do
not blur the comparison).  Atoms are compared by their coordinates, which
PDB files give to 1e-3 Å and spheres writes to 1e-4.

Per input: morph nmr.pdb@1 nmr.pdb@5 gives RMSD > 0 and the same report as
morphing the two models written to separate files (by gemmi); chain A vs
chain B of one file; DCD frame 1 vs the last frame with --top, the same as
the frames MDAnalysis writes to separate PDB files; a repeated --model is a
usage error that shows the per-input form.
"""
import json
import os
import subprocess
import sys
import tempfile
import warnings
from collections import Counter

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
import gemmi  # noqa: E402
from oracle import check, report, MOLMORPH, data, data_glob, open_text  # noqa: E402


def run(*args):
    return subprocess.run([MOLMORPH, *args], capture_output=True, text=True, timeout=600)


def ours(path, expr, extra=()):
    """Multiset of the coordinates (1e-3 Å) of the atoms we select, or None."""
    args = ["spheres", path, "-q", *extra]
    if expr is not None:
        args += ["--select", expr]
    r = run(*args)
    if r.returncode:
        return None, r.stderr.strip()
    keys = Counter()
    for line in r.stdout.splitlines():
        f = line.split()
        if len(f) == 4:
            keys[tuple(round(float(v), 3) for v in f[:3])] += 1
    return keys, ""


def mda_keys(u, expr):
    ag = u.select_atoms(expr)
    return Counter(tuple(round(float(v), 3) for v in p) for p in ag.positions)


def plain(path, tmp):
    """A gunzipped copy for MDAnalysis."""
    if not path.endswith(".gz"):
        return path
    out = os.path.join(tmp, os.path.basename(path)[:-3])
    with open_text(path) as f, open(out, "w") as g:
        g.write(f.read())
    return out


# (ours, MDAnalysis): MDAnalysis spells chains chainID, hetatm record_type,
# hydrogen element H; its protein list lacks SEP TPO PTR SEC PYL (ours has
# them), its backbone is protein only and its nucleicbackbone lacks C4'
# OP1 OP2; its and/or have equal precedence, so expressions mixing them
# are parenthesized; "within D of X" is its "(around D X) or X".
PROT_EXTRA = "resname SEP TPO PTR SEC PYL"
EXPRS = [
    ("all", "all"),
    ("protein", f"protein or {PROT_EXTRA}"),
    ("not protein", f"not (protein or {PROT_EXTRA})"),
    ("backbone", f"(protein or {PROT_EXTRA}) and name N CA C O"),
    ("sidechain", f"(protein or {PROT_EXTRA}) and not name N CA C O OXT OT1 OT2 H HN H1 H2 H3 HA HA2 HA3"),
    ("nucleic", "nucleic or resname DU DI I"),
    ("hetatm", "record_type HETATM"),
    ("ligand", f"record_type HETATM and not (protein or {PROT_EXTRA} or nucleic or resname DU DI I "
               "or resname HOH WAT H2O DOD TIP3 TIP4 TIP SOL SPC T3P T4P)"),
    ("name CA", "name CA"),
    ("name C*", "name C*"),
    ("name ?G*", "name ?G*"),
    ("element C N", "element C N"),
    ("chain A", "chainID A"),
    ("chain B or chain C", "chainID B or chainID C"),
    ("resid 10-20", "resid 10-20"),
    ("resid 10:20 30 40-45", "resid 10:20 30 40-45"),
    ("resname GLY ALA and not name O", "resname GLY ALA and not name O"),
    ("protein and not (resid 1-50 or name N)", f"(protein or {PROT_EXTRA}) and not (resid 1-50 or name N)"),
    ("not resid 5-300 and name CA", "(not resid 5-300) and name CA"),
    ("resname A* and index 0-400", "resname A* and index 0-400"),
    ("within 4 of resid 20", "(around 4 resid 20) or resid 20"),
    ("within 3.5 of (ligand)", f"(around 3.5 LIG) or LIG"),
]
# Expressions naming water or hydrogen lift those defaults.
EXPRS_KEEP = [
    ("water", "resname HOH WAT H2O DOD TIP3 TIP4 TIP SOL SPC T3P T4P"),
    ("hydrogen and resid 1-10", "element H and resid 1-10"),
    ("resname HOH and within 5 of protein", f"resname HOH and ((around 5 (protein or {PROT_EXTRA})) "
                                            f"or protein or {PROT_EXTRA})"),
]
ICODE_EXPRS = [
    ("resid 163A", "resid 163A"),
    ("resid 163", "resid 163"),
    ("resid 162-164", "resid 162-164"),
    ("resid 163B-163E", "resid 163B-163E"),
    ("resid 163C:181A", "resid 163C:181A"),
    ("resid 163J 181 181A and name CA", "resid 163J 181 181A and name CA"),
]

LIG = ("record_type HETATM and not (protein or resname SEP TPO PTR SEC PYL or nucleic or "
       "resname DU DI I or resname HOH WAT H2O DOD TIP3 TIP4 TIP SOL SPC T3P T4P)")


def universe(path):
    """MDAnalysis' reading; a file without element columns gets its
    guessed elements (from the names), as we infer them."""
    u = mda.Universe(path)
    if not hasattr(u.atoms, "elements") or not any(u.atoms.elements):
        from MDAnalysis.topology.guessers import guess_types
        u.add_TopologyAttr("elements", [t.capitalize() for t in guess_types(u.atoms.names)])
    return u


nonempty = [0]


def compare_file(path, tmp, exprs, extra=()):
    u = universe(plain(path, tmp))
    base, msg = ours(path, None, extra)
    if not check(base is not None, f"{path}: spheres failed: {msg}"):
        return
    for mine, theirs in exprs:
        got, msg = ours(path, mine, extra)
        want = mda_keys(u, theirs.replace("LIG", f"({LIG})")) & base
        if got is None:
            check(not want and "no atoms left" in msg, f"{path}: '{mine}': {msg}")
            continue
        nonempty[0] += bool(got)
        check(got == want, f"{path}: '{mine}': ours {sum(got.values())} atoms, MDAnalysis "
                           f"'{theirs}' {sum(want.values())} (+{sum((got - want).values())} "
                           f"-{sum((want - got).values())})")


def icode_file(tmp):
    """1osm has insertion codes (163A-163J, 181A); compare resid forms on it."""
    p = data("odd/1osm.pdb")
    if p:
        compare_file(p, tmp, ICODE_EXPRS)


def morph_report(tmp, a, b, *extra):
    rep = os.path.join(tmp, "r.json")
    r = run("morph", a, b, "-q", "--frames", "3", "--no-timing", "-o", os.path.join(tmp, "m.pdb"),
            "--report", rep, *extra)
    if r.returncode:
        return None, r.stderr.strip()
    with open(rep) as f:
        return json.load(f), ""


def rigid_rmsd(rep):
    return rep["rmsd_rigid"]


def same_report(x, y, tol=1e-6):
    """The same pairs, rigid part and RMSDs (to tol Å)."""
    return (x["pairs"] == y["pairs"] and x["rigid_atoms"] == y["rigid_atoms"]
            and all(abs(x[k] - y[k]) <= tol for k in ("rmsd_before", "rmsd_after", "rmsd_rigid")))


def nmr_models(tmp):
    nmr = plain(data("odd/nmr_neopetrosiamide.pdb"), tmp)
    st = gemmi.read_structure(nmr)
    files = []
    for k in (0, 4):
        one = gemmi.Structure()
        one.add_model(st[k])
        one.setup_entities()
        out = os.path.join(tmp, f"model{k + 1}.pdb")
        one.write_pdb(out)
        files.append(out)
    per, msg = morph_report(tmp, nmr + "@1", nmr + "@5")
    check(per is not None, f"morph nmr@1 nmr@5: {msg}")
    sep, msg = morph_report(tmp, *files)
    check(sep is not None, f"morph model1.pdb model5.pdb: {msg}")
    if per and sep:
        check(rigid_rmsd(per) > 0.1, f"nmr@1 -> nmr@5 RMSD {rigid_rmsd(per)} > 0")
        check(same_report(per, sep), "nmr@1 nmr@5 reports the match of the two extracted models")
    r = run("morph", nmr, "--model", "1", nmr, "--model", "5", "-o", os.path.join(tmp, "x.pdb"))
    check(r.returncode == 1 and "@1" in r.stderr and "given twice" in r.stderr,
          f"repeated --model: exit 1 with the per-input form ({r.returncode}: {r.stderr.strip()})")
    r = run("morph", nmr, nmr, "--model", "5", "-o", os.path.join(tmp, "x.pdb"))
    check(r.returncode == 1 and "@5" in r.stderr,
          f"--model for both inputs: exit 1 with FILE@K ({r.returncode}: {r.stderr.strip()})")
    r = run("morph", nmr, nmr, "--frame", "2", "-o", os.path.join(tmp, "x.pdb"))
    check(r.returncode == 1 and "@2" in r.stderr, f"--frame for both inputs: {r.stderr.strip()}")
    r = run("voids", nmr + "@1", "--select", "protein", "--select", "backbone")
    check(r.returncode == 1 and "given twice" in r.stderr, f"repeated --select: {r.stderr.strip()}")
    r = run("voids", nmr + "@30")
    check(r.returncode == 2 and "30" in r.stderr, f"model 30 of 24: {r.stderr.strip()}")


def chains(tmp):
    """Chain A vs chain B of 1g50 (three copies of one protein) in the
    larger set, else chain E (the kinase) vs chain I (its inhibitor
    peptide) of 1ATP."""
    p = data("pdb/1g50.pdb") or data("pdb/1ATP.pdb")
    src = plain(p, tmp)
    u = mda.Universe(src)
    ids = sorted(set(u.select_atoms("protein").chainIDs))
    if not check(len(ids) >= 2, f"{p}: two protein chains ({ids})"):
        return
    a, b = ids[0], ids[1]
    per, msg = morph_report(tmp, f"{src}{{chain {a} and protein}}", f"{src}{{chain {b} and protein}}")
    check(per is not None, f"morph chain {a} vs chain {b}: {msg}")
    files = []
    for c in (a, b):
        out = os.path.join(tmp, f"chain{c}.pdb")
        u.select_atoms(f"chainID {c} and protein").write(out)
        files.append(out)
    sep, msg = morph_report(tmp, *files)
    check(sep is not None, f"morph of MDAnalysis' chain files: {msg}")
    if per and sep:
        check(rigid_rmsd(per) > 0.1, f"chain {a} -> {b}: RMSD {rigid_rmsd(per)} > 0")
        check(same_report(per, sep), "chain A vs B equals morphing the chain files")


def dcd(tmp):
    """Frame 1 vs frame 98 of the full AdK DIMS trajectory in the larger set,
    else first vs last frame of the excerpt in tests/data."""
    top = data("adk/adk_closed.pdb")
    traj = data("adk/adk_dims.dcd") or data("adk/adk_dims_excerpt.dcd")
    u = mda.Universe(top, traj)
    n = len(u.trajectory)
    last = min(n, 98)
    check(n >= 2, f"the DCD excerpt has {n} frames")
    per, msg = morph_report(tmp, f"{traj}@1", f"{traj}@{last}", "--top", top)
    check(per is not None, f"morph dcd@1 dcd@{last}: {msg}")
    files = []
    for k in (1, last):
        u.trajectory[k - 1]
        out = os.path.join(tmp, f"frame{k}.pdb")
        u.atoms.write(out)
        files.append(out)
    sep, msg = morph_report(tmp, *files)
    check(sep is not None, f"morph of MDAnalysis' frame files: {msg}")
    if per and sep:
        check(rigid_rmsd(per) > 0.1, f"dcd frame 1 -> {last}: RMSD {rigid_rmsd(per)} > 0")
        check(same_report(per, sep, 2e-3),
              f"dcd@1 dcd@{last} RMSD {rigid_rmsd(per)} = frame files' {rigid_rmsd(sep)}")


def errors():
    p = data("adk/adk_open.pdb")
    for expr, col in (("protein and", 12), ("name CA or (resid 5", 20), ("chain A B x y and nme", 19),
                      ("resid 1-x", 7), ("within of protein", 8), ("protein water", 9)):
        r = run("info", p, "--select", expr)
        check(r.returncode == 1 and f"--select: " in r.stderr and f"column {col}" in r.stderr,
              f"'{expr}': usage error at column {col} ({r.returncode}: {r.stderr.strip()})")
    r = run("info", p + "{name CA or}")
    check(r.returncode == 1 and "column 11" in r.stderr, f"per-input error column: {r.stderr.strip()}")


def track_list(tmp):
    """A list file whose lines carry their own model and selection tracks
    the same frames as the atoms MDAnalysis picks and writes to files."""
    nmr = plain(data("odd/nmr_neopetrosiamide.pdb"), tmp)
    u = mda.Universe(nmr)
    entries = [(2, "resid 1-14", "resid 1-14"), (7, "backbone", "backbone"),
               (11, "not (resid 20:28 or name C*)", "not (resid 20:28 or name C*)")]
    files = []
    for k, _, theirs in entries:
        u.trajectory[k - 1]
        out = os.path.join(tmp, f"sel{k}.pdb")
        u.select_atoms(theirs).write(out)
        files.append(out)
    lst = os.path.join(tmp, "per_input.txt")
    with open(lst, "w") as f:
        f.write("# model and selection per line\n")
        for k, mine, _ in entries:
            f.write(f"{os.path.basename(nmr)}@{k} {{{mine}}}\n")
    per = run("track", lst, "--json", "-q", "--probe", "0.5")
    ref = run("track", *files, "--json", "-q", "--probe", "0.5")
    if check(per.returncode == 0 and ref.returncode == 0, f"track: {per.stderr} {ref.stderr}"):
        a, b = json.loads(per.stdout), json.loads(ref.stdout)
        check([f["betti"] for f in a["frames"]] == [f["betti"] for f in b["frames"]]
              and len(a["frames"]) == 3, "per-input list = MDAnalysis' selected files, frame by frame")
        check(a["frames"][0]["label"].endswith("@2"), f"label {a['frames'][0]['label']}")
    cmdline = run("track", f"{nmr}@2{{resid 1-14}}", f"{nmr}@7:{{backbone}}",
                  f"{nmr}@11{{not (resid 20:28 or name C*)}}", "--json", "-q", "--probe", "0.5")
    check(cmdline.returncode == 0 and json.loads(cmdline.stdout)["frames"] == json.loads(per.stdout)["frames"]
          if cmdline.returncode == 0 and per.returncode == 0 else False,
          f"per-input on the command line = in a list ({cmdline.stderr.strip()})")
    bad = os.path.join(tmp, "bad.txt")
    with open(bad, "w") as f:
        f.write(f"{os.path.basename(nmr)}@2\n{os.path.basename(nmr)}@3{{resid 1-x}}\n")
    r = run("track", bad)
    check(r.returncode == 2 and "bad.txt:2:" in r.stderr and "column 7" in r.stderr,
          f"a bad selection in a list: file:line and column, exit 2 ({r.stderr.strip()})")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        files = [data("adk/adk_open.pdb"), data("pdb/1ATP.pdb"), data("pdb/1UYD.pdb"),
                 data("chk1/3ot3.pdb"), data("chk1/5opb.pdb"), data("odd/1osm.pdb")]
        files += [f for f in data_glob("pdb/*.pdb") if f not in files][:4]
        for f in files:
            if f:
                compare_file(f, tmp, EXPRS)
                compare_file(f, tmp, EXPRS_KEEP, ("--keep-water", "--keep-hydrogens"))
        icode_file(tmp)
        # about 15 of each file's expressions select atoms (150 on the ten files
        # with ../shared/data; fewer files without it)
        nfiles = sum(1 for f in files if f)
        check(nonempty[0] >= 15 * nfiles,
              f"{nonempty[0]} of the comparisons select some atoms ({nfiles} files)")
        nmr_models(tmp)
        chains(tmp)
        dcd(tmp)
        track_list(tmp)
        errors()
    return report()


if __name__ == "__main__":
    sys.exit(main())
