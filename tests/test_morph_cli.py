"""molmorph morph end to end, judged by independent readers: gemmi reads
the trajectory (frame 1 is A, the last frame is B, atom by atom by name;
CA-CA distances stay within 0.2 Å of their end-point values in every frame,
measured here), PyMOL loads every state with the same atom count, and the
report says what it did.  Also: CHK1 3ot3 -> 5opb picks sequence, XYZ
output, determinism, and bad input."""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
import numpy as np
from oracle import check, report, twin, data, MOLMORPH  # noqa: E402




def heavy(path):
    st = gemmi.read_structure(path)
    out = {}
    for ch in st[0]:
        for r in ch:
            for a in r:
                if not a.name.startswith("H"):
                    out[(r.seqid.num, a.name)] = np.array(a.pos.tolist())
    return out


def ca_dists(model):
    cas = [(r.seqid.num, np.array(r["CA"][0].pos.tolist())) for ch in model for r in ch if r.find_atom("CA", "*")]
    cas.sort(key=lambda x: x[0])
    return np.array([np.linalg.norm(b[1] - a[1]) for a, b in zip(cas, cas[1:]) if b[0] == a[0] + 1])


def test_adk(tmp):
    a, b = (data("adk/" + f) for f in ("adk_closed.pdb", "adk_open.pdb"))
    out, rep = os.path.join(tmp, "adk.pdb"), os.path.join(tmp, "adk.json")
    p = subprocess.run([MOLMORPH, "morph", a, b, "-o", out, "--report", rep, "-q"], capture_output=True)
    check(p.returncode == 0, f"morph exits 0 ({p.stderr.decode()})")
    if p.returncode:
        return
    r = json.load(open(rep))
    check(r["match"]["mode"] == "names", "auto picks names for AdK")
    check(r["one_to_one"] == 1656 and r["one_to_many"] == 0, "1656 one-to-one pairs")
    st = gemmi.read_structure(out)
    check(len(st) == 50, f"50 models, got {len(st)}")
    counts = {sum(1 for _ in m.all()) for m in st}
    check(counts == {1656}, f"same atom count in every model: {counts}")
    ha, hb = heavy(a), heavy(b)
    swaps = r["match"]["symmetric_swaps"]
    for k, ref in ((0, ha), (len(st) - 1, hb)):
        got = {(cra.residue.seqid.num, cra.atom.name): np.array(cra.atom.pos.tolist()) for cra in st[k].all()}
        res = {cra.residue.seqid.num: cra.residue.name for cra in st[k].all()}
        # the last frame is B with A's names: a twin A paired with its
        # symmetric twin in B (a flipped ring) sits on that twin
        moved = 0
        for key in got:
            if np.linalg.norm(got[key] - ref[key]) < 1e-3:
                continue
            t = twin(res[key[0]], key[1])
            moved += t is not None and np.linalg.norm(got[key] - ref[(key[0], t)]) < 1e-3
        bad = [key for key in got if np.linalg.norm(got[key] - ref[key]) >= 1e-3]
        check(set(got) == set(ref) and len(bad) == moved == (swaps if k else 0),
              f"model {k + 1} equals its end point by name, or by twin for the "
              f"{swaps} swapped: {len(bad)} off, {moved} on their twin")
    d0, d1 = ca_dists(st[0]), ca_dists(st[len(st) - 1])
    lo, hi = np.minimum(d0, d1), np.maximum(d0, d1)
    worst = max(max(np.max(lo - d), np.max(d - hi), 0) for d in (ca_dists(m) for m in st))
    check(worst <= 0.2, f"CA-CA within 0.2 Å of the end points in every frame (worst {worst:.3f} Å)")
    print(f"  AdK: CA-CA worst deviation {worst:.4f} Å; report says {r['max_ca_deviation']:.4f}",
          file=sys.stderr)
    pml = subprocess.run(["env", "PATH=/usr/bin:/bin", "pymol", "-cq", "-d",
                          f"load {out}, m\nprint('STATES', cmd.count_states('m'))\n"
                          "print('COUNTS', sorted(set(cmd.count_atoms('m', state=s) for s in range(1, cmd.count_states('m') + 1))))"],
                         capture_output=True, text=True)
    check("STATES 50" in pml.stdout and "COUNTS [1656]" in pml.stdout, f"PyMOL reads 50 states of 1656 atoms: {pml.stdout.strip()}")
    again = os.path.join(tmp, "adk2.pdb")
    subprocess.run([MOLMORPH, "morph", a, b, "-o", again, "-q"], check=True)
    check(open(out, "rb").read() == open(again, "rb").read(), "byte-identical reruns")


def test_chk1(tmp):
    a, b = (data("chk1/" + f) for f in ("3ot3.pdb", "5opb.pdb"))
    out, rep = os.path.join(tmp, "chk.xyz"), os.path.join(tmp, "chk.json")
    p = subprocess.run([MOLMORPH, "morph", a, b, "--frames", "6", "-o", out, "--report", rep, "-q"],
                       capture_output=True)
    check(p.returncode == 0, f"CHK1 morph exits 0 ({p.stderr.decode()})")
    if p.returncode:
        return
    r = json.load(open(rep))
    check(r["match"]["mode"] == "sequence", f"auto picks sequence for 3ot3 -> 5opb: {r['match']['why']}")
    check(r["max_bond_deviation"] < 0.2 and r["max_ca_deviation"] < 0.2, "CHK1 bonds kept within 0.2 Å")
    print(f"  CHK1: {r['match'].get('sequence')}, max bond deviation {r['max_bond_deviation']:.4f} Å",
          file=sys.stderr)
    lines = open(out).read().splitlines()
    n = int(lines[0])
    check(len(lines) == 6 * (n + 2), "XYZ output holds 6 frames")


def test_errors(tmp):
    a = data("adk/adk_closed.pdb")
    check(subprocess.run([MOLMORPH, "morph", a], capture_output=True).returncode == 1, "one input is a usage error")
    bad = os.path.join(tmp, "bad.pdb")
    open(bad, "w").write("ATOM      1  CA  ALA A   1      1x.104   6.134  -6.504  1.00  0.00           C\n")
    p = subprocess.run([MOLMORPH, "morph", a, bad, "-o", os.path.join(tmp, "x.pdb")], capture_output=True)
    check(p.returncode == 2 and not os.path.exists(os.path.join(tmp, "x.pdb")), "bad B exits 2, no output")
    p = subprocess.run([MOLMORPH, "morph", a, a, "--pair", "A:/1/XX=B:/1/CA"], capture_output=True)
    check(p.returncode == 2 and b"no such atom" in p.stderr, "unknown --pair atom is refused")


def test_lod(tmp):
    """--lod 2 (shape): the particles are level-2 spheres; the first model
    sits on A's level-2 spheres and the last on B's, each with that
    sphere's radius in the B-factor column (the spheres from `molmorph
    hierarchy --level 2`, matched by position); radii in between."""
    a, b = (data("adk/" + f) for f in ("adk_closed.pdb", "adk_open.pdb"))
    out = os.path.join(tmp, "lod.pdb")
    p = subprocess.run([MOLMORPH, "morph", a, b, "--match", "shape", "--lod", "2", "--frames", "5",
                        "-o", out, "-q"], capture_output=True)
    check(p.returncode == 0, f"morph --lod 2 exits 0 ({p.stderr.decode()})")
    if p.returncode:
        return
    levels = []
    for src in (a, b):
        xyzr = os.path.join(tmp, "lv.xyzr")
        subprocess.run([MOLMORPH, "hierarchy", src, "--level", "2", "-o", xyzr, "-q"], check=True)
        levels.append(np.loadtxt(xyzr, ndmin=2))
    st = gemmi.read_structure(out)
    check(len(st) == 5, f"5 models, got {len(st)}")
    if len(st) != 5:
        return
    bfs = [np.array([c.atom.b_iso for c in st[k].all()]) for k in range(5)]
    for k, lv in ((0, levels[0]), (4, levels[1])):
        pos = np.array([c.atom.pos.tolist() for c in st[k].all()])
        d = np.linalg.norm(pos[:, None, :] - lv[None, :, :3], axis=2)
        near, worst = d.argmin(axis=1), d.min(axis=1).max()
        check(worst < 2e-3, f"model {k + 1}: every particle on a level-2 sphere (worst {worst:.4f} Å)")
        err = np.abs(bfs[k] - lv[near, 3]).max()
        check(err < 6e-3, f"model {k + 1}: B-factor is that sphere's radius (worst {err:.4f})")
    lo, hi = np.minimum(bfs[0], bfs[4]), np.maximum(bfs[0], bfs[4])
    check(np.all(bfs[2] >= lo - 0.01) and np.all(bfs[2] <= hi + 0.01),
          "the middle model's radii lie between the end radii")
    check(np.abs(bfs[0] - bfs[4]).max() > 0.1, "the radii do change along the morph")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        test_adk(tmp)
        test_chk1(tmp)
        test_lod(tmp)
        test_errors(tmp)
    sys.exit(report())
