"""The chemistry of morph frames, judged by geometry written here in numpy
(gemmi only reads the PDB): AdK closed -> open by names, 50 frames.  The
oracle infers bonds from distances at frame 1, angles and 1-4 neighbours
from the bond graph, and measures in every frame: non-bonded heavy-atom
pairs beyond 1-4 under 2.2 Å, mean bond-angle deviation beyond the two
ends' values, tau (N-CA-C) outside 111.2 +- 8.1 where both ends are inside,
omega's deviation from planar beyond the ends', CA chirality against
frame 1, CA-CA breaks over 4.2 Å.  The same is computed for plain linear
interpolation between the end frames after a Kabsch fit on all atoms (the
baseline).  Targets: the issue's, in every frame, and no row worse than
linear's.  Also: the report's per-frame rows agree with the oracle's, and
AdK -> 1ATP warns that the inputs look unrelated."""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
import numpy as np
from scipy.spatial import cKDTree
from oracle import check, report, data, shared, HAVE_SHARED, MOLMORPH  # noqa: E402

COVALENT = {"C": 0.76, "N": 0.71, "O": 0.66, "S": 1.05, "SE": 1.20, "P": 1.07}


def frames(path):
    st = gemmi.read_structure(path)
    atoms = [(ch.name, r.seqid.num, r.name, a.name, a.element.name.upper())
             for ch in st[0] for r in ch for a in r]
    xyz = np.array([[a.pos.tolist() for ch in m for r in ch for a in r] for m in st])
    return atoms, xyz


def topology(atoms, x0):
    rad = np.array([COVALENT.get(a[4], 0.77) for a in atoms])
    tree = cKDTree(x0)
    bonds = [(i, j) for i, j in tree.query_pairs(2.4)
             if np.linalg.norm(x0[i] - x0[j]) < rad[i] + rad[j] + 0.45]
    nb = [set() for _ in atoms]
    for i, j in bonds:
        nb[i].add(j)
        nb[j].add(i)
    angles = [(i, j, k) for j in range(len(atoms)) for i in nb[j] for k in nb[j] if i < k]
    near = [set() for _ in atoms]  # within three bonds
    for s in range(len(atoms)):
        front = {s}
        for _ in range(3):
            front = {v for u in front for v in nb[u]} - {s}
            near[s] |= front
    return bonds, nb, angles, near


def residues(atoms):
    by = {}
    for k, a in enumerate(atoms):
        by.setdefault((a[0], a[1]), {})[a[3]] = k
    return [by[key] for key in sorted(by, key=lambda c: (c[0], c[1]))]


def angle(x, i, j, k):
    u, v = x[..., i, :] - x[..., j, :], x[..., k, :] - x[..., j, :]
    c = (u * v).sum(-1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


def dihedral(p0, p1, p2, p3):
    b0, b1, b2 = p0 - p1, p2 - p1, p3 - p2
    b1 = b1 / np.linalg.norm(b1)
    v, w = b0 - np.dot(b0, b1) * b1, b2 - np.dot(b2, b1) * b1
    return np.degrees(np.arctan2(np.dot(np.cross(b1, v), w), np.dot(v, w)))


def off_planar(w):
    a = abs(w)
    return 180 - a if a > 90 else a


def quality(x, top, res, atoms):
    """Per frame: a dict of the rows the issue names."""
    bonds, nb, angles, near = top
    ang = np.array(angles)
    th = angle(x, ang[:, 0], ang[:, 1], ang[:, 2])          # frames x angles
    lo, hi = np.minimum(th[0], th[-1]), np.maximum(th[0], th[-1])
    dev = np.maximum(0, np.maximum(th - hi, lo - th))
    tau_idx = [m for m, (i, j, k) in enumerate(angles) if atoms[j][3] == "CA"
               and {atoms[i][3], atoms[k][3]} == {"N", "C"} and atoms[i][1] == atoms[j][1] == atoms[k][1]]
    peptides = []
    for r0, r1 in zip(res, res[1:]):
        if all(n in r0 for n in ("CA", "C")) and all(n in r1 for n in ("N", "CA")) \
                and r1["N"] in nb[r0["C"]]:
            peptides.append((r0["CA"], r0["C"], r1["N"], r1["CA"]))
    chiral = [(r["CA"], r["N"], r["C"], r["CB"]) for r in res if all(n in r for n in ("CA", "N", "C", "CB"))]
    cas = [(r0["CA"], r1["CA"]) for r0, r1 in zip(res, res[1:]) if "CA" in r0 and "CA" in r1
           and atoms[r0["CA"]][0] == atoms[r1["CA"]][0]]
    om = np.array([[off_planar(dihedral(*f[list(p)])) for p in peptides] for f in x])
    om_beyond = np.maximum(0, om - np.maximum(om[0], om[-1]))

    def vol(f, q):
        e = f[list(q[1:])] - f[q[0]]
        return np.dot(e[0], np.cross(e[1], e[2]))
    sign0 = np.array([vol(x[0], q) > 0 for q in chiral])
    rows = []
    for f in range(len(x)):
        tree = cKDTree(x[f])
        clash = [(i, j) for i, j in tree.query_pairs(2.2) if j not in near[i]]
        t = th[f, tau_idx]
        t0, t1 = th[0, tau_idx], th[-1, tau_idx]
        inside = lambda v: (v >= 111.2 - 8.1) & (v <= 111.2 + 8.1)  # noqa: E731
        rows.append({
            "clashes": len(clash),
            "angle_mean_deviation": float(dev[f].mean()),
            "tau_outliers": int((~inside(t) & inside(t0) & inside(t1)).sum()),
            "omega_beyond_ends": float(om_beyond[f].max()),
            "chirality_inversions": int((np.array([vol(x[f], q) > 0 for q in chiral]) != sign0).sum()),
            "ca_breaks": int(sum(np.linalg.norm(x[f, i] - x[f, j]) > 4.2 for i, j in cas)),
        })
    return rows


def kabsch(p, q):
    """q fitted onto p (all atoms)."""
    pc, qc = p.mean(0), q.mean(0)
    u, _, vt = np.linalg.svd((q - qc).T @ (p - pc))
    d = np.sign(np.linalg.det(u @ vt))
    r = u @ np.diag([1, 1, d]) @ vt
    return (q - qc) @ r + pc


def linear(x):
    a, b = x[0], kabsch(x[0], x[-1])
    t = np.linspace(0, 1, len(x))[:, None, None]
    return (1 - t) * a + t * b


ROWS = ("clashes", "angle_mean_deviation", "tau_outliers", "omega_beyond_ends",
        "chirality_inversions", "ca_breaks")


def test_adk_quality():
    with tempfile.TemporaryDirectory() as tmp:
        out, rep = os.path.join(tmp, "m.pdb"), os.path.join(tmp, "r.json")
        cmd = [MOLMORPH, "morph", data("adk/adk_closed.pdb"), data("adk/adk_open.pdb"),
               "--frames", "50", "-o", out, "--report", rep, "--no-timing"]
        p = subprocess.run(cmd, capture_output=True, text=True)
        check(p.returncode == 0, f"morph runs: {p.stderr[-300:]}")
        if p.returncode:
            return
        atoms, x = frames(out)
        r = json.load(open(rep))
    top = topology(atoms, x[0])
    res = residues(atoms)
    ours, lin = quality(x, top, res, atoms), quality(linear(x), top, res, atoms)
    worst = lambda rows, k: max(row[k] for row in rows)  # noqa: E731
    print("  quality (worst frame)   molmorph   linear after fit   [" + " ".join(cmd[1:4]) + " --frames 50]")
    for k in ROWS:
        print(f"  {k:24s} {worst(ours, k):9.3f} {worst(lin, k):9.3f}")
    check(worst(ours, "clashes") == 0, "no non-bonded heavy pair < 2.2 Å in any frame")
    check(worst(ours, "angle_mean_deviation") <= 1.0, "mean bond-angle deviation <= 1° in every frame")
    check(worst(ours, "tau_outliers") == 0, "no new tau outlier in any frame")
    check(worst(ours, "omega_beyond_ends") <= 20, "omega within 20° of the ends' range")
    check(worst(ours, "chirality_inversions") == 0, "no CA chirality inversion")
    check(worst(ours, "ca_breaks") == 0, "no CA-CA break")
    for k in ROWS:
        check(worst(ours, k) <= worst(lin, k), f"{k}: morph no worse than linear")
    check(worst(lin, "clashes") > 0 and worst(lin, "angle_mean_deviation") > 2,
          "the linear baseline does show the defects (the test can fail)")
    rows = r["quality"]["morph"]["frames"]
    check(len(rows) == 50, "the report has a quality row per frame")
    check(all(rows[f]["clashes"] == ours[f]["clashes"] for f in range(50)),
          "report's clash counts agree with the oracle's")
    diff = max(abs(rows[f]["angle_mean_deviation"] - ours[f]["angle_mean_deviation"]) for f in range(50))
    check(diff < 0.05, f"report's mean angle deviation within 0.05° of the oracle's ({diff:.4f})")
    check(all(rows[f]["chirality_inversions"] == ours[f]["chirality_inversions"] for f in range(50)),
          "report's chirality inversions agree")
    check(np.allclose(x[0], x[0]) and r["quality"]["linear"]["worst"]["clashes"] > 0,
          "the report's linear baseline has clashes too")


def test_unrelated_warning():
    if not HAVE_SHARED:
        return
    with tempfile.TemporaryDirectory() as tmp:
        p = subprocess.run([MOLMORPH, "morph", data("adk/adk_closed.pdb"), shared("pdb/1ATP.pdb"),
                            "--frames", "3", "-o", os.path.join(tmp, "m.pdb")],
                           capture_output=True, text=True)
        q = subprocess.run([MOLMORPH, "morph", data("adk/adk_closed.pdb"), data("adk/adk_open.pdb"),
                            "--frames", "3", "-o", os.path.join(tmp, "n.pdb")],
                           capture_output=True, text=True)
    check(p.returncode == 0 and "look unrelated" in p.stderr, "AdK -> 1ATP warns: unrelated")
    check(q.returncode == 0 and "look unrelated" not in q.stderr, "AdK closed -> open does not warn")


def test_chk1_ligand():
    """3ot3 has ligand 22K, 5opb A1N and two CL: 22K rides along in every
    frame (moved with its pocket), A1N and the ions are named unmatched."""
    with tempfile.TemporaryDirectory() as tmp:
        out, rep = os.path.join(tmp, "m.pdb"), os.path.join(tmp, "r.json")
        p = subprocess.run([MOLMORPH, "morph", data("chk1/3ot3.pdb.gz"), data("chk1/5opb.pdb.gz"),
                            "--frames", "10", "-o", out, "--report", rep, "-q"],
                           capture_output=True, text=True)
        check(p.returncode == 0, f"CHK1 morph runs: {p.stderr[-200:]}")
        if p.returncode:
            return
        st = gemmi.read_structure(out)
        r = json.load(open(rep))
    ref = gemmi.read_structure(data("chk1/3ot3.pdb.gz"))
    lig0 = {a.name: np.array(a.pos.tolist()) for ch in ref[0] for res in ch if res.name == "22K"
            for a in res}
    counts = [sum(len(res) for ch in m for res in ch if res.name == "22K") for m in st]
    check(len(counts) == 10 and all(c == len(lig0) == 24 for c in counts),
          f"22K's 24 atoms in every frame: {counts}")
    first = {a.name: np.array(a.pos.tolist()) for ch in st[0] for res in ch if res.name == "22K"
             for a in res}
    check(all(np.allclose(first[k], lig0[k], atol=1e-3) for k in lig0), "frame 1 has 22K where 3ot3 has it")
    # rigid: the ligand's internal distances are the same in every frame
    names = sorted(lig0)
    def dmat(m):
        x = np.array([[a.pos.tolist() for ch in m for res in ch if res.name == "22K" for a in res
                       if a.name == n][0] for n in names])
        return np.linalg.norm(x[:, None] - x[None], axis=-1)
    worst = max(np.abs(dmat(m) - dmat(st[0])).max() for m in st)
    check(worst < 0.2, f"22K keeps its shape (largest change {worst:.3f} Å)")
    ua = {(u["chain"], u["resname"], u["resseq"]): u for u in r["unmatched_residues"]["a"]}
    ub = {(u["chain"], u["resname"], u["resseq"]) for u in r["unmatched_residues"]["b"]}
    check(ua.get(("A", "22K", 1), {}).get("carried") == "rigid", "22K named in A and carried rigidly")
    check(("A", "A1N", 301) in ub and ("A", "CL", 302) in ub, "A1N and CL named unmatched in B")
    check(r["carried_atoms"] == 24, "24 atoms carried")


def test_bfactor_and_memory():
    """--bfactor displacement: every CA's B-factor is |xf(A) - B| with the
    report's transform (numpy here), and the report's per-residue list says
    the same.  Streaming: the peak memory of 500 frames of AdK (20 MB of
    coordinates were they kept) is within 5 MB of that of 20."""
    import resource
    with tempfile.TemporaryDirectory() as tmp:
        out, rep = os.path.join(tmp, "m.pdb"), os.path.join(tmp, "r.json")
        p = subprocess.run([MOLMORPH, "morph", data("adk/adk_closed.pdb"), data("adk/adk_open.pdb"),
                            "--frames", "3", "-o", out, "--report", rep, "--bfactor", "displacement",
                            "-q"], capture_output=True, text=True)
        check(p.returncode == 0, f"--bfactor displacement runs: {p.stderr[-200:]}")
        if p.returncode:
            return
        st = gemmi.read_structure(out)
        r = json.load(open(rep))
        rot = np.array(r["transform"]["rotation"])
        tr = np.array(r["transform"]["translation"])
        ca = lambda m: {res.seqid.num: (np.array(res["CA"][0].pos.tolist()), res["CA"][0].b_iso)  # noqa: E731
                        for ch in m for res in ch if res.find_atom("CA", "*")}
        a, b = ca(st[0]), ca(st[2])
        worst = max(abs(np.linalg.norm(rot @ a[k][0] + tr - b[k][0]) - a[k][1]) for k in a)
        check(worst < 0.01, f"CA B-factor is its displacement after the fit (worst {worst:.4f} Å)")
        rep_d = {d["resseq"]: d["displacement"] for d in r["displacement"]}
        check(all(abs(rep_d[k] - a[k][1]) < 0.01 for k in a), "report's displacement = B-factor")
        check(max(rep_d.values()) > 10 and min(rep_d.values()) < 2, "LID moves far, the CORE little")

        def peak(frames):
            code = ("import resource,subprocess,sys;subprocess.run(sys.argv[1:],check=True);"
                    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
            # AddressSanitizer's quarantine holds freed blocks back (256 MB by
            # default), which would read as growth: no quarantine here.
            env = dict(os.environ)
            env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"),
                                                         "quarantine_size_mb=0"]))
            q = subprocess.run([sys.executable, "-c", code, MOLMORPH, "morph", data("adk/adk_closed.pdb"),
                                data("adk/adk_closed.pdb"), "--frames", str(frames), "-q",
                                "-o", os.path.join(tmp, "s.xyz")], capture_output=True, text=True,
                               env=env)
            return int(q.stdout.split()[-1]) if q.returncode == 0 else None
        small, big = peak(20), peak(500)
        check(small and big and big < small + 5000,
              f"peak memory of 500 frames {big} kB vs 20 frames {small} kB")


if __name__ == "__main__":
    test_bfactor_and_memory()
    test_chk1_ligand()
    test_adk_quality()
    test_unrelated_warning()
    sys.exit(report())
