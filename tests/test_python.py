"""The Python package (molmorph/python, built by `make python` into
$MM_BUILD/python) against the CLI and against MDAnalysis and gemmi:

- the atom table of read() is gemmi's, record by record; the coordinates
  are the CLI's `spheres` output to all 17 digits, and xyz/radii are views
  (no copy);
- voids on 1ATP: the report dict equals `molmorph voids --json`'s, and
  every number of the text table is the same to its last printed digit;
- tunnels and persistence on 1ATP: the reports equal `molmorph tunnels
  --json`'s and the pairs `cavities --json` counts and gives its voids; the
  pairs alive at alpha 0 are the Betti numbers of the union;
- track on adk_dims.dcd: the report equals `molmorph track --json`'s, from
  the file and from MDAnalysis' frames as an iterable of arrays;
- morph AdK closed -> open: the report equals `molmorph morph --report`'s
  (without "timing") and every frame equals the PDB's coordinates to the
  last printed digit;
- CavityTracker: per-frame Betti numbers equal `molmorph track`'s on
  adk_dims.dcd and on the GROMACS XTC read by MDAnalysis; parallel equals
  serial, with processes and with dask (on the excerpt in tests/data);
  morph_universe is a Universe of the morph;
- errors: the exception type by status and the library's message, equal to
  the CLI's; a loop of 10,000 calls leaks nothing (C heap bytes in use by
  mallinfo2, Python's allocated blocks, refcounts; RSS loosely);
- render gives the CLI's image (the plugin run as a process) as an array;
- make install puts an importable package under PREFIX."""
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import warnings

from oracle import check, report, MOLMORPH, BUILD, data, shared, skipped  # noqa: E402

if __name__ == "__main__" and BUILD.rstrip("/").endswith("-san"):
    # The extension built with AddressSanitizer cannot load into Debian's
    # python3 (the ASan runtime must come first): decided before anything
    # imports it, as the import itself aborts the interpreter.
    print("note: the Python package under SAN=1 is not loaded (python3 has no "
          "AddressSanitizer runtime)")
    sys.exit(report())

sys.path.insert(0, os.path.join(BUILD, "python"))
warnings.simplefilter("ignore")
import numpy as np  # noqa: E402

import molmorph  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cli(*args):
    return subprocess.run([MOLMORPH] + list(args), capture_output=True, text=True)


def cli_json(*args):
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        r = cli(*args, "-o" if args[0] != "morph" else "--report", f.name, "-q")
        check(r.returncode == 0, "%s: %s" % (args, r.stderr))
        return json.load(open(f.name)) if r.returncode == 0 else {}


def test_read():
    import gemmi
    path = data("pdb/1ATP.pdb")
    s = molmorph.read(path)
    a = s.atoms
    st = gemmi.read_structure(path)
    # gemmi groups a chain's ligands with it: compare by serial number
    recs = {at.serial: (ch.name, r.seqid.num, r.name, at.name, at.element.name)
            for ch in st[0] for r in ch for at in r}
    ok = all(recs.get(int(i)) == (c, int(q), rn, n, e) for i, c, q, rn, n, e in
             zip(a["serial"], a["chains"], a["resseq"], a["resnames"], a["names"], a["elements"]))
    nkept = sum(1 for ch in st[0] for r in ch for at in r
                if r.name != "HOH" and at.element.name != "H")
    check(ok and len(s) == nkept, "read: atom table equals gemmi's records (%d atoms, gemmi %d "
          "without water and hydrogens)" % (len(s), nkept))
    check(s.xyz.shape == (2967, 3) and s.xyz.dtype == np.float64 and not s.xyz.flags.owndata
          and np.shares_memory(s.xyz, s.xyz), "read: xyz is an n×3 float64 view")
    with tempfile.NamedTemporaryFile(suffix=".xyzr") as f:
        cli("spheres", path, "-o", f.name)
        ref = np.loadtxt(f.name)
    check(np.array_equal(ref[:, :3], s.xyz) and np.array_equal(ref[:, 3], s.radii),
          "read: coordinates and radii equal `molmorph spheres` to 17 digits")
    sel = molmorph.read(path, select="protein and name CA")
    nca = sum(1 for ch in st[0] for r in ch for at in r if at.name == "CA" and gemmi.find_tabulated_residue(r.name) is not None
              and gemmi.find_tabulated_residue(r.name).is_amino_acid())
    check(len(sel) == nca and set(sel.atoms["names"]) == {"CA"},
          "read: select= (%d CA, gemmi %d)" % (len(sel), nca))


def text_numbers(text):
    return re.findall(r"-?\d+\.\d+|\d+", text)


def test_voids():
    path = data("pdb/1ATP.pdb")
    for probe in (None, 1.4):
        opt = [] if probe is None else ["--probe", str(probe)]
        v = molmorph.voids(path, probe=probe)
        ref = cli_json("voids", path, "--json", *opt)
        check(v.report == ref, "voids 1ATP probe %s: report equals the CLI's JSON" % probe)
        check(list(v.betti) == ref.get("betti"), "voids 1ATP probe %s: betti %s" % (probe, v.betti))
        txt = cli("voids", path, *opt).stdout.splitlines()
        rows = [ln for ln in txt if re.match(r"^\s+\d+\s", ln)]
        mine = ["%.2f %.2f %.2f %.2f %.2f %.2f %.2f %.2f" % ((x.volume, x.area, x.ms_volume,
                x.ms_area, x.clearance) + tuple(x.centre)) for x in v.voids]
        theirs = [" ".join(text_numbers(r)[1:9]) for r in rows]
        check(len(rows) == len(v.voids) and mine == theirs,
              "voids 1ATP probe %s: the text table's %d rows to the last printed digit"
              % (probe, len(rows)))
    s = molmorph.read(path)
    t = molmorph.voids((s.xyz, s.radii + 1.4), probe=0)
    check(t.betti == molmorph.voids(s, probe=1.4).betti, "voids((xyz, radii)): same Betti numbers")
    html = molmorph.voids(s, probe=1.4)._repr_html_()
    check("<table>" in html and "b2 47" in html, "voids: _repr_html_ table")
    out = [None, None]

    def worker(k):
        out[k] = molmorph.voids(s, probe=1.4).report
    th = [threading.Thread(target=worker, args=(k,)) for k in range(2)]
    [x.start() for x in th]
    [x.join() for x in th]
    check(out[0] == out[1] == molmorph.voids(s, probe=1.4).report, "voids: two threads agree")


def adk():
    dcd, top = shared("adk/adk_dims.dcd"), data("adk/adk_closed.pdb")
    if not dcd:
        skipped("python: adk_dims track and CavityTracker")
    return dcd, top


def test_cavities():
    path = data("pdb/1ATP.pdb")
    ref = cli_json("tunnels", path, "--json")
    cav = cli_json("cavities", path, "--json")
    t = molmorph.tunnels(path)
    check(t.report == ref, "tunnels 1ATP: report equals `molmorph tunnels --json`'s (%d tunnels)"
          % len(t))
    check(t.report["tunnels"] == cav.get("tunnels"), "tunnels 1ATP: equal cavities --json's")
    s = molmorph.read(path)
    tq = molmorph.tunnels((s.xyz, s.radii))
    check(np.array_equal(tq.bottleneck, t.bottleneck) and "<table>" in t._repr_html_(),
          "tunnels((xyz, radii)): the same bottlenecks %s; _repr_html_" % t.bottleneck)
    p = molmorph.persistence(s, probe=1.4)
    check(list(p.counts) == cav.get("persistence", {}).get("pairs"),
          "persistence 1ATP: pairs per dimension %s equal cavities --json's" % (p.counts,))
    d2 = np.stack([p.birth, p.death, p.birth_probe, p.death_probe], axis=1)[p.dim == 2]
    keys = {tuple("%.7e" % x for x in r) for r in d2}
    vp = [v["persistence"] for v in cav.get("voids", []) if "persistence" in v]
    check(vp and all(tuple("%.7e" % v[k] for k in ("birth_alpha", "death_alpha",
                                                    "closes_at_probe", "fills_at_probe"))
                     in keys for v in vp),
          "persistence 1ATP: each of the CLI's %d voids' pairs (α and probe radii) is a "
          "dimension-2 pair, 8 digits" % len(vp))
    # the union of the inflated spheres is the filtration at α = 0: the pairs
    # alive there plus the essential classes are its Betti numbers, which
    # mm_topology computes another way
    alive = tuple(int(((p.dim == d) & (p.birth <= 0) & (p.death > 0)).sum()) + p.essential[d]
                  for d in range(3))
    check(alive == molmorph.voids(s, probe=1.4).betti == tuple(cav.get("betti", ())),
          "persistence 1ATP: pairs alive at α = 0 give the Betti numbers %s" % (alive,))
    check("<table>" in p._repr_html_() and p.diagram(2).shape == (p.counts[2], 2),
          "persistence: diagram(2) is m×2; _repr_html_")
    expect(lambda: molmorph.tunnels(s, probe=-1), ValueError, "probe", "tunnels probe -1")
    expect(lambda: molmorph.persistence(s, probe=11), ValueError, "probe", "persistence probe 11")


def test_track_stream():
    """track(iterable) streams: each frame is released once linked (weak
    references to the arrays handed out are dead by the next one), and the
    report equals the CLI's on the excerpt of adk_dims in tests/data."""
    import weakref
    import MDAnalysis as mda
    dcd, top = data("adk/adk_dims_excerpt.dcd"), data("adk/adk_closed.pdb")
    ref = cli_json("track", dcd, "--top", top, "--probe", "1.4", "--json")
    u = mda.Universe(top, dcd)
    s = molmorph.read(top)
    idx = s.atoms["index"]
    refs, alive = [], []

    def frames():
        for _ in u.trajectory:
            alive.append(sum(r() is not None for r in refs))
            a = u.atoms.positions[idx].astype(np.float64)
            refs.append(weakref.ref(a))
            yield a
            del a
    t = molmorph.track(frames(), structure=s, probe=1.4)
    strip = [{k: v for k, v in f.items() if k not in ("label", "time_ps")} for f in ref["frames"]]
    check([{k: v for k, v in f.items() if k != "label"} for f in t.report["frames"]] == strip
          and t.report["tracks"] == ref["tracks"] and t.report["frames_count"] == len(u.trajectory),
          "track over a generator of %d MDAnalysis frames: frames and tracks equal the CLI's"
          % len(u.trajectory))
    check(len(alive) == len(u.trajectory) and max(alive) == 0,
          "track(generator): no frame is held once the next is asked for (most alive: %d)"
          % max(alive))


def test_track():
    dcd, top = adk()
    if not dcd:
        return
    ref = cli_json("track", dcd, "--top", top, "--probe", "1.4", "--json")
    t = molmorph.track(dcd, top=top, probe=1.4)
    check(t.report == ref, "track adk_dims: report equals the CLI's JSON")
    import MDAnalysis as mda
    u = mda.Universe(top, dcd)
    s = molmorph.read(top)
    idx = s.atoms["index"]
    frames = (u.atoms.positions[idx].astype(np.float64) for _ in u.trajectory)
    it = molmorph.track(frames, structure=s, probe=1.4)
    strip = [{k: v for k, v in f.items() if k not in ("label", "time_ps")} for f in ref["frames"]]
    check([{k: v for k, v in f.items() if k != "label"} for f in it.report["frames"]] == strip
          and it.report["tracks"] == ref["tracks"],
          "track over an iterable of MDAnalysis frames: frames and tracks equal the CLI's")
    check(it.betti.shape == (98, 3), "track: betti is frames×3")


def test_morph():
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    with tempfile.TemporaryDirectory() as d:
        r = cli("morph", a, b, "--frames", "50", "-o", d + "/m.pdb", "--report", d + "/r.json",
                "-q")
        check(r.returncode == 0, "morph CLI: " + r.stderr)
        ref = json.load(open(d + "/r.json"))
        xyz = [[float(ln[30:38]), float(ln[38:46]), float(ln[46:54])]
               for ln in open(d + "/m.pdb") if ln.startswith(("ATOM", "HETATM"))]
    m = molmorph.morph(a, b, frames=50)
    mine = {k: v for k, v in m.report.items() if k != "timing"}
    ref.pop("timing", None)
    check(mine == ref, "morph AdK: report equals the CLI's (keys %s)"
          % sorted(set(mine) ^ set(ref)))
    pdb = np.array(xyz).reshape(m.xyz.shape)
    check(m.xyz.shape == (50, 1656, 3) and
          all("%8.3f" % x == "%8.3f" % y for x, y in zip(m.xyz.ravel(), pdb.ravel())),
          "morph AdK: every frame equals the PDB's coordinates to the last printed digit")
    check(m.atoms["names"][:3] == ["N", "CA", "C"] or len(m.atoms["names"]) == 1656,
          "morph: the particles' atom table")


def test_mda():
    import MDAnalysis as mda
    import molmorph.mda as mm
    dcd, top = adk()
    if dcd:
        ref = cli_json("track", dcd, "--top", top, "--probe", "1.4", "--json")
        u = mda.Universe(top, dcd)
        ct = mm.CavityTracker(u.atoms, probe=1.4).run()
        check(ct.results.betti.tolist() == [f["betti"] for f in ref["frames"]],
              "CavityTracker adk_dims: per-frame Betti numbers equal `molmorph track`'s")
        vols = [[v["volume"] for v in f["voids"]] for f in ref["frames"]]
        check(all(np.allclose(x, y, rtol=1e-7, atol=0) for x, y in zip(ct.results.volumes, vols)),
              "CavityTracker adk_dims: per-frame volumes equal the CLI's (8 digits)")
        cp = mm.CavityTracker(u.atoms, probe=1.4).run(step=3, parallel=2)
        cs = mm.CavityTracker(u.atoms, probe=1.4).run(step=3)
        check(np.array_equal(cp.results.betti, cs.results.betti)
              and all(np.array_equal(x, y) for x, y in zip(cp.results.volumes, cs.results.volumes))
              and np.array_equal(cp.results.table, cs.results.table)
              and cp.results.frames.tolist() == list(range(0, 98, 3)),
              "CavityTracker parallel=2 equals serial (%d frames)" % len(cs.results.frames))
        tb = ct.results.table
        check(len(tb) == sum(len(v) for v in vols), "CavityTracker: one table row per void")
    try:
        import dask  # noqa: F401
    except ImportError:
        dask = None
    if dask is not None:
        ex, extop = data("adk/adk_dims_excerpt.dcd"), data("adk/adk_closed.pdb")
        u = mda.Universe(extop, ex)
        cs = mm.CavityTracker(u.atoms, probe=1.4).run()
        cd = mm.CavityTracker(u.atoms, probe=1.4).run(parallel=2, backend="dask")
        check(np.array_equal(cd.results.betti, cs.results.betti)
              and all(np.array_equal(x, y) for x, y in zip(cd.results.volumes, cs.results.volumes))
              and cd.results.frames.tolist() == list(range(len(u.trajectory))),
              "CavityTracker parallel=2 backend='dask' equals serial (%d frames of the excerpt)"
              % len(u.trajectory))
        expect(lambda: mm.CavityTracker(u.atoms).run(parallel=2, backend="spark"), ValueError,
               "backend", "CavityTracker: unknown backend")
    else:
        print("CavityTracker backend='dask': python3-dask is not installed", file=sys.stderr)
    gro = shared("gromacs/cobrotoxin.xtc")
    if gro:
        gtop = shared("gromacs/cobrotoxin.pdb")
        ref = cli_json("track", gro, "--top", gtop, "--json")
        ct = mm.CavityTracker(mda.Universe(gtop, gro).atoms).run()
        check(ct.results.betti.tolist() == [f["betti"] for f in ref["frames"]],
              "CavityTracker cobrotoxin XTC (MDAnalysis): Betti numbers equal the CLI's reading "
              "the XTC: %s" % ct.results.betti.tolist())
    else:
        skipped("python: CavityTracker on the GROMACS XTC")
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    mu = mm.morph_universe(mda.Universe(a), mda.Universe(b), frames=5)
    check(len(mu.trajectory) == 5 and mu.atoms.n_atoms == 1656
          and mu.morph_report["match"]["mode"] == "names",
          "morph_universe: an in-memory Universe of 5 frames")
    mu.trajectory[-1]
    pairs = np.array(mu.morph_report["pairs"])
    ub = mda.Universe(b).atoms.positions
    mine = mm.structure_of(mda.Universe(b).atoms).atoms["index"]
    check(np.allclose(mu.atoms.positions, ub[mine[pairs[:, 1]]], atol=1e-3),
          "morph_universe: its last frame is B's atoms through the report's pairs")


def expect(fn, exc, text, what):
    try:
        fn()
    except exc as e:
        return check(text in str(e), "%s: message %r has %r" % (what, str(e), text))
    except Exception as e:  # noqa: BLE001
        return check(False, "%s: %s instead of %s" % (what, type(e).__name__, exc.__name__))
    return check(False, "%s: no exception" % what)


def cli_message(*args):
    return cli(*args).stderr.strip().splitlines()[0].split(": ", 1)[1]


def test_errors():
    with tempfile.TemporaryDirectory() as d:
        missing = os.path.join(d, "missing.pdb")
        expect(lambda: molmorph.read(missing), OSError, cli_message("voids", missing),
               "missing file: OSError with the CLI's message")
        bad = os.path.join(d, "bad.pdb")
        with open(bad, "w") as f:
            f.write("ATOM      1  CA  ALA A   1      1.000  abc     3.000  1.00  0.00           C\n")
        expect(lambda: molmorph.read(bad), ValueError, cli_message("voids", bad),
               "malformed PDB: ValueError with the CLI's message")
        check(":1:" in cli_message("voids", bad), "malformed PDB: the message names file:line")
        os.mkdir(os.path.join(d, "dir.pdb"))
        expect(lambda: molmorph.read(os.path.join(d, "dir.pdb")), OSError, "dir.pdb",
               "a directory: OSError")
    path = data("pdb/1ATP.pdb")
    expect(lambda: molmorph.read(path, select="protein and nme CA"), ValueError, "column",
           "bad selection: ValueError naming the column")
    expect(lambda: molmorph.read(path, model=7), ValueError, "model", "missing model: ValueError")
    expect(lambda: molmorph.voids(path, probe=-1), ValueError, "probe", "probe -1: ValueError")
    s = molmorph.read(data("adk/adk_closed.pdb"))
    expect(lambda: molmorph.morph(s, s, frames=1), ValueError, "frames", "frames=1: ValueError")
    expect(lambda: molmorph.morph(s, s, match="bogus"), ValueError, "match", "match: ValueError")
    expect(lambda: molmorph.track([np.zeros((3, 3))], structure=s), ValueError, "(1656, 3)",
           "wrong frame shape: ValueError")
    expect(lambda: molmorph.track([], structure=s), ValueError, "no frames", "no frames")
    expect(lambda: molmorph.voids(object()), TypeError, "Structure", "not a structure")


def rss_kb():
    for ln in open("/proc/self/status"):
        if ln.startswith("VmRSS:"):
            return int(ln.split()[1])
    return 0


def heap_bytes():
    """Bytes the C heap has handed out and not taken back, all arenas
    (glibc's mallinfo2: in-use chunks plus mmapped ones), or None."""
    import ctypes

    class Info(ctypes.Structure):
        _fields_ = [(f, ctypes.c_size_t) for f in ("arena", "ordblks", "smblks", "hblks",
                    "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]
    try:
        fn = ctypes.CDLL(None).mallinfo2
    except (OSError, AttributeError):
        return None
    fn.restype = Info
    m = fn()
    return m.uordblks + m.hblkhd


def test_leaks():
    # What leaks is counted, not guessed from RSS: C heap bytes in use
    # (mallinfo2), Python's allocated blocks, the structure's refcount.
    # RSS is checked only loosely: a fresh machine with transparent huge
    # pages may map 2 MB at once.  The voids loop uses four spheres around
    # one tiny void (the same wrapper code as C60's, 1/150 of its time).
    import gc
    c60 = os.path.join(ROOT, "data", "c60.pdb")
    s = molmorph.read(c60)
    tet = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) / np.sqrt(2)
    q = molmorph.structure(tet, radii=np.full(4, 1.16))
    check(molmorph.voids(q, probe=0).betti == (1, 0, 1), "leak loop's input: one void")

    def calls(n):
        for k in range(n):
            v = molmorph._core.voids(q._core, probe=0.0)
            x = s.xyz
            t = molmorph._core.read(c60)
            a = t.atoms()
            u = molmorph._core.tunnels(q._core, probe=0.0)
            p = molmorph._core.persistence(q._core, probe=0.0)
            if k % 10 == 0:   # a streamed track of two frames (0.2 ms): every 10th
                u = molmorph._core.track_stream(q._core, iter([tet, tet]), probe=0.0)
            del v, x, t, a, u, p
    calls(1000)
    gc.collect()
    before, refs, blocks, heap = rss_kb(), sys.getrefcount(q._core), sys.getallocatedblocks(), \
        heap_bytes()
    calls(9000)
    gc.collect()
    grew, dblocks = rss_kb() - before, sys.getallocatedblocks() - blocks
    dheap = heap_bytes() - heap if heap is not None else 0
    check(dheap < 64 * 1024 and dblocks < 200 and grew < 4096
          and sys.getrefcount(q._core) == refs,
          "10,000 calls of read, atoms, voids, xyz, tunnels, persistence (1,000 of "
          "track_stream): C heap grew %d bytes (< 64 kB, i.e. "
          "< 8 bytes a call), Python blocks %d (< 200), RSS %d kB (< 4 MB), refcount flat"
          % (dheap, dblocks, grew))


def test_render():
    import matplotlib.image
    c60 = os.path.join(ROOT, "data", "c60.pdb")
    img = molmorph.render(c60, size=(160, 120))
    with tempfile.TemporaryDirectory() as d:
        r = cli("render", c60, "--size", "160x120", "-q", "-o", d + "/c.png")
        ref = (matplotlib.image.imread(d + "/c.png") * 255 + 0.5).astype(np.uint8)
        out = molmorph.render(c60, out=d + "/p.png", size=(160, 120))
        same = open(out, "rb").read() == open(d + "/c.png", "rb").read()
    check(r.returncode == 0 and img.shape[:2] == (120, 160) and img.dtype == np.uint8
          and np.array_equal(img, ref) and same,
          "render: an H×W×C uint8 array and a PNG file, the CLI's image pixel for pixel")
    check(len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 10,
          "render: the image is not blank")
    expect(lambda: molmorph.render(os.path.join(ROOT, "missing.pdb")), ValueError, "missing.pdb",
           "render of a missing file: the CLI's message")


def test_install():
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["make", "-s", "-C", ROOT, "install", "PREFIX=" + d], env=env,
                           capture_output=True, text=True)
        check(r.returncode == 0, "make install: " + r.stderr[-500:])
        pyd = os.path.join(d, "lib", "python3", "dist-packages")
        r = subprocess.run([sys.executable, "-c", "import molmorph, molmorph.mda; "
                            "print(molmorph.__file__, molmorph.voids(%r).betti)"
                            % os.path.abspath(data("pdb/1ATP.pdb"))],
                           env=dict(env, PYTHONPATH=pyd), capture_output=True, text=True, cwd="/")
        check(r.returncode == 0 and r.stdout.startswith(pyd),
              "installed package imports from PREFIX: %s %s" % (r.stdout, r.stderr[-300:]))


if __name__ == "__main__":
    for t in (test_read, test_voids, test_cavities, test_track_stream, test_track, test_morph, test_mda, test_errors, test_leaks,
              test_render, test_install):
        try:
            t()
        except Exception:   # one broken part must not hide the others' results
            import traceback
            check(False, "%s raised:\n%s" % (t.__name__, traceback.format_exc()))
    sys.exit(report())
