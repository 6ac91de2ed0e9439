"""What molmorph writes, judged by the tools that read it: every PDB we
write (trajectories, topologies, reports' PDB) passes Biopython's strict
parser with warnings as errors and gemmi; a DCD with the topology written
beside it is read frame by frame by MDAnalysis and PyMOL with the
coordinates of the PDB trajectory; .pdb.gz is read by gemmi; 9,999 models
are written and 10,000 refused; unknown extensions exit 1 naming the
accepted ones and leave nothing; the extension picks the report format;
TER ends every polymer chain; insertion codes reach text, JSON and CSV; the
spheres exported as xyzr give the same voids as the structure itself."""
import json
import os
import subprocess
import sys
import tempfile
import warnings

import gemmi
import numpy as np
from oracle import check, report, data, MOLMORPH  # noqa: E402

CLOSED, OPEN = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
ATP = data("pdb/1ATP.pdb")
OSM = data("odd/1osm.pdb.gz")
DCD = data("adk/adk_dims_excerpt.dcd")


def run(*args):
    return subprocess.run([MOLMORPH, *args], capture_output=True, text=True)


def strict_biopython(path, pseudo=False):
    """Biopython's strict parser with every warning an error; the models.
    pseudo: the void pseudo-atoms (VOI) carry the PDB's unknown element X,
    which Biopython always warns about; that warning alone is let through,
    any other still fails."""
    from Bio.PDB import PDBParser
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always" if pseudo else "error")
        try:
            s = PDBParser(PERMISSIVE=False, QUIET=False).get_structure("x", path)
        except Exception as e:  # noqa: BLE001 - any refusal is the answer
            print(f"  biopython on {path}: {e!r}", file=sys.stderr)
            return -1
    other = [str(w.message) for w in seen if "(name=VOI) with given element 'X'" not in str(w.message)
             and issubclass(w.category, Warning) and "Bio" in w.category.__module__]
    if other:
        print(f"  biopython on {path}: {other[:2]}", file=sys.stderr)
        return -1
    return len(s)


def gemmi_frames(path):
    st = gemmi.read_structure(path)
    return [np.array([a.pos.tolist() for ch in m for r in ch for a in r]) for m in st]


def test_trajectories(d):
    base = os.path.join(d, "m")
    outs = {}
    for ext in (".pdb", ".pdb.gz", ".xyz"):
        p = run("morph", CLOSED, OPEN, "--frames", "5", "-o", base + ext, "-q")
        check(p.returncode == 0, f"morph -o m{ext} (exit {p.returncode}, {p.stderr.strip()!r})")
        outs[ext] = base + ext
    outs[".dcd"] = os.path.join(d, "t.dcd")
    ref = gemmi_frames(outs[".pdb"])
    check(len(ref) == 5, f"gemmi reads 5 models from the PDB trajectory ({len(ref)})")
    check(strict_biopython(outs[".pdb"]) == 5, "Biopython's strict parser reads the trajectory")
    gz = gemmi_frames(outs[".pdb.gz"])
    check(len(gz) == 5 and all(np.array_equal(a, b) for a, b in zip(gz, ref)),
          "gemmi reads the .pdb.gz: the same 5 models and coordinates as the .pdb")
    with open(outs[".pdb.gz"], "rb") as f:
        check(f.read(2) == b"\x1f\x8b", ".pdb.gz is gzip")
    top = os.path.join(d, "t.pdb")
    p = run("morph", CLOSED, OPEN, "--frames", "5", "-o", outs[".dcd"], "-q")
    check(p.returncode == 0 and os.path.exists(top), "morph -o t.dcd writes t.pdb beside it")
    check(strict_biopython(top) == 1, "Biopython's strict parser reads the DCD's topology")
    import MDAnalysis as mda
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(top, outs[".dcd"])
        frames = [ts.positions.astype(float).copy() for ts in u.trajectory]
    check(len(frames) == 5 and len(u.atoms) == len(ref[0]),
          f"MDAnalysis reads 5 frames of {len(ref[0])} atoms ({len(frames)}, {len(u.atoms)})")
    dev = max(float(np.abs(a - b).max()) for a, b in zip(frames, ref)) if frames else 1e9
    check(dev < 1e-3, f"MDAnalysis: DCD frames = PDB models to 1e-3 Å (max {dev:.2e})")
    pml = (f"set retain_order, 1\nload {top}, m\nload_traj {outs['.dcd']}, m, state=1\n"
           "print('STATES', cmd.count_states('m'))\n"
           "python\n"
           "for k in range(1, cmd.count_states('m') + 1):\n"
           "    print('XYZ', k, ' '.join(map(str, cmd.get_coords('m', k).ravel())))\n"
           "python end\n")
    q = subprocess.run(["env", "PATH=/usr/bin:/bin", "pymol", "-cq", "-d", pml],
                       capture_output=True, text=True, timeout=300)
    states = [ln for ln in q.stdout.splitlines() if ln.startswith("STATES")]
    check(states and states[0].split()[1] == "5", f"PyMOL loads 5 DCD states ({states})")
    xyz = {int(ln.split()[1]): np.array([float(v) for v in ln.split()[2:]])
           for ln in q.stdout.splitlines() if ln.startswith("XYZ")}
    dev = max((float(np.abs(xyz[k] - ref[k - 1].ravel()).max()) for k in xyz), default=1e9)
    check(len(xyz) == 5 and dev < 1e-3, f"PyMOL: every DCD state has the PDB model's coordinates "
          f"(max {dev:.2e})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ux = mda.Universe(outs[".xyz"])
        xf = [ts.positions.astype(float).copy() for ts in ux.trajectory]
    dev = max(float(np.abs(a - b).max()) for a, b in zip(xf, ref)) if len(xf) == 5 else 1e9
    check(dev < 1e-3, f"MDAnalysis reads the XYZ trajectory as the PDB one ({dev:.2e})")


def test_model_limit(d):
    """9,999 models are written (and gemmi reads them), 10,000 refused with
    the alternatives named; a DCD takes them."""
    small = os.path.join(d, "small.pdb")
    with open(small, "w") as f:
        for i, (n, el) in enumerate((("N", "N"), ("CA", "C"), ("C", "C"), ("O", "O"))):
            f.write("ATOM  %5d  %-3s ALA A   1    %8.3f%8.3f%8.3f  1.00  0.00          %2s\n"
                    % (i + 1, n, 1.5 * i, 0.3 * i, 0.0, el))
    big = os.path.join(d, "big.pdb")
    p = run("morph", small, small, "--frames", "9999", "-o", big, "-q")
    st = gemmi.read_structure(big) if p.returncode == 0 else []
    check(p.returncode == 0 and len(st) == 9999, f"9,999 models written, gemmi reads them "
          f"(exit {p.returncode}, {len(st)})")
    check(strict_biopython(big) == 9999, "Biopython's strict parser reads 9,999 models")
    over = os.path.join(d, "over.pdb")
    p = run("morph", small, small, "--frames", "10000", "-o", over, "-q")
    check(p.returncode == 1 and "9999" in p.stderr and ".dcd" in p.stderr and ".cif" in p.stderr
          and not os.path.exists(over), f"10,000 PDB models: exit 1 naming DCD/XTC/mmCIF, no file "
          f"({p.returncode}, {p.stderr.strip()!r})")
    p = run("morph", small, small, "--frames", "10000", "-o", os.path.join(d, "over.dcd"), "-q")
    import MDAnalysis as mda
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n = len(mda.Universe(over, os.path.join(d, "over.dcd")).trajectory) if not p.returncode else 0
    check(n == 10000, f"10,000 frames go to a DCD (MDAnalysis reads {n})")


def test_extensions(d):
    cases = [("morph", CLOSED, OPEN, "--frames", "2", "-o"), ("track", CLOSED, OPEN, "-o"),
             ("voids", CLOSED, "-o"), ("spheres", CLOSED, "-o"),
             ("hierarchy", CLOSED, "--level", "1", "-o"), ("voids", CLOSED, "--pdb"),
             ("morph", CLOSED, OPEN, "--frames", "2", "--report")]
    for args in cases:
        bad = os.path.join(d, "out.foo")
        p = run(*args, bad, "-q")
        check(p.returncode == 1 and "'.foo'" in p.stderr and (".pdb" in p.stderr or ".json"
              in p.stderr or ".xyzr" in p.stderr) and not os.path.exists(bad),
              f"{args[0]} {args[-1]} out.foo: exit 1 naming the accepted extensions, no file "
              f"({p.returncode}, {p.stderr.strip()!r})")
    p = run("morph", CLOSED, OPEN, "--frames", "2", "-o", os.path.join(d, "m.PDB"), "-q")
    check(p.returncode == 0, "extensions are matched regardless of case")
    t = {}
    for ext in ("csv", "json", "txt"):
        out = os.path.join(d, "t." + ext)
        p = run("track", CLOSED, OPEN, "-o", out, "-q")
        with open(out) as f:
            t[ext] = f.read()
    check(t["csv"].startswith("frame,label,beta0"), "track -o t.csv writes CSV without --csv")
    check(isinstance(json.loads(t["json"]).get("frames"), list), "track -o t.json writes JSON")
    check(t["txt"].startswith("cavities that hold a 1.4 Å probe") and CLOSED in t["txt"].splitlines()[0],
          "track -o t.txt writes the text summary")
    p = run("track", CLOSED, OPEN, "--json", "-o", os.path.join(d, "x.csv"), "-q")
    check(p.returncode == 1 and "--json" in p.stderr, "track --json -o x.csv: exit 1")
    p = run("voids", CLOSED, "-o", os.path.join(d, "v.json"), "-q")
    with open(os.path.join(d, "v.json")) as f:
        check("betti" in json.load(f), "voids -o v.json writes JSON without --json")


def test_no_partial(d):
    """A DCD whose topology cannot be written leaves neither file."""
    out = os.path.join(d, "np.dcd")
    os.mkdir(os.path.join(d, "np.pdb"))
    p = run("morph", CLOSED, OPEN, "--frames", "3", "-o", out, "-q")
    left = [n for n in os.listdir(d) if n.startswith("np") or ".tmp" in n]
    check(p.returncode == 2 and left == ["np.pdb"] and os.path.isdir(os.path.join(d, "np.pdb")),
          f"topology unwritable: exit 2, no DCD and no temporary left ({p.returncode}, {left})")


def test_ter(d):
    """TER after the last ATOM record of each polymer chain of 1ATP (E with
    phosphoresidues inside, I), as gemmi sees its chains; strict readers
    take the file."""
    out = os.path.join(d, "atp.pdb")
    p = run("voids", ATP, "--pdb", out, "-q")
    with open(out) as f:
        lines = f.read().splitlines()
    check(p.returncode == 0 and all(len(ln) == 80 for ln in lines),
          "every record of the PDB output has 80 columns (END included)")
    ter = [i for i, ln in enumerate(lines) if ln.startswith("TER")]
    st = gemmi.read_structure(ATP)
    st.setup_entities()
    polymers = [ch.name for ch in st[0] if ch.get_polymer()]
    last_atom = {}
    for i, ln in enumerate(lines):
        if ln.startswith("ATOM"):
            last_atom[ln[21]] = i
    want = sorted(last_atom[c] + 1 for c in polymers)
    check(ter == want, f"TER right after the last ATOM of each polymer chain {polymers} "
          f"({ter} vs {want})")
    own = os.path.join(d, "adk_voids.pdb")
    run("voids", CLOSED, "--probe", "0", "--pdb", own, "-q")
    check(strict_biopython(own, pseudo=True) == 1, "Biopython's strict parser reads voids --pdb")
    g = gemmi.read_structure(out)
    check({ch.name for ch in g[0]} >= set(polymers), "gemmi reads voids --pdb with its chains")
    tp = os.path.join(d, "tracks.pdb.gz")
    p = run("track", CLOSED, OPEN, "--pdb", tp, "-o", os.path.join(d, "t.txt"), "-q")
    check(p.returncode == 0 and len(gemmi.read_structure(tp)) == 2,
          "track --pdb .pdb.gz: gemmi reads one model per frame")
    plain = os.path.join(d, "tracks.pdb")
    run("track", CLOSED, OPEN, "--pdb", plain, "-o", os.path.join(d, "t.txt"), "-q")
    check(strict_biopython(plain, pseudo=True) == 2, "Biopython's strict parser reads track --pdb")


def label(r, ch):
    ic = r.seqid.icode.strip()
    return f"{r.name} {r.seqid.num}{ic}:{ch.name}"


def test_icode(d):
    """1OSM has insertion codes (163A-163J); with probe 0.6 voids are lined
    by them.  Each void atom's residue, as gemmi reads it by serial, must
    appear with its icode in JSON, text and CSV."""
    st = gemmi.read_structure(OSM)
    by_serial = {a.serial: (r, ch) for ch in st[0] for r in ch for a in r}
    j = json.loads(run("voids", OSM, "--probe", "0.6", "--json", "-q").stdout)
    atoms = [a for v in j["voids"] for a in v["atoms"]]
    ok = all(a["icode"] == by_serial[a["serial"]][0].seqid.icode.strip() for a in atoms)
    with_ic = {label(*by_serial[a["serial"]]) for a in atoms if by_serial[a["serial"]][0].seqid.icode.strip()}
    check(atoms and ok and with_ic, f"JSON atoms carry gemmi's icode ({len(with_ic)} residues with one)")
    listed = {r for v in j["voids"] for r in v["lining_residues"]}
    check(with_ic <= listed, f"JSON lining_residues name them with the icode ({sorted(with_ic)[:3]})")
    text = run("voids", OSM, "--probe", "0.6", "-q").stdout
    check(all(x in text for x in (s.split(" ", 1)[1] for s in with_ic)),
          "the text report names residues as 163B:A")
    csv = run("track", OSM, OSM, "--probe", "0.6", "--csv", "-q").stdout
    check(all(s in csv for s in with_ic), "the CSV lining_residues column carries the icode")


def voids_json(*args):
    p = run("voids", *args, "--json", "-q")
    j = json.loads(p.stdout)
    return j["betti"], [(v["volume"], v["area"]) for v in j["voids"]]


def test_xyzr_roundtrip(d):
    """The spheres exported as xyzr give the same Betti numbers and the same
    void volumes and areas (to the last bit) as the input they came from,
    including float32 DCD frames, which 4 decimals did not keep."""
    cases = [([CLOSED], "0"), ([ATP], "1.4"), ([OSM], "0.6"),
             ([DCD, "--top", CLOSED, "--frame", "3"], "0"),
             ([DCD, "--top", CLOSED, "--frame", "2"], "1.4")]
    for src, probe in cases:
        x = os.path.join(d, "s.xyzr")
        run("spheres", *src, "--probe", probe, "-o", x)
        a = voids_json(*src, "--probe", probe)
        b = voids_json(x, "--probe", "0")  # the xyzr radii hold the probe already
        check(a == b and a[1], f"{os.path.basename(src[0])} {' '.join(src[1:])} probe {probe}: "
              f"xyzr gives betti {b[0]} and {len(b[1])} voids as the input ({a[0]}, {len(a[1])})")
        h = os.path.join(d, "h.xyzr")
        p = run("hierarchy", *src, "--level", "1", "-o", h, "--probe", probe)
        with open(h) as f:
            rows = [ln.split() for ln in f]
        check(p.returncode == 0 and rows and all(len(r) == 4 for r in rows),
              "hierarchy --level -o writes xyzr")


def main():
    with tempfile.TemporaryDirectory() as d:
        for t in (test_trajectories, test_model_limit, test_extensions, test_no_partial, test_ter,
                  test_icode, test_xyzr_roundtrip):
            sub = os.path.join(d, t.__name__)
            os.mkdir(sub)
            try:
                t(sub)
            except Exception as e:  # noqa: BLE001 - an unreadable output fails, not crashes
                check(False, f"{t.__name__}: {e!r}")
    return report()


if __name__ == "__main__":
    sys.exit(main())
