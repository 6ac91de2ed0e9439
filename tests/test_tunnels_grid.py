#!/usr/bin/python3
"""`molmorph tunnels` against an independent grid, and its command line.

The oracle knows nothing of the triangulation: the probe-centre free space
{x : min_i |x - c_i| - r_i >= q} sampled on a grid (scipy's cKDTree for the
distances), and its beta1 from the Euler characteristic of the union of
free voxels (closed cubes: V - E + F - C), its components (ndimage.label,
26-connected) and the bounded components of the solid (6-connected):
beta1 = beta0 + beta2 - chi.

1. A bracelet (two rings of 24 equal balls): one tunnel, bottleneck R - r;
   the grid has beta1 1 just below the reported bottleneck and 0 just above.
2. A hollow shell with two opposite holes: the same on both sides of the
   reported bottleneck; with one hole, no tunnel in either.
3. The (6,6) nanotube of `molmorph build-demo`: the same, and its length.
4. Every reported centreline point is at least the bottleneck away from
   every sphere (exact distances to all spheres, not the triangulation's).
5. 1ATP at 1.4: a 1.4 Å probe passes along every centreline and the
   bottleneck probe fits at its centre (distances to all atoms, unequal
   radii), and the count equals beta1.
6. The command line: --help, JSON to stdout and to a file, the text table,
   bad input (exit 2) and bad options (exit 1).
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from oracle import check, report, data, MOLMORPH  # noqa: E402

GRID = 0.15


def write_xyzr(path, s):
    with open(path, "w") as f:
        for x, y, z, r in s:
            f.write(f"{x:.10f} {y:.10f} {z:.10f} {r:.10f}\n")


def bracelet(n=24, rr=6.0, br=1.6, h=1.0):
    a = 2 * np.pi * np.arange(n) / n
    ring = np.stack([rr * np.cos(a), rr * np.sin(a)], axis=1)
    top = np.column_stack([ring, np.full(n, h), np.full(n, br)])
    bot = np.column_stack([ring, np.full(n, -h), np.full(n, br)])
    return np.vstack([top, bot])


def holed_shell(n=600, rad=12.0, cap=0.45, two=True, br=1.6):
    i = np.arange(n)
    z = 1 - (2 * i + 1) / n
    rho = np.sqrt(1 - z * z)
    phi = np.pi * (3 - math.sqrt(5)) * i
    keep = z <= math.cos(cap)
    if two:
        keep &= z >= -math.cos(cap)
    p = np.column_stack([rad * rho * np.cos(phi), rad * rho * np.sin(phi), rad * z])[keep]
    return np.column_stack([p, np.full(len(p), br)])


def clearance(spheres, pts, k=12):
    """min_i |x - c_i| - r_i over the k nearest centres (all of them for
    equal radii: the nearest centre is the nearest surface)."""
    tree = cKDTree(spheres[:, :3])
    k = min(k, len(spheres))
    d, j = tree.query(pts, k=k)
    d = np.atleast_2d(d.T).T if k == 1 else d
    j = np.atleast_2d(j.T).T if k == 1 else j
    return (d - spheres[j, 3]).min(axis=1)


def free_grid(spheres, q, h=GRID):
    """The free voxels; the box reaches past every inflated ball."""
    pad = spheres[:, 3].max() + q + 4 * h
    lo = spheres[:, :3].min(axis=0) - pad
    hi = spheres[:, :3].max(axis=0) + pad
    axes = [np.arange(lo[d], hi[d] + h, h) for d in range(3)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    k = 1 if np.ptp(spheres[:, 3]) == 0 else 12
    c = clearance(spheres, g, k).reshape(len(axes[0]), len(axes[1]), len(axes[2]))
    return c >= q


def grid_beta1(free):
    """beta1 of the free space = beta1 of the solid (Alexander duality), the
    solid as a union of closed cubes (26-connected) and the free space as
    open ones (6-connected), so that thin free passages make no spurious
    loops through cube corners: beta1 = beta0 + beta2 - chi of the solid."""
    solid = ~free
    p = np.pad(solid, 1, constant_values=False)
    cubes = int(solid.sum())
    s = (slice(None, -1), slice(1, None))
    mid = slice(1, -1)
    faces = sum(int((p[tuple(s[0] if d == e else mid for e in range(3))]
                     | p[tuple(s[1] if d == e else mid for e in range(3))]).sum())
                for d in range(3))
    edges = 0
    for d in range(3):
        acc = None
        for a in s:
            for b in s:
                idx, it = [], iter((a, b))
                for e in range(3):
                    idx.append(mid if e == d else next(it))
                acc = p[tuple(idx)] if acc is None else acc | p[tuple(idx)]
        edges += int(acc.sum())
    verts = None
    for a in s:
        for b in s:
            for c in s:
                v = p[a, b, c]
                verts = v if verts is None else verts | v
    chi = int(verts.sum()) - edges + faces - cubes
    b0 = ndimage.label(p, structure=np.ones((3, 3, 3)))[1]
    b2 = ndimage.label(~p)[1] - 1
    return b0 + b2 - chi


def test_grid_oracle(_tmp):
    """The oracle itself on voxel shapes with known beta1: a solid torus (1),
    a ball (0), and a torus with a ring through it (3: two rings joined
    where they cross make a theta-like graph of 3 independent loops)."""
    n = 60
    x, y, z = np.meshgrid(*[np.arange(n) - n / 2 + 0.5] * 3, indexing="ij")
    rho = np.hypot(x, y)
    torus = (rho - 15) ** 2 + z ** 2 <= 5 ** 2
    ball = x ** 2 + y ** 2 + z ** 2 <= 20 ** 2
    two = torus | ((np.hypot(x - 0, z) - 15) ** 2 + (y + 0) ** 2 <= 3 ** 2) & (np.abs(y) < 4)
    check(grid_beta1(~torus) == 1, f"grid oracle: solid torus beta1 {grid_beta1(~torus)}")
    check(grid_beta1(~ball) == 0, f"grid oracle: ball beta1 {grid_beta1(~ball)}")
    check(grid_beta1(~two) == 3, f"grid oracle: torus with a crossing ring beta1 "
          f"{grid_beta1(~two)}")


def run(*args, stdin=None):
    return subprocess.run([MOLMORPH, *args], capture_output=True, text=True, input=stdin)


def tunnels(path, probe, extra=()):
    r = run("tunnels", path, "--probe", str(probe), "--json", "-q", *extra)
    check(r.returncode == 0, f"tunnels {os.path.basename(path)} --probe {probe}: exit "
          f"{r.returncode} {r.stderr.strip()}")
    return json.loads(r.stdout) if r.returncode == 0 else None


def check_centreline(name, spheres, t):
    """Every centreline point at least the bottleneck from every sphere, and
    the bottleneck centre exactly that far (equal radii)."""
    for u in t["tunnels"]:
        c = clearance(spheres, np.array([u["bottleneck_center"]]), k=len(spheres))[0]
        check(abs(c - u["bottleneck_radius"]) < 1e-6, f"{name} tunnel {u['id']}: clearance at "
              f"the bottleneck centre {c:.9f} = {u['bottleneck_radius']:.9f}")
        pts = np.array([p[:3] for p in u["centerline"]])
        c = clearance(spheres, pts, k=len(spheres)).min()
        check(c >= u["bottleneck_radius"] - 1e-6,
              f"{name} tunnel {u['id']}: centreline clearance {c:.6f} >= bottleneck "
              f"{u['bottleneck_radius']:.6f}")


def check_sides(name, spheres, b, delta=0.3, expect=1):
    below, above = grid_beta1(free_grid(spheres, b - delta)), grid_beta1(free_grid(spheres, b + delta))
    print(f"  {name}: bottleneck {b:.6f}; grid beta1 {below} at {b - delta:.3f}, {above} at "
          f"{b + delta:.3f}", file=sys.stderr)
    check(below == expect and above == expect - 1,
          f"{name}: grid beta1 {below} below / {above} above the bottleneck {b:.4f}")


def test_bracelet(tmp):
    s = bracelet()
    path = os.path.join(tmp, "bracelet.xyzr")
    write_xyzr(path, s)
    t = tunnels(path, 1.4)
    if not t:
        return
    check(t["count"] == 1 and t["beta1"] == 1, f"bracelet: {t['count']} tunnels")
    if t["count"] == 1:
        b = t["tunnels"][0]["bottleneck_radius"]
        check(abs(b - (6.0 - 1.6)) < 1e-6, f"bracelet bottleneck {b:.9f} = R - r = 4.4")
        check(len(t["tunnels"][0]["bottleneck_atoms"]) >= 24, "bracelet: its ring lines it")
        check_sides("bracelet", s, b)
        check_centreline("bracelet", s, t)


def test_shell(tmp):
    for two in (False, True):
        s = holed_shell(two=two)
        path = os.path.join(tmp, f"shell{int(two)}.xyzr")
        write_xyzr(path, s)
        t = tunnels(path, 1.4)
        if not t:
            continue
        check(t["count"] == int(two), f"shell with {1 + two} holes: {t['count']} tunnels")
        if two and t["count"] == 1:
            u = t["tunnels"][0]
            check_sides("shell, two holes", s, u["bottleneck_radius"])
            check_centreline("shell", s, t)
        elif not two:
            g = grid_beta1(free_grid(s, 1.4))
            check(g == 0, f"shell with one hole: grid beta1 {g} at 1.4")


def read_pdb_xyz(path):
    xyz = []
    with open(path) as f:
        for line in f:
            if line.startswith(("ATOM", "HETATM")):
                xyz.append([float(line[30:38]), float(line[38:46]), float(line[46:54])])
    return np.array(xyz)


def test_nanotube(tmp):
    r = run("build-demo", tmp)
    check(r.returncode == 0, f"build-demo: {r.stderr.strip()}")
    path = os.path.join(tmp, "cnt66.pdb")
    if r.returncode or not os.path.exists(path):
        return
    t = tunnels(path, 1.4)
    if not t:
        return
    xyz = read_pdb_xyz(path)
    s = np.column_stack([xyz, np.full(len(xyz), 1.7)])
    check(t["count"] == 1, f"cnt66: {t['count']} tunnels")
    if t["count"] != 1:
        return
    u = t["tunnels"][0]
    tube = np.ptp(xyz[:, 2])
    print(f"  cnt66: length {u['length']:.3f} (tube {tube:.3f}), openings z "
          f"{u['openings'][0]['center'][2]:.3f} {u['openings'][1]['center'][2]:.3f}",
          file=sys.stderr)
    check(abs(u["length"] - tube) < 1.0, f"cnt66 length {u['length']:.3f} vs tube {tube:.3f}")
    axis = max(abs(p[0]) + abs(p[1]) for p in u["centerline"])
    check(axis < 0.01, f"cnt66 centreline on the axis (off by {axis:.4f})")
    check_sides("cnt66", s, u["bottleneck_radius"])
    check_centreline("cnt66", s, t)


def test_1atp(tmp):
    src = data("pdb/1ATP.pdb")
    xyzr = os.path.join(tmp, "1atp.xyzr")
    r = run("spheres", src, "-q", "-o", xyzr)
    check(r.returncode == 0, f"spheres 1ATP: {r.stderr.strip()}")
    if r.returncode:
        return
    s = np.loadtxt(xyzr)
    t = tunnels(src, 1.4)
    if not t:
        return
    check(t["count"] == t["beta1"], f"1ATP: {t['count']} tunnels = beta1 {t['beta1']}")
    print(f"  1ATP at 1.4: {t['count']} tunnels", file=sys.stderr)
    for u in t["tunnels"]:
        pts = np.array([p[:3] for p in u["centerline"]])
        c = clearance(s, pts, k=32).min()
        print(f"    tunnel {u['id']}: bottleneck {u['bottleneck_radius']:.3f}, length "
              f"{u['length']:.2f}, centreline clearance (all atoms) {c:.3f}; "
              f"{', '.join(u['bottleneck_residues'])}", file=sys.stderr)
        check(c >= 1.4 - 1e-6, f"1ATP tunnel {u['id']}: a 1.4 probe passes its centreline "
              f"({c:.4f})")
        cb = clearance(s, np.array([u["bottleneck_center"]]), k=64)[0]
        check(abs(cb - u["bottleneck_radius"]) < 1e-6, f"1ATP tunnel {u['id']}: no atom "
              f"intrudes on the bottleneck probe ({cb:.6f} vs {u['bottleneck_radius']:.6f})")


def test_1atp_inner(tmp):
    """At 1.0 some tunnels lie behind mouths narrower than their bottleneck:
    no channel from the bulk, a loop without openings (this run failed
    with an internal error before that case was handled)."""
    src = data("pdb/1ATP.pdb")
    s = np.loadtxt(os.path.join(tmp, "1atp.xyzr"))
    t = tunnels(src, 1.0)
    if not t:
        return
    inner = [u for u in t["tunnels"] if not u["openings"]]
    print(f"  1ATP at 1.0: {t['count']} tunnels, {len(inner)} without openings", file=sys.stderr)
    check(t["count"] == t["beta1"] and inner, f"1ATP at 1.0: {t['count']} tunnels = beta1 "
          f"{t['beta1']}, {len(inner)} without openings")
    for u in inner:
        pts = np.array([p[:3] for p in u["centerline"]])
        c = clearance(s, pts, k=32).min()
        check(c >= 1.0 - 1e-6 and u["length"] > 0, f"1ATP at 1.0, inner tunnel {u['id']}: "
              f"clearance {c:.4f}, length {u['length']:.2f}")


def test_cli(tmp):
    r = run("tunnels", "--help")
    check(r.returncode == 0 and "usage: molmorph tunnels" in r.stdout, "tunnels --help")
    r = run("help", "tunnels")
    check(r.returncode == 0 and "--probe" in r.stdout, "help tunnels")
    src = data("pdb/1ATP.pdb")
    r = run("tunnels", src, "-q")
    check(r.returncode == 0 and "tunnels that pass a 1.40 Å probe" in r.stdout.splitlines()[0],
          "text table, default probe 1.4")
    out = os.path.join(tmp, "t.json")
    r = run("tunnels", src, "-q", "-o", out)
    check(r.returncode == 0 and json.load(open(out))["probe"] == 1.4, "-o OUT.json")
    r2 = run("tunnels", src, "-q", "--json", "-o", "-")
    check(r2.returncode == 0 and json.loads(r2.stdout) == json.load(open(out)),
          "--json -o - is the same report, byte-identical runs")
    txt = os.path.join(tmp, "t.txt")
    r = run("tunnels", src, "-q", "-o", txt)
    check(r.returncode == 0 and open(txt).read().startswith(src), "-o OUT.txt")
    bad = os.path.join(tmp, "bad.xyzr")
    with open(bad, "w") as f:
        f.write("1 2 x 1.5\n")
    r = run("tunnels", bad)
    check(r.returncode == 2 and "bad.xyzr:1" in r.stderr, f"bad input: exit {r.returncode} "
          f"{r.stderr.strip()}")
    r = run("tunnels", os.path.join(tmp, "missing.pdb"))
    check(r.returncode == 2, f"missing file: exit {r.returncode}")
    for args in (["--probe", "-1"], ["--ring-tol", "x"], ["--nope"], []):
        r = run("tunnels", *([src] if args else []), *args)
        check(r.returncode == 1, f"tunnels {' '.join(args)}: exit {r.returncode}")
    r = run("tunnels", src, "-q", "--json", "-o", os.path.join(tmp, "t.txt"))
    check(r.returncode == 1, "--json with a .txt output is a usage error")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for t in (test_grid_oracle, test_bracelet, test_shell, test_nanotube, test_1atp,
                  test_1atp_inner, test_cli):
            print(t.__name__, file=sys.stderr)
            t(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
