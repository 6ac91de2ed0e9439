"""XTC and TRR against MDAnalysis, which decodes them with its own library:
fixtures written at test time by MDAnalysis' XTCWriter and TRRWriter from
the AdK structure and DCD excerpt (triclinic boxes, times, velocities and
forces), a double-precision TRR written here byte by byte, and the real
GROMACS system in ../shared/data/gromacs when present, read frame by frame
by us (tests/tools/trajdump, and molmorph spheres --top --frame) and by
MDAnalysis: coordinates to 1e-3 Å for XTC, 1e-5 Å for TRR, box and time.
Then our XTC output (morph -o OUT.xtc, and our writer re-encoding the
fixtures) read back by MDAnalysis and PyMOL."""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.coordinates.memory import MemoryReader  # noqa: E402
from oracle import check, report, data, shared, skipped, MOLMORPH  # noqa: E402

BUILD = os.environ.get("MM_BUILD", "build")
DUMP = os.path.join(BUILD, "tools", "trajdump")
tmp = tempfile.mkdtemp(prefix="mm_xtc_")


def ours(path):
    """Our frames: a list of (step, time, cell[6], xyz[n, 3])."""
    p = subprocess.run([DUMP, path], capture_output=True, text=True)
    if p.returncode:
        print(p.stderr, file=sys.stderr)
        return []
    lines = p.stdout.splitlines()
    n, nframes = map(int, lines[0].split())
    frames = []
    for k in range(nframes):
        head = lines[1 + k * (n + 1)].split()
        xyz = np.loadtxt(lines[2 + k * (n + 1):2 + k * (n + 1) + n], ndmin=2)
        frames.append((int(head[3]), float(head[5]), np.array(head[7:13], float), xyz))
    return frames


def compare(name, top, traj, tol, min_frames=1):
    """Every frame of traj, ours against MDAnalysis'."""
    u = mda.Universe(top, traj)
    mine = ours(traj)
    check(len(mine) == len(u.trajectory) >= min_frames,
          f"{name}: {len(mine)} frames, MDAnalysis {len(u.trajectory)}")
    worst = worst_box = worst_t = 0.0
    steps_ok = True
    for (step, t, cell, xyz), ts in zip(mine, u.trajectory):
        worst = max(worst, np.abs(xyz - ts.positions).max())
        dims = ts.dimensions if ts.dimensions is not None else np.zeros(6)
        worst_box = max(worst_box, np.abs(cell - dims).max())
        worst_t = max(worst_t, abs(t - ts.time))
        steps_ok &= step == ts.data.get("step", step)
    check(worst < tol, f"{name}: coordinates differ by {worst:.2e} Å (tolerance {tol})")
    check(worst_box < 1e-3, f"{name}: box differs by {worst_box:.2e}")
    check(worst_t < 1e-3, f"{name}: time differs by {worst_t:.2e} ps")
    check(steps_ok, f"{name}: steps agree with MDAnalysis'")
    return u


def adk_universe():
    """The AdK excerpt in memory with triclinic boxes, times, velocities and
    forces that change from frame to frame."""
    u = mda.Universe(data("adk/adk_closed.pdb"), data("adk/adk_dims_excerpt.dcd"))
    xyz = np.array([u.atoms.positions for _ in u.trajectory], dtype=np.float32)
    nf = len(xyz)
    dims = np.array([[70 + k, 80 - 0.5 * k, 90 + 0.25 * k, 80 + k, 95 - k, 100 + 2 * k]
                     for k in range(nf)], dtype=np.float32)
    m = mda.Universe(data("adk/adk_closed.pdb"))
    m.load_new(xyz, format=MemoryReader, dimensions=dims, dt=2.5,
               velocities=xyz * 0.1, forces=-xyz * 0.01)
    return m


def test_mda_fixtures():
    m = adk_universe()
    top = data("adk/adk_closed.pdb")
    xtc, trr = os.path.join(tmp, "adk.xtc"), os.path.join(tmp, "adk.trr")
    with mda.Writer(xtc, m.atoms.n_atoms) as w:
        for ts in m.trajectory:
            w.write(m.atoms)
    with mda.Writer(trr, m.atoms.n_atoms) as w:
        for ts in m.trajectory:
            w.write(m.atoms)
    compare("MDAnalysis-written adk.xtc", top, xtc, 1e-3, 11)
    compare("MDAnalysis-written adk.trr", top, trr, 1e-5, 11)
    # A frame reached by seeking, through the CLI with the PDB topology.
    u = mda.Universe(top, xtc)
    heavy = u.select_atoms("not name H*")
    for k in (11, 1, 6):
        u.trajectory[k - 1]
        p = subprocess.run([MOLMORPH, "spheres", "-q", xtc, "--top", top, "--frame", str(k)],
                           capture_output=True, text=True)
        sph = np.loadtxt(p.stdout.splitlines(), ndmin=2) if p.returncode == 0 else np.zeros((0, 4))
        check(sph.shape[0] == len(heavy), f"spheres adk.xtc --frame {k}: {sph.shape[0]} spheres")
        if sph.shape[0] == len(heavy):
            err = np.abs(sph[:, :3] - heavy.positions).max()
            check(err < 1e-3, f"spheres adk.xtc --frame {k}: {err:.2e} Å from MDAnalysis")
    # info's trajectory facts, and a TRR frame through the CLI.
    p = subprocess.run([MOLMORPH, "info", xtc, "--top", top, "--json"], capture_output=True, text=True)
    t = json.loads(p.stdout).get("trajectory", {}) if p.returncode == 0 else {}
    check((t.get("format") or "").lower() == "xtc" and t.get("frames") == len(u.trajectory),
          f"info adk.xtc: trajectory {t.get('format')}, {t.get('frames')} frames")
    check(abs((t.get("time_step_ps") or 0) - u.trajectory.dt) < 1e-4, f"info adk.xtc: time step {t.get('time_step_ps')} vs {u.trajectory.dt}")
    check(np.abs(np.array(t.get("box") or [0] * 6) - u.trajectory[0].dimensions).max() < 1e-3, f"info adk.xtc: box {t.get('box')}")
    ut = mda.Universe(top, trr)
    ut.trajectory[4]
    p = subprocess.run([MOLMORPH, "spheres", "-q", trr, "--top", top, "--frame", "5"],
                       capture_output=True, text=True)
    sph = np.loadtxt(p.stdout.splitlines(), ndmin=2) if p.returncode == 0 else np.zeros((0, 4))
    heavy = ut.select_atoms("not name H*")
    check(sph.shape[0] == len(heavy) and np.abs(sph[:, :3] - heavy.positions).max() < 1e-4,
          "spheres adk.trr --frame 5 against MDAnalysis")
    # The cut last frame is left out with a warning, not an error.
    cut = os.path.join(tmp, "cut.xtc")
    with open(xtc, "rb") as f, open(cut, "wb") as g:
        g.write(f.read()[:-100])
    p = subprocess.run([MOLMORPH, "info", cut, "--top", top], capture_output=True, text=True)
    check(p.returncode == 0 and "cut short" in p.stderr, f"info on a cut XTC: {p.returncode} {p.stderr.strip()}")


def write_double_trr(path, frames, dims):
    """GROMACS' TRR layout in double precision, written here by hand: box,
    coordinates and velocities (nm, nm/ps)."""
    n = frames.shape[1]
    with open(path, "wb") as f:
        for k, xyz in enumerate(frames):
            box = np.diag(dims[k][:3]) / 10.0
            sizes = [0, 0, 72, 0, 0, 0, 0, 24 * n, 24 * n, 0, n, 1000 * k, 0]
            f.write(struct.pack(">iii12s", 1993, 13, 12, b"GMX_trn_file"))
            f.write(struct.pack(">13i", *sizes))
            f.write(struct.pack(">dd", 0.5 * k, 0.0))
            f.write(box.astype(">f8").tobytes())
            f.write((xyz / 10.0).astype(">f8").tobytes())
            f.write((xyz / 20.0).astype(">f8").tobytes())


def test_double_trr():
    top = data("adk/adk_closed.pdb")
    u = mda.Universe(top, data("adk/adk_dims_excerpt.dcd"))
    frames = np.array([u.atoms.positions.astype(np.float64) + 1e-4 * k for k, _ in enumerate(u.trajectory[:4])])
    dims = [[60.0 + k, 70.0, 80.0, 90, 90, 90] for k in range(4)]
    trr = os.path.join(tmp, "double.trr")
    write_double_trr(trr, frames, dims)
    u = compare("double-precision TRR", top, trr, 1e-5, 4)
    mine = ours(trr)
    if mine:
        err = np.abs(mine[3][3] - frames[3]).max()
        check(err < 1e-5, f"double TRR frame 4 against what was written: {err:.2e} Å")


def test_gromacs_system():
    top, xtc = shared("gromacs/cobrotoxin.pdb"), shared("gromacs/cobrotoxin.xtc")
    if not (top and xtc):
        skipped("the real GROMACS system (cobrotoxin) against MDAnalysis")
        return
    compare("cobrotoxin.xtc (GROMACS)", top, xtc, 1e-3)
    # Our writer re-encodes GROMACS' frames; MDAnalysis reads the same
    # coordinates back (the input is already on the 0.001 nm grid).
    again = os.path.join(tmp, "cobro_again.xtc")
    p = subprocess.run([DUMP, xtc, "-w", again], capture_output=True, text=True)
    check(p.returncode == 0, f"re-encoding cobrotoxin.xtc: {p.stderr.strip()}")
    a, b = mda.Universe(top, xtc), mda.Universe(top, again)
    check(len(a.trajectory) == len(b.trajectory), "re-encoded cobrotoxin: frame count")
    worst = max(np.abs(ta.positions - b.trajectory[i].positions).max() for i, ta in enumerate(a.trajectory))
    check(worst < 1e-4, f"re-encoded cobrotoxin read by MDAnalysis: {worst:.2e} Å from GROMACS' own")
    check(abs(os.path.getsize(again) / os.path.getsize(xtc) - 1) < 0.05,
          f"our compression {os.path.getsize(again)} bytes, GROMACS' {os.path.getsize(xtc)}")


def test_our_output():
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    xtc, ref = os.path.join(tmp, "m.xtc"), os.path.join(tmp, "m_ref.pdb")
    for out in (xtc, ref):
        p = subprocess.run([MOLMORPH, "morph", "-q", a, b, "--frames", "12", "-o", out],
                           capture_output=True, text=True)
        check(p.returncode == 0, f"morph -o {os.path.basename(out)}: {p.stderr.strip()}")
    top = os.path.join(tmp, "m.pdb")
    check(os.path.exists(top), "morph -o m.xtc writes its topology m.pdb beside it")
    if not os.path.exists(top):
        return
    u, r = mda.Universe(top, xtc), mda.Universe(ref)
    check(len(u.trajectory) == 12 == len(r.trajectory), f"m.xtc: {len(u.trajectory)} frames in MDAnalysis")
    worst = max(np.abs(u.trajectory[i].positions - r.trajectory[i].positions).max() for i in range(12))
    check(worst <= 0.0051, f"m.xtc read by MDAnalysis: {worst:.4f} Å from the PDB trajectory")
    check([ts.time for ts in u.trajectory][:3] == [0.0, 1.0, 2.0], "m.xtc: frame times 0, 1, 2 ps")
    # Our writer on the AdK fixture with triclinic boxes, read by MDAnalysis.
    m = adk_universe()
    src = os.path.join(tmp, "adk.trr")
    if not os.path.exists(src):
        with mda.Writer(src, m.atoms.n_atoms) as w:
            for ts in m.trajectory:
                w.write(m.atoms)
    again = os.path.join(tmp, "adk_ours.xtc")
    p = subprocess.run([DUMP, src, "-w", again], capture_output=True, text=True)
    check(p.returncode == 0, f"writing adk_ours.xtc: {p.stderr.strip()}")
    v = mda.Universe(data("adk/adk_closed.pdb"), again)
    check(len(v.trajectory) == len(m.trajectory), "adk_ours.xtc: frame count in MDAnalysis")
    dx = max(np.abs(ts.positions - m.trajectory[i].positions).max() for i, ts in enumerate(v.trajectory))
    db = max(np.abs(ts.dimensions - m.trajectory[i].dimensions).max() for i, ts in enumerate(v.trajectory))
    dt = max(abs(ts.time - m.trajectory[i].time) for i, ts in enumerate(v.trajectory))
    check(dx <= 0.0051, f"adk_ours.xtc read by MDAnalysis: {dx:.4f} Å from the source")
    check(db < 1e-3 and dt < 1e-4, f"adk_ours.xtc: box {db:.1e}, time {dt:.1e} from the source")
    pymol_reads(top, xtc, r)


def pymol_reads(top, xtc, ref):
    """PyMOL loads the topology and our XTC as its states."""
    pymol = shutil.which("pymol", path="/usr/bin:/bin")
    if not pymol:
        skipped("PyMOL reading our XTC (pymol not installed)")
        return
    script = os.path.join(tmp, "p.py")
    with open(script, "w") as f:
        f.write("from pymol import cmd\ncmd.set('retain_order', 1)\n"
                f"cmd.load({top!r}, 'm')\ncmd.load_traj({xtc!r}, 'm')\n"
                "print('STATES', cmd.count_states('m'))\n"
                "import numpy\nxyz = cmd.get_coords('m', 12)\n"
                f"numpy.savetxt({os.path.join(tmp, 'p12.txt')!r}, xyz)\n")
    p = subprocess.run([pymol, "-cq", script], capture_output=True, text=True,
                       env=dict(os.environ, PATH="/usr/bin:/bin"))
    check("STATES 12" in p.stdout, f"PyMOL sees 12 states in m.xtc: {p.stdout.strip()[-80:]}")
    out = os.path.join(tmp, "p12.txt")
    if os.path.exists(out):
        err = np.abs(np.loadtxt(out) - ref.trajectory[11].positions).max()
        check(err <= 0.0051, f"PyMOL's state 12 of m.xtc: {err:.4f} Å from the PDB trajectory")


if __name__ == "__main__":
    try:
        test_mda_fixtures()
        test_double_trr()
        test_gromacs_system()
        test_our_output()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    sys.exit(report())
