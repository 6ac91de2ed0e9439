"""Hostile and unusual inputs, each against something we did not write.

Pipes and FIFOs without a telling name are read whole (atom counts as gemmi
counts them from the same bytes); a UTF-8 byte-order mark costs no atom (PDB
and XYZ); a line longer than 1 MiB (a small gzip member that expands to one
huge line) is refused with file:line; absurd XYZR numbers are refused at read
time instead of crashing the exact arithmetic; the PDB writer writes the
extreme coordinates that fit (gemmi reads them back) and refuses those that
do not, leaving no output file; DCD headers that the body contradicts are
errors, while a cut last frame and a wrong header frame count are warnings,
and the frames read are MDAnalysis's; `info` on an all-water file reports
kept 0 while commands that need atoms refuse.
"""
import gzip
import os
import struct
import subprocess
import sys
import tempfile
import threading
import zlib

import gemmi
import numpy as np
from oracle import check, report, MOLMORPH, BUILD, data  # noqa: E402

CONVERT = os.path.join(BUILD, "tools", "mmconvert")


def run(*args, stdin=None):
    return subprocess.run([MOLMORPH, *args], input=stdin, capture_output=True, timeout=120)


def pdb_text(n):
    """n carbon atoms on a grid, 81-byte records: well over 32 KiB for n >= 500."""
    lines = []
    for i in range(n):
        x, y, z = (i % 20) * 1.6, (i // 20 % 20) * 1.6, (i // 400) * 1.6
        lines.append("ATOM  %5d  CA  ALA A%4d    %8.3f%8.3f%8.3f  1.00  0.00           C"
                     % (i % 99999 + 1, i % 9999 + 1, x, y, z))
    return "\n".join(lines) + "\nEND\n"


def info_atoms(res):
    import json
    return json.loads(res.stdout)["atoms"] if res.returncode == 0 else None


def gemmi_count(text, tmp):
    p = os.path.join(tmp, "oracle.pdb")
    with open(p, "w") as f:
        f.write(text)
    return gemmi.read_structure(p)[0].count_atom_sites()


def test_pipes(tmp):
    text = pdb_text(3000)
    want = gemmi_count(text, tmp)
    check(want == 3000, f"gemmi reads the 3000 atoms ({want})")
    res = run("info", "/dev/stdin", "--json", stdin=text.encode())
    check(info_atoms(res) == want, f"/dev/stdin on a pipe: {info_atoms(res)} atoms, gemmi {want}"
          f" ({res.stderr.decode().strip()})")
    fifo = os.path.join(tmp, "input")   # no extension: the format is sniffed
    os.mkfifo(fifo)

    def feed():
        with open(fifo, "w") as f:
            f.write(text)
    t = threading.Thread(target=feed)
    t.start()
    res = run("info", fifo, "--json")
    t.join()
    check(info_atoms(res) == want, f"FIFO: {info_atoms(res)} atoms, gemmi {want}")
    # An XYZR stream sniffed from a pipe keeps its first sphere.
    xyzr = "".join(f"{i * 2.5} 0 0 1.5\n" for i in range(4000))
    res = run("spheres", "/dev/stdin", stdin=xyzr.encode())
    rows = res.stdout.decode().splitlines()
    check(res.returncode == 0 and len(rows) == 4000 and rows[0].split()[0] in ("0", "0.000", "0.0000"),
          f"XYZR on a pipe: {len(rows)} spheres, first {rows[:1]}")


def test_bom(tmp):
    text = pdb_text(50)
    p = os.path.join(tmp, "bom.pdb")
    with open(p, "wb") as f:
        f.write(b"\xef\xbb\xbf" + text.encode())
    res = run("info", p, "--json")
    want = gemmi_count(text, tmp)
    check(info_atoms(res) == want, f"PDB with a BOM: {info_atoms(res)} atoms, gemmi {want}")
    p = os.path.join(tmp, "bom.xyz")
    with open(p, "wb") as f:
        f.write(b"\xef\xbb\xbf3\nwater\nO 0 0 0\nH 0.96 0 0\nH -0.24 0.93 0\n")
    res = run("info", p, "--json", "--keep-hydrogens")
    check(info_atoms(res) == 3, f"XYZ with a BOM: {info_atoms(res)} atoms "
          f"({res.stderr.decode().strip()})")


def test_long_line(tmp):
    p = os.path.join(tmp, "bomb.pdb.gz")
    raw = b"ATOM  " + b"9" * (64 << 20)   # 64 MiB on one line, about 64 KiB compressed
    with open(p, "wb") as f:
        f.write(gzip.compress(raw, compresslevel=9))
    check(os.path.getsize(p) < 200_000, "the bomb is small")
    res = run("info", p)
    err = res.stderr.decode()
    check(res.returncode == 2 and f"{p}:1: line longer than 1048576 bytes" in err,
          f"one 64 MiB line: exit {res.returncode}, {err.strip()}")
    # A line just under the cap is read (and then rejected as a PDB record for what it is).
    p = os.path.join(tmp, "long.pdb")
    with open(p, "w") as f:
        f.write("REMARK " + "x" * ((1 << 20) - 8) + "\n" + pdb_text(5))
    res = run("info", p, "--json")
    check(info_atoms(res) == 5, f"a 1 MiB REMARK is fine: {res.stderr.decode().strip()}")


def test_numbers(tmp):
    for name, text, what in [("r.xyzr", "0 0 0 1e300\n1 0 0 1\n", "radius 1e+300"),
                             ("x.xyzr", "1e300 0 0 1\n1 0 0 1\n", "coordinate 1e+300"),
                             ("x.xyz", "2\n\nC 0 0 0\nC -2e7 0 0\n", "coordinate -2e+07")]:
        p = os.path.join(tmp, name)
        with open(p, "w") as f:
            f.write(text)
        res = run("voids", p)
        err = res.stderr.decode()
        check(res.returncode == 2 and what in err and f"{p}:" in err,
              f"{name}: exit {res.returncode}, {err.strip()}")


def xyz_file(path, xs):
    with open(path, "w") as f:
        f.write(f"{len(xs)}\n\n" + "".join(f"C {x:.4f} 0.5 0.25\n" for x in xs))


def test_pdb_range(tmp):
    src, out = os.path.join(tmp, "edge.xyz"), os.path.join(tmp, "edge.pdb")
    edge = [-999.999, 9999.999, -999.9994, 9999.9994, 0.0]
    xyz_file(src, edge)
    res = subprocess.run([CONVERT, src, "pdb", out], capture_output=True)
    check(res.returncode == 0, f"the widest coordinates that fit: {res.stderr.decode().strip()}")
    if res.returncode == 0:
        got = [a.pos.x for r in gemmi.read_structure(out)[0][0] for a in r]
        check(np.allclose(got, edge, atol=6e-4), f"gemmi reads back {got}")
    for x in (-1000.0, -999.9996, 10000.0, 9999.9996):
        xyz_file(src, [0.0, x])
        bad = os.path.join(tmp, "bad.pdb")
        res = subprocess.run([CONVERT, src, "pdb", bad], capture_output=True)
        check(res.returncode != 0 and b"does not fit the PDB coordinate field" in res.stderr
              and b"atom 2" in res.stderr, f"x = {x}: {res.returncode} {res.stderr.decode().strip()}")
    # A morph whose frames leave the PDB range is refused whole; XYZ takes it.
    a, b = os.path.join(tmp, "a.xyz"), os.path.join(tmp, "b.xyz")
    xyz_file(a, [0.0, 1.5, 3.0])
    xyz_file(b, [20000.0, 20001.5, 20003.0])
    out = os.path.join(tmp, "far.pdb")
    res = run("morph", a, b, "--match", "shape", "--frames", "3", "-o", out)
    check(res.returncode == 2 and b"does not fit the PDB coordinate field" in res.stderr
          and not os.path.exists(out) and not [f for f in os.listdir(tmp) if "far.pdb" in f],
          f"far morph to PDB: exit {res.returncode} {res.stderr.decode().strip()}, "
          f"files {os.listdir(tmp)}")
    res = run("morph", a, b, "--match", "shape", "--frames", "3", "-o", os.path.join(tmp, "far.xyz"))
    check(res.returncode == 0, f"the same morph to XYZ: {res.stderr.decode().strip()}")


def test_shape_bonds(tmp):
    """4 atoms shape-matched onto AdK: 1656 one-to-many pairs.  Particles are
    bonded only when bonded on both sides, so the bonds are at most B's
    (each B atom is in one pair); copying A's bonds to every pair of copies
    gave 547,241."""
    top = data("adk/adk_open.pdb")
    four = os.path.join(tmp, "four.pdb")
    heavy = [l for l in open(data("adk/adk_closed.pdb"))
             if l.startswith("ATOM") and l[12:16].strip()[0] != "H"][:4]
    with open(four, "w") as f:
        f.writelines(heavy)
    rep = os.path.join(tmp, "r.json")
    res = run("morph", four, top, "--match", "shape", "--frames", "2", "-o",
              os.path.join(tmp, "m.pdb"), "--report", rep)
    import json
    ok = res.returncode == 0
    r = json.load(open(rep)) if ok else {}
    pairs = len(r.get("pairs", []))
    check(ok and pairs == 1656 and 0 < r["bonds"] <= pairs, f"4 atoms -> AdK: exit "
          f"{res.returncode}, {r.get('bonds')} bonds for {pairs} pairs")


def record(payload):
    return struct.pack("<i", len(payload)) + payload + struct.pack("<i", len(payload))


def dcd(path, frames, natoms, cells=False, four_d=False, nset=None, cut=0):
    """A CHARMM DCD written field by field (its layout as MDAnalysis documents it)."""
    ic = [0] * 20
    ic[0] = len(frames) if nset is None else nset
    ic[1], ic[2], ic[3] = 1, 1, len(frames)
    ic[10], ic[11], ic[19] = int(cells), int(four_d), 24
    head = b"CORD" + struct.pack("<9i", *ic[:9]) + struct.pack("<f", 1.0) + struct.pack("<10i", *ic[10:])
    body = record(head) + record(struct.pack("<i", 1) + b"REMARKS crafted".ljust(80))
    body += record(struct.pack("<i", natoms))
    for fr in frames:
        if cells:
            body += record(struct.pack("<6d", 30, 90, 40, 90, 90, 50))
        for axis in range(3):
            body += record(struct.pack(f"<{natoms}f", *fr[:, axis]))
    with open(path, "wb") as f:
        f.write(body[:len(body) - cut])


def test_dcd(tmp):
    import MDAnalysis as mda
    n = 5
    top = os.path.join(tmp, "top.pdb")
    with open(top, "w") as f:
        f.write(pdb_text(n))
    rng = np.random.default_rng(7)
    frames = [rng.uniform(-20, 20, (n, 3)).astype(np.float32) for _ in range(7)]
    # 3-D body, header claims 4 dimensions: 21 records are not frames of 4.
    p = os.path.join(tmp, "fourd.dcd")
    dcd(p, frames, n, four_d=True)
    res = run("spheres", p, "--top", top, "--frame", "1")
    err = res.stderr.decode()
    check(res.returncode == 2 and "4 dimensions" in err and p in err,
          f"4-D header on a 3-D body: exit {res.returncode}, {err.strip()}")
    # Cells announced but absent.
    p = os.path.join(tmp, "nocell.dcd")
    dcd(p, frames, n)
    with open(p, "r+b") as f:
        f.seek(8 + 40)
        f.write(struct.pack("<i", 1))
    res = run("spheres", p, "--top", top)
    check(res.returncode == 2 and b"record 1 holds 20 bytes" in res.stderr,
          f"cell flag without cells: {res.stderr.decode().strip()}")
    # Consistent but cut and with a wrong NSET: warnings, frames as MDAnalysis reads them.
    p = os.path.join(tmp, "cut.dcd")
    dcd(p, frames, n, cells=True, nset=500, cut=9)
    u = mda.Universe(top, p)
    res = run("spheres", p, "--top", top, "--frame", "6")
    err = res.stderr.decode()
    check(res.returncode == 0 and "last frame is cut short" in err
          and "header claims 500 frames, the file holds 6" in err, f"warnings: {err.strip()}")
    check(len(u.trajectory) == 6, f"MDAnalysis reads {len(u.trajectory)} frames")
    u.trajectory[5]
    ours = np.array([[float(v) for v in l.split()[:3]] for l in res.stdout.decode().splitlines()])
    check(ours.shape == (n, 3) and np.allclose(ours, u.atoms.positions, atol=1e-3),
          "frame 6 as MDAnalysis reads it")
    res = run("spheres", p, "--top", top, "--frame", "6", "-q")
    check(res.returncode == 0 and res.stderr == b"", "-q silences the warnings")


def test_all_water(tmp):
    p = os.path.join(tmp, "water")
    with open(p + ".pdb", "w") as f:
        for i in range(3):
            f.write("HETATM%5d  O   HOH W%4d    %8.3f%8.3f%8.3f  1.00  0.00           O\n"
                    % (i + 1, i + 1, 3.0 * i, 0, 0))
    res = run("info", p + ".pdb", "--json")
    import json
    ok = res.returncode == 0
    check(ok and json.loads(res.stdout)["policy"]["kept"] == 0
          and json.loads(res.stdout)["policy"]["dropped_water"] == 3,
          f"info on water only: exit {res.returncode} {res.stderr.decode().strip()}")
    res = run("info", p + ".pdb")
    check(res.returncode == 0 and b"kept 0" in res.stdout, "the table says kept 0")
    for cmd in ("voids", "hierarchy", "spheres"):
        res = run(cmd, p + ".pdb")
        check(res.returncode == 2 and b"no atoms left after the atom policy" in res.stderr,
              f"{cmd} refuses: exit {res.returncode}")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for t in (test_pipes, test_bom, test_long_line, test_numbers, test_pdb_range, test_dcd,
                  test_all_water, test_shape_bonds):
            d = os.path.join(tmp, t.__name__)
            os.mkdir(d)
            t(d)
    return report()


if __name__ == "__main__":
    sys.exit(main())
