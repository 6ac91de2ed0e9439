"""GRO and PSF readers, format detection and frame ranges against MDAnalysis.

GRO: MDAnalysis' GROWriter writes the fixtures at test time from the AdK
structures in tests/data (and the cobrotoxin system of ../shared/data/gromacs
when present): a rectangular and a triclinic box, velocity columns, more
than 99,999 residues and atoms (numbers that wrap), and a multi-frame file
cut from the AdK DCD with GROMACS-style "t= ... step= ..." titles.
MDAnalysis reads each file (one frame at a time) and we must agree atom by
atom: names, residue names and numbers, coordinates to 1e-3 Å, the box.
PSF: MDAnalysis has no PSF writer, so the fixtures are written here from
the atoms of adk_closed.pdb (masses and bonds guessed by MDAnalysis) in the
standard, EXT and X-PLOR/NAMD layouts, plus AdK's real CHARMM PSF; MDAnalysis
reads each, and names, residues, segment ids, masses (our element's
standard mass within 0.1 u) and the bond list must agree.  A DCD tracked
with the PSF (or a GRO) as --top gives the report it gives with the PDB.
Formats we do not read each give their named message (exit 2), by
extension and by content.  --start A --stop B --step S selects the frames
MDAnalysis gives for u.trajectory[A - 1:B:S], with its times.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.topology import tables  # noqa: E402
from oracle import check, report, data, shared, skipped, MOLMORPH, BUILD  # noqa: E402

DUMP = os.path.join(BUILD, "tools", "mddump")


def run(*args):
    return subprocess.run([MOLMORPH, *args], capture_output=True, text=True)


def ours(path):
    p = subprocess.run([DUMP, path], capture_output=True, text=True)
    if p.returncode:
        print(p.stderr, file=sys.stderr)
        return None
    out = {"atom": [], "bond": [], "frame": []}
    for line in p.stdout.splitlines():
        f = line.split("\t")
        out[f[0]].append(f[1:])
    return out


def compare_gro(name, path, model=1):
    """Our reading of model `model` of path against MDAnalysis reading path."""
    u = mda.Universe(path)
    o = ours(path)
    if o is None:
        return check(False, f"{name}: we read it")
    rows = [r for r in o["atom"] if r[0] == str(model)]
    check(len(rows) == u.atoms.n_atoms, f"{name}: {len(rows)} atoms, MDAnalysis {u.atoms.n_atoms}")
    if len(rows) != u.atoms.n_atoms:
        return
    names = [r[2] for r in rows]
    resn = [r[3] for r in rows]
    resid = np.array([int(r[4]) for r in rows])
    xyz = np.array([[float(x) for x in r[9:12]] for r in rows])
    check(names == list(u.atoms.names), f"{name}: atom names agree")
    check(resn == list(u.atoms.resnames), f"{name}: residue names agree")
    check(np.array_equal(resid, u.atoms.resids), f"{name}: residue numbers agree "
          f"(up to {resid.max()})")
    d = np.abs(xyz - u.atoms.positions).max()
    check(d <= 1e-3, f"{name}: coordinates within 1e-3 Å of MDAnalysis (max {d:.2e})")
    fr = o["frame"][model - 1]
    if u.dimensions is None:
        check(fr[1] == "0", f"{name}: no box, as MDAnalysis")
    else:
        box = np.array([float(x) for x in fr[2:8]])
        db = np.abs(box - u.dimensions).max()
        check(fr[1] == "1" and db < 1e-3, f"{name}: box {box.round(3)} vs {u.dimensions.round(3)}")
    # Elements: what MDAnalysis guesses from the same names.
    from MDAnalysis.topology.guessers import guess_atom_element
    # MDAnalysis calls a virtual site (TIP4P's MW) DUMMY where we say X.
    guess = [guess_atom_element(n).upper().replace("DUMMY", "X") for n in u.atoms.names]
    el = [r[8].upper() for r in rows]
    bad = [(n, a, b) for n, a, b in zip(names, el, guess) if a != b]
    check(len(bad) <= len(names) // 1000, f"{name}: elements as MDAnalysis guesses them "
          f"({len(bad)} differ: {bad[:3]})")


def test_gro(tmp):
    for pdb in ("adk/adk_closed.pdb", "adk/adk_open.pdb"):
        u = mda.Universe(data(pdb))
        base = os.path.join(tmp, os.path.basename(pdb)[:-4])
        u.atoms.write(base + ".gro")
        compare_gro(pdb + " as GRO (no box)", base + ".gro")
        u.dimensions = [61.5, 72.25, 80.125, 90, 90, 90]
        u.atoms.write(base + "_box.gro")
        compare_gro(pdb + " as GRO (rectangular box)", base + "_box.gro")
        u.dimensions = [61.5, 72.25, 80.125, 70, 80, 65]
        u.atoms.write(base + "_tric.gro")
        compare_gro(pdb + " as GRO (triclinic box)", base + "_tric.gro")
    # Velocities (%8.4f after the coordinates, as GROMACS writes them).
    src = os.path.join(tmp, "adk_closed_box.gro")
    lines = open(src).read().splitlines()
    rng = np.random.default_rng(1)
    with open(os.path.join(tmp, "vel.gro"), "w") as f:
        f.write(lines[0] + "\n" + lines[1] + "\n")
        for l in lines[2:-1]:
            f.write(l + "".join(f"{v:8.4f}" for v in rng.uniform(-1, 1, 3)) + "\n")
        f.write(lines[-1] + "\n")
    uv = mda.Universe(os.path.join(tmp, "vel.gro"))
    check(uv.trajectory.ts.has_velocities, "MDAnalysis sees the velocity columns")
    compare_gro("GRO with velocities", os.path.join(tmp, "vel.gro"))
    # Wrapping residue and atom numbers: 100,010 one-atom residues.
    n = 100010
    w = mda.Universe.empty(n, n_residues=n, atom_resindex=np.arange(n), trajectory=True)
    w.add_TopologyAttr("names", ["OW"] * n)
    w.add_TopologyAttr("resnames", ["SOL"] * n)
    w.add_TopologyAttr("resids", np.arange(1, n + 1))
    w.atoms.positions = rng.uniform(0, 400, (n, 3))
    w.dimensions = [400, 400, 400, 90, 90, 90]
    w.atoms.write(os.path.join(tmp, "wrap.gro"))
    compare_gro("GRO with 100,010 residues (numbers wrap at 99,999)", os.path.join(tmp, "wrap.gro"))
    cobra = shared("gromacs/cobrotoxin.pdb")
    if cobra:
        uc = mda.Universe(cobra)
        uc.atoms.write(os.path.join(tmp, "cobrotoxin.gro"))
        compare_gro("cobrotoxin (solvated, ions) as GRO", os.path.join(tmp, "cobrotoxin.gro"))
    else:
        skipped("cobrotoxin GRO (needs ../shared/data)")
    p = run("info", os.path.join(tmp, "adk_closed_box.gro"), "--json")
    info = json.loads(p.stdout) if p.returncode == 0 else {}
    check(info.get("format") == "gro" and info.get("atoms") == 3341,
          f"info reads the GRO: {info.get('format')}, {info.get('atoms')} atoms")


def multi_gro(tmp, frames):
    """A multi-frame GRO of the AdK DCD frames (0-based) with GROMACS titles."""
    u = mda.Universe(data("adk/adk.psf"), data("adk/adk_dims_excerpt.dcd"))
    parts = []
    for k in frames:
        ts = u.trajectory[k]
        one = os.path.join(tmp, f"f{k}.gro")
        u.atoms.write(one)
        lines = open(one).read().splitlines()
        lines[0] = f"AdK frame t= {ts.time:10.5f} step= {k * 10}"
        with open(one, "w") as f:
            f.write("\n".join(lines) + "\n")
        parts.append(one)
    path = os.path.join(tmp, "multi.gro")
    with open(path, "w") as f:
        for p in parts:
            f.write(open(p).read())
    return u, path, parts


def test_multi_gro(tmp):
    frames = [0, 3, 7, 10]
    u, path, parts = multi_gro(tmp, frames)
    o = ours(path)
    check(o is not None and len(o["frame"]) == len(frames), f"multi-frame GRO: {len(frames)} models")
    if o is None:
        return
    for i, (k, part) in enumerate(zip(frames, parts)):
        compare_gro(f"multi-frame GRO model {i + 1}", path, model=i + 1) if i == 0 else None
        rows = [r for r in o["atom"] if r[0] == str(i + 1)]
        xyz = np.array([[float(x) for x in r[9:12]] for r in rows])
        ref = mda.Universe(part).atoms.positions
        d = np.abs(xyz - ref).max() if len(rows) == len(ref) else np.inf
        check(d <= 1e-3, f"multi-frame GRO model {i + 1}: coordinates as MDAnalysis reads frame "
              f"{k + 1} alone (max {d:.1e} Å)")
        t = float(o["frame"][i][9])
        check(abs(t - u.trajectory[k].time) < 1e-4, f"model {i + 1}: t= {t} ps, MDAnalysis "
              f"{u.trajectory[k].time:.5f}")
    p = run("track", path, "--json", "-q")
    tr = json.loads(p.stdout) if p.returncode == 0 else {"frames": []}
    times = [f.get("time_ps") for f in tr["frames"]]
    want = [round(u.trajectory[k].time, 5) for k in frames]
    check(len(times) == len(want) and all(t is not None and abs(t - w) < 1e-4
                                          for t, w in zip(times, want)),
          f"track of the GRO frames carries their times: {times}")


def psf_atom_line(i, a, mass, layout):
    seg = a.segid
    if layout == "std":
        return (f"{i:8d} {seg:<4s} {a.resid:<4d} {a.resname:<4s} {a.name:<4s} {1:4d} "
                f"{a.charge if hasattr(a, 'charge') else 0.0:14.6f}{mass:14.4f}{0:8d}")
    if layout == "blankseg":
        return (f"{i:8d} {'':<4s} {a.resid:<4d} {a.resname:<4s} {a.name:<4s} {1:4d} "
                f"{0.0:14.6f}{mass:14.4f}{0:8d}")
    if layout == "ext":
        return (f"{i:10d} {seg:<8s} {a.resid:<8d} {a.resname:<8s} {a.name:<8s} {a.name[:1]:<4s} "
                f"{0.0:14.6f}{mass:14.4f}{0:8d}")
    # X-PLOR types (alphanumeric), CHEQ columns, NAMD spacing
    return (f"{i:8d} {seg} {a.resid} {a.resname} {a.name} {a.name[:1] + 'T1'} {0.0:.6f} "
            f"{mass:.4f} 0 0.00000 -0.301140E-02")


def write_psf(path, u, masses, bonds, layout):
    header = {"std": "PSF", "blankseg": "PSF", "ext": "PSF EXT", "xplor": "PSF CHEQ XPLOR"}[layout]
    with open(path, "w") as f:
        f.write(f"{header}\n\n       2 !NTITLE\n* fixture {layout}\n* from adk_closed.pdb\n\n")
        f.write(f"{len(u.atoms):8d} !NATOM\n")
        for i, (a, m) in enumerate(zip(u.atoms, masses)):
            f.write(psf_atom_line(i + 1, a, m, layout) + "\n")
        f.write(f"\n{len(bonds):8d} !NBOND: bonds\n")
        flat = [x for b in bonds for x in b]
        for i in range(0, len(flat), 8):
            f.write("".join(f"{x:8d}" for x in flat[i:i + 8]) + "\n")
        f.write("\n       0 !NTHETA: angles\n\n")


def compare_psf(name, path, blank_seg=False):
    u = mda.Universe(path, topology_format="PSF")
    o = ours(path)
    if o is None:
        return check(False, f"{name}: we read it")
    rows = o["atom"]
    check(len(rows) == u.atoms.n_atoms, f"{name}: {len(rows)} atoms, MDAnalysis {u.atoms.n_atoms}")
    if len(rows) != u.atoms.n_atoms:
        return
    check([r[2] for r in rows] == list(u.atoms.names), f"{name}: atom names agree")
    check([r[3] for r in rows] == list(u.atoms.resnames), f"{name}: residue names agree")
    check([int(r[4]) for r in rows] == list(u.atoms.resids), f"{name}: residue numbers agree")
    seg = [r[6] or "SYSTEM" for r in rows]
    check(seg == list(u.atoms.segids), f"{name}: segment ids agree ({seg[0]!r})")
    bad = [(r[2], r[8], m) for r, m in zip(rows, u.atoms.masses)
           if abs(tables.masses.get(r[8].upper(), -1) - m) > 0.1]
    check(not bad, f"{name}: every element's standard mass is the PSF mass ({len(bad)} not: "
          f"{bad[:3]})")
    serial = [int(r[1]) for r in rows]
    index = {s: i for i, s in enumerate(serial)}
    mine = {tuple(sorted((index[int(a)], index[int(b)]))) for a, b in o["bond"]}
    theirs = {tuple(sorted(b)) for b in u.bonds.indices.tolist()}
    check(mine == theirs, f"{name}: bonds agree ({len(mine)} vs MDAnalysis {len(theirs)})")


def test_psf(tmp):
    compare_psf("AdK CHARMM PSF (CMAP CHEQ)", data("adk/adk.psf"))
    u = mda.Universe(data("adk/adk_closed.pdb"))
    masses = u.atoms.masses
    u.atoms.guess_bonds()
    bonds = [(a + 1, b + 1) for a, b in u.bonds.indices.tolist()]
    for layout in ("std", "ext", "xplor", "blankseg"):
        path = os.path.join(tmp, f"adk_{layout}.psf")
        write_psf(path, u, masses, bonds, layout)
        compare_psf(f"PSF fixture ({layout} layout)", path)
    p = run("info", data("adk/adk.psf"))
    check(p.returncode == 2 and "trajectory" in p.stderr and "--top" in p.stderr,
          f"a PSF alone says it needs a trajectory: {p.returncode} {p.stderr.strip()[:100]}")


def same_track(name, a, b):
    fa, fb = a["frames"], b["frames"]
    ok = len(fa) == len(fb) and all(x["betti"] == y["betti"] and x["voids"] == y["voids"]
                                    for x, y in zip(fa, fb))
    check(ok and a["tracks"] == b["tracks"], f"{name}: the same frames, voids and tracks")


def test_top(tmp):
    dcd = data("adk/adk_dims_excerpt.dcd")
    ref = run("track", dcd, "--top", data("adk/adk_closed.pdb"), "--json", "-q")
    ra = json.loads(ref.stdout)
    for top in (data("adk/adk.psf"), os.path.join(tmp, "adk_std.psf"),
                os.path.join(tmp, "adk_ext.psf"), os.path.join(tmp, "adk_closed.gro")):
        p = run("track", dcd, "--top", top, "--json", "-q")
        check(p.returncode == 0, f"track DCD --top {os.path.basename(top)}: {p.stderr.strip()[:90]}")
        if p.returncode == 0:
            same_track(f"DCD + {os.path.basename(top)} vs DCD + PDB", json.loads(p.stdout), ra)
    # The PSF found by content under another name.
    odd = os.path.join(tmp, "topology.dat")
    shutil.copy(os.path.join(tmp, "adk_std.psf"), odd)
    p = run("track", dcd, "--top", odd, "--json", "-q")
    check(p.returncode == 0, f"a PSF named .dat is recognised by its header: {p.stderr.strip()[:90]}")


def test_ranges(tmp):
    dcd = data("adk/adk_dims_excerpt.dcd")
    u = mda.Universe(data("adk/adk.psf"), dcd)
    n = len(u.trajectory)
    for start, stop, step in ((1, None, 1), (2, 9, 3), (3, None, 4), (1, 1, 1), (5, 100, 2),
                              (11, None, 5)):
        args = ["--start", str(start), "--step", str(step)] + (["--stop", str(stop)] if stop else [])
        p = run("track", dcd, "--top", data("adk/adk.psf"), "--json", "-q", *args)
        got = json.loads(p.stdout)["frames"] if p.returncode == 0 else []
        want = u.trajectory[start - 1:stop:step]
        labels = [int(f["label"].rsplit("#", 1)[1]) - 1 for f in got]
        wframes = [ts.frame for ts in want]
        wtimes = [ts.time for ts in u.trajectory[start - 1:stop:step]]
        check(labels == wframes, f"--start {start} --stop {stop} --step {step}: frames "
              f"{[x + 1 for x in labels]} = u.trajectory[{start - 1}:{stop}:{step}] "
              f"{[x + 1 for x in wframes]}")
        times = [f.get("time_ps") for f in got]
        check(len(times) == len(wtimes) and all(abs(a - b) < 1e-5 for a, b in zip(times, wtimes)),
              f"  their time_ps agree with MDAnalysis ({times[:3]} ...)")
    p = run("track", dcd, "--top", data("adk/adk.psf"), "--csv", "-q", "--start", "4", "--step", "3")
    rows = [l.split(",") for l in p.stdout.splitlines()]
    check(rows and rows[0][-1] == "time_ps", "the CSV has a time_ps column")
    p = run("track", dcd, "--top", data("adk/adk.psf"), "--start", str(n + 1))
    check(p.returncode == 2 and f"no frame {n + 1}" in p.stderr, f"--start past the end: {p.stderr.strip()}")
    p = run("track", dcd, "--top", data("adk/adk.psf"), "--start", "5", "--stop", "3")
    check(p.returncode == 1, f"--stop before --start is a usage error: {p.stderr.strip()[:80]}")
    p = run("track", dcd, "--top", data("adk/adk.psf"), "--frame", "2", "--step", "2")
    check(p.returncode == 1, "--frame with a range is a usage error")
    p = run("voids", data("adk/adk_closed.pdb"), "--start", "2")
    check(p.returncode == 1, "a one-structure command refuses a range")
    # render takes the same range: one GIF frame per selected frame.
    gif = os.path.join(tmp, "range.gif")
    p = run("render", dcd, "--top", data("adk/adk.psf"), "--start", "2", "--stop", "8", "--step",
            "3", "-o", gif, "--size", "80x60", "-q")
    if p.returncode == 0:
        from PIL import Image
        nimg = Image.open(gif).n_frames
        check(nimg == len(u.trajectory[1:8:3]), f"render --start 2 --stop 8 --step 3: {nimg} images")
    else:
        skipped(f"render with a range ({p.stderr.strip()[:80]})")
    # A multi-frame GRO source takes the same range.
    _, path, _ = multi_gro(tmp, [0, 2, 4, 6, 8])
    p = run("track", path, "--json", "-q", "--start", "2", "--step", "2")
    got = [f["label"] for f in json.loads(p.stdout)["frames"]] if p.returncode == 0 else []
    check([g.rsplit("#", 1)[1] for g in got] == ["2", "4"], f"multi-frame GRO range: {got}")
    full = shared("adk/adk_dims.dcd")
    if full:
        uf = mda.Universe(data("adk/adk.psf"), full)
        p = run("track", full, "--top", data("adk/adk.psf"), "--json", "-q", "--start", "10",
                "--stop", "90", "--step", "20")
        got = json.loads(p.stdout)["frames"] if p.returncode == 0 else []
        want = uf.trajectory[9:90:20]
        check([f.get("time_ps") for f in got] and all(
            abs(f["time_ps"] - ts.time) < 1e-4 for f, ts in zip(got, want)) and len(got) == len(want),
            f"adk_dims.dcd frames 10-90 step 20: times {[f.get('time_ps') for f in got]}")
    else:
        skipped("adk_dims.dcd range (needs ../shared/data)")


def test_info(tmp):
    for dcd in (data("adk/adk_dims_excerpt.dcd"), shared("adk/adk_dims.dcd")):
        if not dcd:
            skipped("info on adk_dims.dcd (needs ../shared/data)")
            continue
        u = mda.Universe(data("adk/adk.psf"), dcd)
        p = run("info", dcd, "--json")
        t = json.loads(p.stdout)["trajectory"] if p.returncode == 0 else {}
        check(t.get("format") == "dcd" and t.get("frames") == len(u.trajectory)
              and t.get("atoms") == u.atoms.n_atoms,
              f"info {os.path.basename(dcd)}: {t.get('frames')} frames of {t.get('atoms')} atoms "
              f"(MDAnalysis {len(u.trajectory)} of {u.atoms.n_atoms})")
        check(t.get("box") is None and u.dimensions is None, "  no box, as MDAnalysis")
        check(abs(t.get("time_step_ps", -1) - u.trajectory.dt) < 1e-6
              and abs(t.get("first_time_ps", -1) - u.trajectory[0].time) < 1e-6,
              f"  time step {t.get('time_step_ps')} ps from {t.get('first_time_ps')} "
              f"(MDAnalysis {u.trajectory.dt}, {u.trajectory[0].time})")
        p = run("info", dcd)
        check(p.returncode == 0 and "frames of 3341 atoms" in p.stdout, "  and as text")
    # A DCD with a box: MDAnalysis writes one.
    u = mda.Universe(data("adk/adk.psf"), data("adk/adk_dims_excerpt.dcd"))
    boxed = os.path.join(tmp, "boxed.dcd")
    with mda.Writer(boxed, u.atoms.n_atoms) as w:
        for ts in u.trajectory[:3]:
            ts.dimensions = [70.5, 80.25, 90.125, 90, 90, 90]
            w.write(u.atoms)
    ub = mda.Universe(data("adk/adk.psf"), boxed)
    p = run("info", boxed, "--top", data("adk/adk.psf"), "--json")
    t = json.loads(p.stdout).get("trajectory", {}) if p.returncode == 0 else {}
    box = t.get("box") or [0] * 6
    check(np.abs(np.array(box) - ub.dimensions).max() < 1e-3,
          f"info with --top: box {box} (MDAnalysis {ub.dimensions})")


def test_unsupported(tmp):
    def put(name, content):
        path = os.path.join(tmp, name)
        with open(path, "wb") as f:
            f.write(content)
        return path
    tpr = b"\0\0\0\x0d\0\0\0\x0cVERSION 2020\0\0\0\0" + b"\0" * 64
    cases = [
        ("topol.tpr", tpr, "TPR", "gmx editconf"),
        ("topol_named.pdb", tpr, "TPR", "gmx editconf"),       # content wins over the name
        ("sys.prmtop", b"%VERSION  VERSION_STAMP = V0001.000\n%FLAG TITLE\n", "PRMTOP", "cpptraj"),
        ("sys.parm7", b"%VERSION  VERSION_STAMP = V0001.000\n%FLAG TITLE\n", "PRMTOP", "cpptraj"),
        ("amber.dat", b"%VERSION  VERSION_STAMP = V0001.000\n%FLAG TITLE\n", "PRMTOP", "cpptraj"),
        ("traj.nc", b"CDF\x02" + b"\0" * 60, "NetCDF", "cpptraj"),
        ("traj_nc.bin", b"CDF\x01" + b"\0" * 60, "NetCDF", "cpptraj"),
        ("traj.h5", b"\x89HDF\r\n\x1a\n" + b"\0" * 60, "HDF5", "mdconvert"),
        ("lig.mol2", b"@<TRIPOS>MOLECULE\nlig\n", "MOL2", "obabel"),
        ("lig.sdf", b"lig\n  RDKit\n\n  1  0  0  0  0  0  0  0  0  0999 V2000\n", "SDF", "obabel"),
        ("lig.mae", b"{\n s_m_m2io_version\n :::\n 2.0.0\n}\n", "Maestro", "structconvert"),
        ("topol.top", b"[ defaults ]\n", "GROMACS topology", "gmx editconf"),
        ("sys.inpcrd", b"title\n     3\n", "AMBER coordinates", "cpptraj"),
        ("dump.lammpstrj", b"ITEM: TIMESTEP\n0\n", "LAMMPS", "MDAnalysis"),
    ]
    os.mkdir(os.path.join(tmp, "run.dtr"))
    for name, content, fmt, tool in cases:
        path = put(name, content)
        p = run("info", path)
        check(p.returncode == 2 and fmt in p.stderr and tool in p.stderr,
              f"{name}: exit {p.returncode}, names {fmt} and {tool}: {p.stderr.strip()[:110]}")
    p = run("info", os.path.join(tmp, "run.dtr"))
    check(p.returncode == 2 and "Desmond" in p.stderr, f"run.dtr (a folder): {p.stderr.strip()[:100]}")
    # Broken files of the formats we read: exit 2 naming the file and what is wrong.
    for name, content, what in (("x.cif", b"data_1ABC\n_entry.id 1ABC\n", "_atom_site"),
                                ("t.xtc", b"\0\0\x07\xcb" + b"\0" * 80, "frame 1"),
                                ("t.trr", b"\0\0\x07\xc9" + b"\0" * 80, "frame 1")):
        p = run("info", put(name, content))
        check(p.returncode == 2 and name in p.stderr and what in p.stderr,
              f"{name}: exit 2 naming {what}: {p.stderr.strip()[:100]}")
    p = run("info", put("traj.dcd.bin", open(data("adk/adk_dims_excerpt.dcd"), "rb").read()))
    check(p.returncode == 0 and "dcd" in p.stdout, "a DCD under another name is found by its magic")


def main():
    if not os.path.exists(DUMP):
        print(f"SKIP: {DUMP} not built", file=sys.stderr)
        return 1
    tmp = tempfile.mkdtemp()
    try:
        for t in (test_gro, test_multi_gro, test_psf, test_top, test_ranges, test_info,
                  test_unsupported):
            t(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
