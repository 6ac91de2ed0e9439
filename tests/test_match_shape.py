"""tests/test_match_shape.py — names-free matching of a protein whose
domains move: AdK closed -> open and open -> closed with --match shape.

The report's pairs (0-based sphere indices) are mapped to residues here:
`molmorph spheres` lists our atoms, each found among gemmi's atoms of the
file by its coordinates, whose residue number gemmi gives.  A pair counts
as right when both atoms are in the same residue.  Targets (issue 13,
"Shape matching"): at least 90% of the pairs in the same residue, and each
of the domains named in the literature (CORE 1-29, 60-121, 160-214; NMP
30-59; LID 122-159) at least 75% (the rigid matcher of before: 54%, with
NMP 11% and LID 2%).  Prints the per-domain shares.
Prints "N passed, N failed"; exits non-zero on failure.
"""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oracle import check, report, data, MOLMORPH  # noqa: E402


def domain(n):
    if 30 <= n <= 59:
        return "NMP"
    if 122 <= n <= 159:
        return "LID"
    return "CORE"


def residues_in_our_order(path, tmp):
    """Residue number of each of our spheres, by coordinates in gemmi."""
    by_xyz = {}
    st = gemmi.read_structure(path)
    for ch in st[0]:
        for res in ch:
            for at in res:
                by_xyz[(round(at.pos.x, 3), round(at.pos.y, 3), round(at.pos.z, 3))] = res.seqid.num
    out = os.path.join(tmp, "s.xyzr")
    p = subprocess.run([MOLMORPH, "spheres", path, "-o", out], capture_output=True)
    check(p.returncode == 0, "molmorph spheres %s" % path)
    keys = [tuple(round(float(v), 3) for v in l.split()[:3]) for l in open(out) if l.strip()]
    check(all(k in by_xyz for k in keys), "%s: every sphere is an atom of the file" % path)
    return [by_xyz.get(k) for k in keys]


def one(a, b, tmp):
    ra, rb = residues_in_our_order(a, tmp), residues_in_our_order(b, tmp)
    rep = os.path.join(tmp, "r.json")
    p = subprocess.run([MOLMORPH, "morph", a, b, "--match", "shape", "--frames", "2", "-q",
                        "-o", os.path.join(tmp, "m.pdb"), "--report", rep, "--no-timing"],
                       capture_output=True)
    if not check(p.returncode == 0, "morph %s %s: %s" % (a, b, p.stderr.decode()[-300:])):
        return
    r = json.load(open(rep))
    pairs = r["pairs"]
    tot, ok = {}, {}
    for i, j in pairs:
        d = domain(ra[i])
        tot[d] = tot.get(d, 0) + 1
        ok[d] = ok.get(d, 0) + (ra[i] == rb[j])
    share = sum(ok.values()) / len(pairs)
    per = {d: ok[d] / tot[d] for d in tot}
    name = "%s -> %s" % (os.path.basename(a), os.path.basename(b))
    print("%s: %d pairs, %.1f%% in the same residue (%s)" % (
        name, len(pairs), 100 * share,
        ", ".join("%s %.1f%%" % (d, 100 * per[d]) for d in ("CORE", "NMP", "LID"))))
    check(share >= 0.90, "%s: %.1f%% of the pairs in the same residue, want >= 90%%" % (name, 100 * share))
    for d in ("CORE", "NMP", "LID"):
        check(per.get(d, 0) >= 0.75, "%s: %s %.1f%% in the same residue, want >= 75%%" % (name, d, 100 * per.get(d, 0)))
    parts(name, r, len(ra), share)


def parts(name, r, na, share):
    """The report's per-domain shares: the parts cover A's spheres and the
    pairs, their same-residue shares add up to ours (gemmi's residues), each
    angle is its rotation's (numpy), and AdK's LID and NMP move against the
    core."""
    sd = r["match"].get("shape_domains")
    if not check(isinstance(sd, list) and len(sd) >= 1, "%s: match.shape_domains listed" % name):
        return
    for k, p in enumerate(sd):
        rot = np.array(p["rotation"])
        ang = np.degrees(np.arccos(np.clip((np.trace(rot) - 1) / 2, -1, 1)))
        print("  shape domain %d: %d atoms, %d pairs, %.1f deg (%.1f against the core), %.1f%% same residue"
              % (k, p["atoms"], p["pairs"], p["angle"], p["angle_core"], 100 * p["same_residue"]))
        check(abs(ang - p["angle"]) < 0.01, "%s: domain %d angle %.3f is its rotation's %.3f" % (name, k, p["angle"], ang))
    check(sum(p["atoms"] for p in sd) == na, "%s: the domains hold all %d of A's spheres" % (name, na))
    check(sum(p["pairs"] for p in sd) == len(r["pairs"]), "%s: the domains hold every pair" % name)
    mixed = sum(p["pairs"] * p["same_residue"] for p in sd) / len(r["pairs"])
    check(abs(mixed - share) < 1e-6, "%s: the domains' same-residue shares add up to %.4f, ours %.4f" % (name, mixed, share))
    check(sd[0]["angle_core"] == 0 and sum(1 for p in sd[1:] if p["angle_core"] > 20) >= 2,
          "%s: two domains move by more than 20 deg against the core" % name)


def main():
    closed, opened = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    with tempfile.TemporaryDirectory() as tmp:
        one(closed, opened, tmp)
        one(opened, closed, tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
