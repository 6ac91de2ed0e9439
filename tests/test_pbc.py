"""Periodic boundaries against MDAnalysis: a solvated AdK (the protein of
tests/data plus waters on a grid) is moved so that it straddles the box and
wrapped atom by atom into the box (MDAnalysis' wrap, as `gmx trjconv -pbc
atom` leaves frames).  molmorph must make it whole again: β0 = 1 and the
Betti numbers of the unwrapped reference, coordinates equal to MDAnalysis'
unwrap (bonds guessed under the box) and to the reference moved by one
lattice vector; --no-unwrap gives the broken answer (β0 > 1).  In an
orthorhombic and a triclinic (rhombic dodecahedron) box, for a PDB with
CRYST1 and for a DCD with a box per frame (MDAnalysis' DCDWriter).  Without
a box, the stretched bonds are named in one warning."""
import json
import os
import re
import subprocess
import sys
import tempfile
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.coordinates.DCD import DCDWriter  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402
from oracle import check, report, data, shared, skipped, MOLMORPH  # noqa: E402


def run(*args):
    return subprocess.run([MOLMORPH, *args], capture_output=True, text=True)


def solvated(box_len):
    """AdK centred in a cube of box_len Å plus TIP3-like waters on a 3.1 Å
    grid, none within 2.6 Å of the protein: (universe, protein atom count)."""
    prot = mda.Universe(data("adk/adk_closed.pdb"))
    pos = prot.atoms.positions.astype(np.float64)
    pos += box_len / 2 - pos.mean(axis=0)
    grid = np.arange(1.0, box_len - 1.0, 3.1)
    g = np.array(np.meshgrid(grid, grid, grid, indexing="ij")).reshape(3, -1).T
    near = cKDTree(pos).query_ball_point(g, 2.6)
    ow = g[np.array([len(n) == 0 for n in near])]
    hoh = np.array([[0, 0, 0], [0.9572, 0, 0], [0.9572 * np.cos(np.radians(104.52)),
                                               0.9572 * np.sin(np.radians(104.52)), 0]])
    wat = (ow[:, None, :] + hoh[None, :, :]).reshape(-1, 3)
    nw = len(ow)
    water = mda.Universe.empty(3 * nw, n_residues=nw, atom_resindex=np.repeat(np.arange(nw), 3),
                               trajectory=True)
    water.add_TopologyAttr("name", ["OW", "HW1", "HW2"] * nw)
    water.add_TopologyAttr("type", ["O", "H", "H"] * nw)
    water.add_TopologyAttr("elements", ["O", "H", "H"] * nw)
    water.add_TopologyAttr("resname", ["HOH"] * nw)
    water.add_TopologyAttr("resid", (np.arange(nw) % 9999) + 1)
    water.add_TopologyAttr("chainIDs", ["W"] * (3 * nw))
    water.add_TopologyAttr("segid", ["W"])
    water.atoms.positions = wat
    prot.atoms.positions = pos
    u = mda.Merge(prot.atoms, water.atoms)
    return u, prot.atoms.n_atoms


def write_pdb(path, names, resnames, resids, chains, segids, elems, xyz, cell):
    """Our own fixed-column PDB (CRYST1 when cell is not None)."""
    with open(path, "w") as f:
        if cell is not None:
            f.write("CRYST1%9.3f%9.3f%9.3f%7.2f%7.2f%7.2f P 1           1\n" % tuple(cell))
        for i, (n, rn, ri, ch, sg, el, x) in enumerate(zip(names, resnames, resids, chains, segids,
                                                           elems, xyz)):
            nm = n if len(n) == 4 else " " + n
            f.write("ATOM  %5d %-4s %-4s%1s%4d    %8.3f%8.3f%8.3f  1.00  0.00      %-4s%2s\n"
                    % ((i + 1) % 100000, nm, rn, ch, ri % 10000, x[0], x[1], x[2], sg, el))
        f.write("END\n")


def atoms_of(u):
    a = u.atoms
    chains = [c if c.strip() else " " for c in a.chainIDs] if hasattr(a, "chainIDs") else [" "] * a.n_atoms
    elems = [t[:1].upper() for t in a.types]
    return a.names, a.resnames, a.resids, chains, a.segids, elems


def voids(path, *extra):
    p = run("voids", path, "--json", *extra)
    if p.returncode:
        print(p.stderr, file=sys.stderr)
        return None, p.stderr
    return json.loads(p.stdout), p.stderr


def read_pdb_xyz(path):
    xyz = []
    with open(path) as f:
        for line in f:
            if line.startswith(("ATOM", "HETATM")) and line[17:20] != "VOI":
                xyz.append([float(line[30:38]), float(line[38:46]), float(line[46:54])])
    return np.array(xyz)


def lattice_steps(delta, cell):
    """delta in units of the box vectors (MDAnalysis' triclinic_vectors)."""
    h = mda.lib.mdamath.triclinic_vectors(cell)
    return delta @ np.linalg.inv(h)


def case(tmp, name, cell, corner):
    """The solvated system moved so that the protein's centre is at corner,
    wrapped into cell; checks molmorph against the reference and MDAnalysis."""
    u, nprot = solvated(64.0)
    u.dimensions = np.array(cell, dtype=np.float32)
    u.atoms.positions = u.atoms.positions - u.atoms[:nprot].positions.mean(axis=0) + corner
    ref = u.atoms.positions.astype(np.float64).copy()
    u.atoms.wrap(compound="atoms")
    wrapped = u.atoms.positions.astype(np.float64).copy()
    meta = atoms_of(u)
    refpath, broken = os.path.join(tmp, name + "_ref.pdb"), os.path.join(tmp, name + ".pdb")
    write_pdb(refpath, *meta, ref, None)
    write_pdb(broken, *meta, wrapped, cell)
    moved = np.abs(wrapped[:nprot] - ref[:nprot]).max(axis=1) > 1e-3
    check(moved.any() and not moved.all(), f"{name}: the fixture cuts the protein")

    want, _ = voids(refpath)
    got, err = voids(broken)
    raw, _ = voids(broken, "--no-unwrap")
    if not (want and got and raw):
        check(False, f"{name}: voids runs")
        return broken, wrapped, meta
    check(want["betti"][0] == 1, f"{name}: the reference is one component ({want['betti']})")
    check(got["betti"] == want["betti"], f"{name}: unwrapped Betti {got['betti']} == reference {want['betti']}")
    check(len(got["voids"]) == len(want["voids"]), f"{name}: void count")
    check(raw["betti"][0] > 1, f"{name}: --no-unwrap gives the broken answer (β0 = {raw['betti'][0]})")
    un = got.get("unwrapped", {})
    check(un.get("molecules", 0) >= 1 and un.get("atoms", 0) > 0, f"{name}: JSON reports unwrapping: {un}")
    check("unwrapped" not in raw, f"{name}: --no-unwrap reports none")
    check(re.search(r"note: .*made \d+ molecules? whole across the periodic box \(\d+ atoms moved",
                    err) is not None, f"{name}: the note on stderr: {err!r}")
    check(err.count("whole across") == 1, f"{name}: one note")

    # Our coordinates, all atoms: the PDB voids writes with water and H kept.
    out = os.path.join(tmp, name + "_out.pdb")
    p = run("voids", broken, "--keep-water", "--keep-hydrogens", "--pdb", out, "-q")
    ours = read_pdb_xyz(out)[: len(ref)] if p.returncode == 0 else np.zeros((0, 3))
    again = os.path.join(tmp, name + "_again.pdb")
    run("voids", broken, "--keep-water", "--keep-hydrogens", "--pdb", again, "-q")
    check(open(out, "rb").read() == open(again, "rb").read(), f"{name}: byte-identical run to run")
    check(ours.shape == ref.shape, f"{name}: all atoms written")
    if ours.shape != ref.shape:
        return broken, wrapped, meta
    # Each protein atom is the reference plus one and the same lattice vector.
    steps = lattice_steps(ours[:nprot] - ref[:nprot], u.dimensions)
    check(np.abs(steps - np.round(steps)).max() < 1e-3, f"{name}: moved by lattice vectors")
    check(len({tuple(s) for s in np.round(steps).astype(int)}) == 1,
          f"{name}: the protein moved as one piece")
    # MDAnalysis' unwrap with bonds guessed under the box.
    v = mda.Universe(broken, guess_bonds=True)
    v.atoms.unwrap(compound="fragments", reference=None)
    mda_xyz = v.atoms.positions.astype(np.float64)
    d = np.abs(mda_xyz - ours).max()
    check(d < 2e-3, f"{name}: MDAnalysis' unwrap agrees (max |Δ| {d:.4f} Å)")
    return broken, wrapped, meta


def dcd_case(tmp, broken, cell):
    """Three frames, each the system wrapped at another offset, with the
    box per frame: track gives β0 = 1 in every frame, and > 1 without
    unwrapping."""
    u = mda.Universe(broken)
    dcd = os.path.join(tmp, "wrapped.dcd")
    base = u.atoms.positions.copy()
    with DCDWriter(dcd, u.atoms.n_atoms) as w:
        for off in ([0, 0, 0], [7.0, -5.0, 11.0], [-13.0, 3.0, 2.0]):
            u.atoms.positions = base + np.array(off, dtype=np.float32)
            u.dimensions = np.array(cell, dtype=np.float32)
            u.atoms.wrap(compound="atoms")
            w.write(u.atoms)
    p = run("track", dcd, "--top", broken, "--json")
    q = run("track", dcd, "--top", broken, "--json", "--no-unwrap")
    if p.returncode or q.returncode:
        check(False, f"track runs: {p.stderr} {q.stderr}")
        return
    got, raw = json.loads(p.stdout), json.loads(q.stdout)
    check([f["betti"][0] for f in got["frames"]] == [1, 1, 1],
          f"DCD: β0 = 1 in every frame ({[f['betti'] for f in got['frames']]})")
    check(all(f["betti"][0] > 1 for f in raw["frames"]),
          f"DCD --no-unwrap: broken frames ({[f['betti'][0] for f in raw['frames']]})")
    check(got.get("unwrapped", {}).get("frames") == 3, f"DCD: 3 frames unwrapped ({got.get('unwrapped')})")
    check(p.stderr.count("whole across") == 1, f"DCD: one note: {p.stderr!r}")


def stretched_case(tmp, wrapped, meta):
    """The broken frame without its CRYST1: one warning that counts the
    stretched bonds and names the first, as numpy finds them."""
    path = os.path.join(tmp, "nobox.pdb")
    write_pdb(path, *meta, wrapped, None)
    _, err = voids(path)
    names, resnames, resids, chains = meta[0], meta[1], meta[2], meta[3]
    where = {}
    for i, (n, r) in enumerate(zip(names, resids)):
        if resnames[i] != "HOH":
            where.setdefault((r, n), i)
    found = []
    res = sorted({r for r, _ in where})
    for r in res:
        for a, b in (("N", "CA"), ("CA", "C"), ("C", "O"), ("CA", "CB")):
            if (r, a) in where and (r, b) in where:
                if np.linalg.norm(wrapped[where[(r, a)]] - wrapped[where[(r, b)]]) > 4.0:
                    found.append((r, a, r, b))
        if r + 1 in res:
            for a, b, lim in (("CA", "CA", 4.2), ("C", "N", 4.0)):
                if (r, a) in where and (r + 1, b) in where:
                    if np.linalg.norm(wrapped[where[(r, a)]] - wrapped[where[(r + 1, b)]]) > lim:
                        found.append((r, a, r + 1, b))
    check(err.count("stretched past 4 Å") == 1, f"one stretched-bond warning: {err!r}")
    m = re.search(r"(\d+) bonds? stretched past 4 Å \((.*?)\) and no periodic box", err)
    check(m is not None and int(m.group(1)) == len(found),
          f"count {m.group(1) if m else None} == numpy's {len(found)}")
    if found and m:
        r1, a, r2, b = found[0]
        want = f":{resnames[where[(r1, a)]]}{r1}:{a}–"
        check(want in m.group(2) and f":{resnames[where[(r2, b)]]}{r2}:{b} " in m.group(2),
              f"first named bond {found[0]} in {m.group(2)!r}")
        check(m.group(2).count("–") <= 3, "at most three named")
    q = run("voids", path, "--json", "-q")
    check(q.returncode == 0 and q.stderr == "", "-q silences it")


def morph_case(tmp):
    """morph reads both inputs unwrapped: the reference against its broken
    copy is a rigid RMSD of 0, and the report says which side was made
    whole; without unwrapping the pieces do not superpose."""
    ref, broken = os.path.join(tmp, "ortho_ref.pdb"), os.path.join(tmp, "ortho.pdb")
    rep = os.path.join(tmp, "r.json")
    out = os.path.join(tmp, "m.pdb")
    p = run("morph", ref, broken, "--frames", "2", "-o", out, "--report", rep, "--no-timing")
    rmsd = re.search(r"RMSD ([0-9.]+) Å", p.stderr)
    check(p.returncode == 0 and rmsd and float(rmsd.group(1)) < 0.01, f"morph: rigid RMSD 0: {p.stderr!r}")
    if p.returncode == 0:
        un = json.load(open(rep)).get("unwrapped", {})
        check(un.get("a", {}).get("molecules") == 0 and un.get("b", {}).get("molecules", 0) >= 1,
              f"morph report: B made whole ({un})")
    q = run("morph", ref, broken, "--frames", "2", "-o", out, "--no-unwrap")
    rmsd = re.search(r"RMSD ([0-9.]+) Å", q.stderr)
    check(q.returncode != 0 or (rmsd and float(rmsd.group(1)) > 1), f"morph --no-unwrap: broken ({q.stderr!r})")


def gromacs_case(tmp):
    """The real GROMACS system (cobrotoxin in water with 19 ions, whole in
    its XTC): its three frames moved to straddle a corner and wrapped atom by
    atom into each frame's box, as a DCD with the box per frame (MDAnalysis'
    writer), give the Betti numbers of the same frames made whole by
    MDAnalysis' unwrap (which leaves the ions where the wrap put them, as we
    do), and broken ones with --no-unwrap."""
    top, xtc = shared("gromacs/cobrotoxin.pdb"), shared("gromacs/cobrotoxin.xtc")
    if not top or not xtc:
        skipped("a wrapped GROMACS trajectory")
        return
    u = mda.Universe(top, xtc)
    prot = u.select_atoms("protein")
    ref_dcd, wrapped_dcd = os.path.join(tmp, "cobro_ref.dcd"), os.path.join(tmp, "cobro.dcd")
    with DCDWriter(wrapped_dcd, u.atoms.n_atoms) as ww:
        for ts in u.trajectory:
            u.atoms.positions = u.atoms.positions - prot.positions.mean(axis=0) + np.float32(1.5)
            u.atoms.wrap(compound="atoms")
            ww.write(u.atoms)
    # Atoms whose type MDAnalysis cannot guess (the ions) bond to nothing.
    v = mda.Universe(top, wrapped_dcd, guess_bonds=True, vdwradii={"DUMMY": 0.1})
    with DCDWriter(ref_dcd, v.atoms.n_atoms) as wr:
        for ts in v.trajectory:
            v.atoms.unwrap(compound="fragments", reference=None)
            wr.write(v.atoms)
    p = run("track", ref_dcd, "--top", top, "--json", "-q")
    q = run("track", wrapped_dcd, "--top", top, "--json")
    r = run("track", wrapped_dcd, "--top", top, "--json", "--no-unwrap", "-q")
    if p.returncode or q.returncode or r.returncode:
        check(False, f"cobrotoxin: track runs: {p.stderr} {q.stderr} {r.stderr}")
        return
    want = [f["betti"] for f in json.loads(p.stdout)["frames"]]
    got = [f["betti"] for f in json.loads(q.stdout)["frames"]]
    raw = [f["betti"][0] for f in json.loads(r.stdout)["frames"]]
    check(got == want, f"cobrotoxin: unwrapped Betti {got} == reference {want}")
    check(all(a > w[0] for a, w in zip(raw, want)), f"cobrotoxin --no-unwrap: broken {raw} vs {want}")
    check(q.stderr.count("whole across the periodic box in 3 frames") == 1, f"cobrotoxin note: {q.stderr!r}")
    # Frame 3's spheres sit on MDAnalysis' unwrapped atoms.
    sp = run("spheres", wrapped_dcd, "--top", top, "--frame", "3", "-q")
    ours = np.loadtxt(sp.stdout.splitlines(), ndmin=2)[:, :3] if sp.returncode == 0 else np.zeros((0, 3))
    v.trajectory[2]
    v.atoms.unwrap(compound="fragments", reference=None)
    d = cKDTree(v.atoms.positions).query(ours)[0] if len(ours) else np.array([1.0])
    check(len(ours) > 450 and d.max() < 2e-3,
          f"cobrotoxin: our {len(ours)} spheres on MDAnalysis' unwrapped atoms (max {d.max():.4f} Å)")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        ortho = [64.0, 64.0, 64.0, 90.0, 90.0, 90.0]
        broken, wrapped, meta = case(tmp, "ortho", ortho, np.array([0.0, 0.0, 0.0]))
        case(tmp, "dodecahedron", [80.0, 80.0, 80.0, 60.0, 60.0, 90.0], np.array([2.0, 3.0, 1.0]))
        dcd_case(tmp, broken, ortho)
        morph_case(tmp)
        gromacs_case(tmp)
        stretched_case(tmp, wrapped, meta)
        # A crystal structure's CRYST1 changes nothing, and says nothing.
        for rel in ("pdb/1ATP.pdb", "chk1/5opb.pdb", "adk/adk_open.pdb"):
            p = run("voids", data(rel), "--json")
            q = run("voids", data(rel), "--json", "--no-unwrap")
            check(p.returncode == 0 and p.stdout == q.stdout, f"{rel}: unwrapping changes nothing")
            check("whole across" not in p.stderr and "stretched" not in p.stderr,
                  f"{rel}: no note: {p.stderr!r}")
    return report()


if __name__ == "__main__":
    sys.exit(main())
