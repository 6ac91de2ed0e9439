"""What `molmorph track` tells a reader (issue 12): on adk_dims.dcd at the
default probe (1.4 Å) the text with --top 5 fits one screen and opens with
a cavity present in at least half of the frames, each figure recomputed
from the JSON report's frames; the lineage DOT has the JSON families'
edges; the --pdb pseudo-atoms (read with gemmi) have one model per frame
and no track parked at (0, 0, 0)."""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

from oracle import MOLMORPH, check, data, report, shared, skipped


def test_report():
    dcd = shared("adk/adk_dims.dcd")
    if not dcd:
        return skipped("adk_dims.dcd (../shared/data) absent")
    import gemmi
    args = [dcd, "--top", data("adk/adk_closed.pdb"), "-q"]
    with tempfile.TemporaryDirectory() as tmp:
        txt = subprocess.run([MOLMORPH, "track"] + args + ["--top", "5"], capture_output=True,
                             text=True, check=True).stdout.splitlines()
        j, dot, pdb = (os.path.join(tmp, n) for n in ("t.json", "t.dot", "t.pdb"))
        subprocess.run([MOLMORPH, "track"] + args + ["-o", j, "--lineage", dot, "--pdb", pdb],
                       check=True)
        rep = json.load(open(j))
        check(len(txt) <= 40, f"--top 5 text fits one screen: {len(txt)} lines")
        check(txt[0].startswith("cavities that hold a 1.4 Å probe"), f"says what: {txt[0][:50]}")
        pct = [int(m) for m in re.findall(r"present in (\d+)% of frames", "\n".join(txt))]
        # Presence x volume x persistence: the first cavity is there most of
        # the time, a deep void open in a few frames may come next.
        check(len(pct) == 5 and pct[0] >= 50,
              f"the first cavity is present in >= half the frames: {pct}")
        sigs = [f["significance"] for f in sorted(rep["families"], key=lambda f: f["rank"])]
        check(sigs == sorted(sigs, reverse=True), "families are ranked by significance")
        # The first paragraph's presence from the JSON: frames with a void
        # of a track of its family.
        fam = {t["id"]: t["family"] for t in rep["tracks"]}
        first = next(l for l in txt if l.startswith("void 1 "))
        n_tracks = int(re.search(r"family of (\d+) track", first).group(1))
        sizes = {}
        for f in fam.values():
            sizes[f] = sizes.get(f, 0) + 1
        cands = [f for f, s in sizes.items() if s == n_tracks]
        present = {f: sum(any(fam[v["track"]] == f for v in fr["voids"]) for fr in rep["frames"])
                   for f in cands}
        m = int(re.search(r"\((\d+) of \d+\)", first).group(1))
        check(m in present.values(), f"void 1's {m} frames recomputed from the JSON: {present}")
        edges = sum(len(f["edges"]) for f in rep["families"])
        dot_edges = sum(" -> " in l for l in open(dot))
        check(edges == dot_edges and edges > 0, f"DOT edges {dot_edges} = JSON family edges {edges}")
        st = gemmi.read_structure(pdb)
        check(len(st) == rep["frames_count"], f"one model per frame: {len(st)}")
        at0 = sum(1 for mdl in st for ch in mdl for r in ch for a in r
                  if a.pos.x == 0 and a.pos.y == 0 and a.pos.z == 0)
        check(at0 == 0, f"no pseudo-atom at (0, 0, 0): {at0}")


def test_pdb_radii():
    """track --pdb on two structures: each present pseudo-atom sits at a void
    that `voids` finds in that structure, and its radius (B-factor, two
    decimals) is that of the sphere of the void's molecular-surface volume."""
    import gemmi
    srcs = [data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")]
    if not all(srcs):
        return skipped("adk_closed/adk_open absent")
    with tempfile.TemporaryDirectory() as tmp:
        pdb = os.path.join(tmp, "t.pdb")
        subprocess.run([MOLMORPH, "track"] + srcs + ["-q", "-o", os.path.join(tmp, "t.json"),
                                                     "--pdb", pdb], check=True)
        st = gemmi.read_structure(pdb)
        bad, n = [], 0
        for k, src in enumerate(srcs):
            vs = json.loads(subprocess.run([MOLMORPH, "voids", src, "--json", "-q"],
                                           capture_output=True, check=True).stdout)["voids"]
            for a in (c.atom for c in st[k].all() if c.residue.name == "VOI" and c.atom.occ > 0):
                near = [v for v in vs if max(abs(a.pos.x - v["center"][0]), abs(a.pos.y - v["center"][1]),
                                             abs(a.pos.z - v["center"][2])) < 0.0011]
                want = (3 * near[0]["ms_volume"] / (4 * math.pi)) ** (1 / 3) if near else -1
                n += 1
                if abs(a.b_iso - want) > 0.0051:
                    bad.append((k, a.b_iso, want))
        check(n > 0 and not bad, f"{n} track pseudo-atoms: radius = (3 V_ms / 4 pi)^(1/3) of the "
              f"void at their place (off: {bad[:3]})")


if __name__ == "__main__":
    test_pdb_radii()
    test_report()
    sys.exit(report())
