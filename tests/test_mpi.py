"""`mpirun -np N molmorph track` (issue 14, item 3): the frames' blocks are
analysed on N ranks and linked on rank 0, and the outputs are the bytes of
the serial run.  The MPI binary (`make MPI=1`: bin/molmorph-mpi beside
bin/molmorph) shares every object with the serial one but
molmorph/mpi_track.o, so building it here costs one compile and one link;
without Open MPI (mpicc, mpirun) the test says so and checks nothing, and
under SAN=1 it is not built (CI time: the normal build proves the bytes).  The trajectories are made with MDAnalysis' DCD writer
from tests/data's AdK excerpt (long enough for several 32-frame blocks,
one of them wrapped into a periodic box so that rank 0 must also add up
the other ranks' unwrapping), plus ../shared/data's adk_dims.dcd when it
is there.  The serial binary is the reference: MDAnalysis wrote the
inputs, and the serial outputs are what the other track tests check."""
import filecmp
import os
import shutil
import subprocess
import tempfile
import warnings

from oracle import BUILD, MOLMORPH, check, data, report, shared, skipped

warnings.filterwarnings("ignore")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MPI_BIN = os.path.join(os.path.dirname(os.path.abspath(MOLMORPH)), "molmorph-mpi")
# mpirun refuses root without it (CI runs as root); a normal user may pass it too
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]


def build():
    """Builds the MPI binary; its path, or None (with the reason printed
    as a note: these are not checks that want ../shared/data)."""
    if BUILD.rstrip("/").endswith("-san"):
        print("note: the MPI binary is not built under SAN=1 (CI time; the normal build"
              " checks its bytes)")
        return None
    if not shutil.which("mpicc") or not shutil.which("mpirun"):
        print("note: mpicc or mpirun missing (Debian libopenmpi-dev, openmpi-bin; make deps)")
        return None
    cc = os.environ.get("CC") or ("ccache gcc" if shutil.which("ccache") else "gcc")
    cxx = os.environ.get("CXX") or ("ccache g++" if shutil.which("ccache") else "g++")
    target = os.path.relpath(MPI_BIN, ROOT)
    r = subprocess.run(["make", "-j2", "CC=" + cc, "CXX=" + cxx, target], cwd=ROOT,
                       capture_output=True, text=True)
    if r.returncode:
        print("make failed:", r.stderr[-2000:])
        check(False, "make builds " + target)
        return None
    return MPI_BIN


def make_dcd(out_pdb, out_dcd, n, box=None):
    """n frames cycling through the AdK excerpt's heavy atoms; with box (Å)
    every frame carries that cubic cell and its atoms are wrapped into it,
    which breaks the protein across the box."""
    import MDAnalysis as mda
    u = mda.Universe(data("adk/adk_closed.pdb"), data("adk/adk_dims_excerpt.dcd"))
    heavy = u.select_atoms("not name H*")
    if box:
        u.dimensions = [box, box, box, 90, 90, 90]
    heavy.write(out_pdb)
    with mda.Writer(out_dcd, heavy.n_atoms) as w:
        k = 0
        while k < n:
            for ts in u.trajectory:
                if k == n:
                    break
                if box:
                    ts.dimensions = [box, box, box, 90, 90, 90]
                    heavy.wrap(compound="atoms")
                w.write(heavy)
                k += 1


def env():
    """mpirun's environment: hwloc's GL component would open the X display
    (DISPLAY) of whatever Xvfb is running, and fail when it goes away."""
    e = dict(os.environ, HWLOC_COMPONENTS="-gl")
    e.pop("DISPLAY", None)
    return e


def run(cmd, what):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env())
    if r.returncode:
        print("  failed:", " ".join(cmd), r.stderr.strip()[-500:])
    return r.returncode == 0


OUTS = {"json": ["--json"], "csv": ["--csv"], "txt": []}


def compare(mpi, tmp, name, args, plan):
    """The serial run's outputs against those of the rank counts and formats
    of plan, [(ranks, ext)]: each mpirun costs a second or more, so every
    case asks only for what it proves (JSON runs also write --pdb)."""
    ref = {}
    for ext in sorted({e for _, e in plan}):
        ref[ext] = os.path.join(tmp, "%s-serial.%s" % (name, ext))
        ok = run([MOLMORPH, "track"] + args + OUTS[ext] + ["-q", "-o", ref[ext]]
                 + (["--pdb", ref[ext] + ".pdb"] if ext == "json" else []), name)
        check(ok, "%s: the serial track runs (%s)" % (name, ext))
        if not ok:
            return
    for k, ext in plan:
        out = os.path.join(tmp, "%s-np%d.%s" % (name, k, ext))
        cmd = MPIRUN + ["-np", str(k), mpi, "track"] + args + OUTS[ext] + ["-q", "-o", out]
        if ext == "json":
            cmd += ["--pdb", out + ".pdb"]
        ok = run(cmd, name)
        check(ok and filecmp.cmp(ref[ext], out, shallow=False),
              "%s: %d rank(s) write the serial %s byte for byte" % (name, k, ext))
        if ext == "json":
            check(ok and filecmp.cmp(ref[ext] + ".pdb", out + ".pdb", shallow=False),
                  "%s: %d rank(s) write the serial --pdb byte for byte" % (name, k))


def corrupt(dcd, out, frame, natoms, n):
    """A copy of the n-frame DCD dcd (with a unit cell) whose frame `frame`
    (0-based) has a wrong record marker."""
    import struct
    with open(dcd, "rb") as f:
        d = bytearray(f.read())
    size = 56 + 3 * (8 + 4 * natoms)
    at = len(d) - n * size + frame * size
    d[at:at + 4] = struct.pack("<i", 12345)
    with open(out, "wb") as f:
        f.write(d)


def compare_error(mpi, tmp, dcd, pdb):
    """A frame that fails on rank 1 (frame 46, block 1): 2 ranks
    fail with the serial run's message."""
    base = ["track", dcd, "--top", pdb, "--json", "-q", "-o", os.path.join(tmp, "e.json")]
    s = subprocess.run([MOLMORPH] + base, capture_output=True, text=True)
    check(s.returncode == 2 and "frame 46" in s.stderr,
          "the serial run fails at the corrupt frame 46 (exit 2): " + s.stderr.strip()[:120])
    r = subprocess.run(MPIRUN + ["-np", "2", mpi] + base, capture_output=True, text=True,
                       env=env())
    check(r.returncode != 0 and r.stderr.startswith(s.stderr.strip()),
          "2 ranks fail with the serial message")


def frames_of(path):
    import json
    with open(path) as f:
        return len(json.load(f)["frames"])


def main():
    mpi = build()
    if not mpi:
        return
    with tempfile.TemporaryDirectory() as tmp:
        pdb, dcd = os.path.join(tmp, "t.pdb"), os.path.join(tmp, "t.dcd")
        make_dcd(pdb, dcd, 100)
        compare(mpi, tmp, "excerpt x100", [dcd, "--top", pdb],
                [(1, "json"), (2, "json"), (2, "csv"), (2, "txt"), (3, "json")])
        check(frames_of(os.path.join(tmp, "excerpt x100-serial.json")) == 100,
              "the 100-frame trajectory spans 4 blocks of 32")
        compare(mpi, tmp, "excerpt x100 --start 3 --step 2",
                [dcd, "--top", pdb, "--start", "3", "--step", "2", "--probe", "0"],
                [(2, "json"), (3, "csv")])
        bpdb, bdcd = os.path.join(tmp, "b.pdb"), os.path.join(tmp, "b.dcd")
        make_dcd(bpdb, bdcd, 70, box=40.0)
        compare(mpi, tmp, "wrapped in a 40 A box", [bdcd, "--top", bpdb], [(3, "json")])
        with open(os.path.join(tmp, "wrapped in a 40 A box-serial.json")) as f:
            check('"unwrapped"' in f.read(), "the boxed trajectory was unwrapped (the"
                  " report counts every rank's frames)")
        import MDAnalysis as mda
        natoms = mda.Universe(bpdb).atoms.n_atoms
        bad = os.path.join(tmp, "bad.dcd")
        corrupt(bdcd, bad, 45, natoms, 70)
        compare_error(mpi, tmp, bad, bpdb)
        top, big = shared("adk/adk_closed.pdb"), shared("adk/adk_dims.dcd")
        if top and big:
            compare(mpi, tmp, "adk_dims", [big, "--top", top], [(2, "json")])
        else:
            skipped("../shared/data/adk/adk_dims.dcd")


if __name__ == "__main__":
    main()
    report()
