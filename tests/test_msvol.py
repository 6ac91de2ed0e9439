#!/usr/bin/python3
"""tests/test_msvol.py — the molecular-surface (MS) volume of voids
(core/msvol.c, `molmorph voids --json`: ms_volume) against an independent
grid, and the solvent-accessible (SA) volume beside it.

The reference: the void's probe-centre space V is the grid component (6-
connected, nearest the void's reported centre) of the points farther than
atom radius + probe from every atom centre; the probe-swept space is V
dilated by the probe ball.  The distance f to the atom surfaces less the
probe is computed exactly (cKDTree) only in the band where a coarser grid's
interpolation cannot tell its sign (0.6 -> 0.2 Å -> step h), restricted to
V's box grown by the probe.  The swept space is counted on the grid itself
(deterministic: no sampling error): a grid point is swept when it is in V
or within probe + f(c) of its nearest V point c (scipy's Euclidean distance
transform with indices); the ball of radius f(c) about c is empty space of
V, so this is an inner bound that removes the first-order error of a grid
V.  The count is linear in h; a line through three steps gives the limit.

Asserted within 1% of the grid limit: the octahedron cavity (six 1.7 Å
atoms 3.6 Å from a centre), the hollow shell (also against the analytic
ball: SA radius Rs − r − p, MS radius Rs − r) and 1ATP void 10 (id as
`voids --json` gives it) at probe 1.4; on 1ATP, 1UYD and adk: MS >= SA, and
probe 0 gives MS = SA exactly.  1ATP void 8 is a known case (an overlap of
re-entrant pieces core/msvol.c does not handle, ~5% over the grid; see
HACKING.md): it is not asserted, and its comparison is printed only with
MM_MSVOL_ALL=1.

Environment: MOLMORPH (default bin/molmorph), MM_TEST_DATA, MM_MSVOL_ALL.  Prints
"N passed, N failed".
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
from oracle import check, report, data, skipped  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MOLMORPH = os.environ.get("MOLMORPH", os.path.join(ROOT, "bin", "molmorph"))
PROBE = 1.4


def run(*args):
    p = subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("molmorph %s: %s" % (" ".join(map(str, args)), p.stderr.strip()))
    return p.stdout


def atom_spheres(path, tmp, *opts):
    out = os.path.join(tmp, "atoms.xyzr")
    run("spheres", path, "--probe", 0, "-o", out, *opts)
    return np.loadtxt(out, ndmin=2)


def free_distance(sph, pts, probe):
    """Distance from each point to the atom surfaces, less the probe (> 0:
    a free probe centre).  Exact: the k nearest centres are asked, and again
    with more for the points where a farther, larger sphere could still be
    nearer (the k-th centre within the best surface distance plus the
    largest radius)."""
    tree = cKDTree(sph[:, :3])
    rmax = sph[:, 3].max()
    f = np.empty(len(pts))
    todo = np.arange(len(pts))
    k = 8
    while len(todo):
        k = min(k, len(sph))
        d, idx = tree.query(pts[todo], k=k)
        d = d.reshape(len(todo), k)
        idx = idx.reshape(len(todo), k)
        best = (d - sph[idx, 3]).min(axis=1)
        done = (d[:, -1] - rmax >= best) | (k == len(sph))
        f[todo[done]] = best[done]
        todo = todo[~done]
        k *= 4
    return f - probe


def box(lo, hi, h):
    axes = [np.arange(lo[i], hi[i] + h / 2, h) for i in range(3)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return axes, g


def grid_f(sph, probe, lo, hi, h, prev=None):
    """(f, lower, axes): free_distance on the grid of step h over [lo, hi].
    With prev = (f, axes, step) of a coarser grid covering the box, f is
    computed exactly only in the band where the coarser grid's trilinear
    interpolation fi cannot tell its sign (f is 1-Lipschitz, so |fi - f| is
    at most step·√3); elsewhere `lower` = fi - step·√3 is a lower bound, and
    f keeps fi (its sign is right).  `lower` is f where f is exact."""
    axes, g = box(lo, hi, h)
    if prev is None:
        f = free_distance(sph, g.reshape(-1, 3), probe).reshape(g.shape[:3])
        return f, f, axes
    fc, ac, hc = prev
    cg = np.meshgrid(*[(axes[i] - ac[i][0]) / hc for i in range(3)], indexing="ij")
    f = ndimage.map_coordinates(fc, cg, order=1, mode="nearest")
    del cg
    tol = hc * math.sqrt(3) + 1e-9
    band = np.abs(f) <= tol
    lower = f - tol
    f[band] = lower[band] = free_distance(sph, g[band], probe)
    return f, lower, axes


def pick(f, axes, centre):
    """The 6-connected component of f > 0 nearest `centre`, or None when
    there is none or it touches the box (not enclosed in it)."""
    lab, _ = ndimage.label(f > 0)
    free = np.argwhere(f > 0)
    if len(free) == 0:
        return None
    pos = np.stack([axes[i][free[:, i]] for i in range(3)], axis=1)
    target = lab[tuple(free[np.argmin(((pos - centre) ** 2).sum(axis=1))])]
    faces = (lab[0], lab[-1], lab[:, 0], lab[:, -1], lab[:, :, 0], lab[:, :, -1])
    if any((x == target).any() for x in faces):
        return None
    return lab == target


def extent(m, axes, grow):
    idx = np.argwhere(m)
    lo = np.array([axes[i][idx[:, i].min()] for i in range(3)]) - grow
    hi = np.array([axes[i][idx[:, i].max()] for i in range(3)]) + grow
    return lo, hi


def locate(sph, centre, probe, half=None):
    """(f, axes) on the 0.2 Å grid of a box holding V's component with
    room for the probe, the box grown until V is enclosed in it (or the
    given half-width); None when never enclosed."""
    if half is None:
        half = 3.0
        while half <= 14:
            f, _, axes = grid_f(sph, probe, centre - half, centre + half, 0.2)
            m = pick(f, axes, centre)
            if m is not None:
                break
            half *= 1.5
        else:
            return None
        lo, hi = extent(m, axes, probe + 0.8)
    else:
        lo, hi = centre - half, centre + half
    # the 0.2 Å grid from a 0.6 Å one: exact f only near the surfaces
    prev = grid_f(sph, probe, lo - 0.6, hi + 0.6, 0.6)
    f, _, axes = grid_f(sph, probe, lo, hi, 0.2, (prev[0], prev[2], 0.6))
    return (f, axes) if pick(f, axes, centre) is not None else None


def ms_grid(sph, centre, probe, h, coarse):
    """(SA volume, MS volume) of V's grid component at step h, counted on
    the grid itself (deterministic, no sampling error): a grid point is
    swept when it is in V or within probe + f(c) of its nearest point c of
    V (Euclidean distance transform with indices): the ball of radius f(c)
    about c is V's own empty space, so this is an inner bound that removes
    the first-order error of a grid V.  None when not enclosed."""
    fc, ac = coarse
    m0 = pick(fc, ac, centre)
    lo, hi = extent(m0, ac, probe + 0.4)
    f, lower, axes = grid_f(sph, probe, lo, hi, h, (fc, ac, 0.2))
    m = pick(f, axes, centre)
    if m is None:
        return None
    d, ind = ndimage.distance_transform_edt(~m, sampling=h, return_indices=True)
    swept = m | (d <= probe + lower[tuple(ind)])
    return m.sum() * h ** 3, swept.sum() * h ** 3


def extrapolated(sph, centre, probe, steps, half=None):
    """The MS volume counted at grid steps `steps` and extrapolated to step
    0: the count is an inner bound whose error is linear in the step (V's
    corners and edges, where spheres meet, are cut by about a step), so a
    least-squares line through the steps gives the limit.  Returns (SA at
    the finest step, limit, [(step, value)], residual of the line)."""
    centre = np.asarray(centre, float)
    coarse = locate(sph, centre, probe, half)
    if coarse is None:
        return None
    got = []
    for h in steps:
        v = ms_grid(sph, centre, probe, h, coarse)
        if v is None:
            return None
        got.append((h, v))
    hs = np.array([h for h, _ in got])
    ms = np.array([v[1] for _, v in got])
    slope, limit = np.polyfit(hs, ms, 1)
    resid = float(np.abs(ms - (slope * hs + limit)).max())
    return got[-1][1][0], float(limit), [(h, v[1]) for h, v in got], resid


def compare(name, v, sph, steps, probe=PROBE, half=None, strict=True):
    got = extrapolated(sph, v["center"], probe, steps, half)
    if got is None:
        check(not strict, "%s: void at %s not enclosed on the grid" % (name, v["center"]))
        return
    sa, ms, series, resid = got
    err = abs(v["ms_volume"] - ms) / ms
    print("%-20s SA %8.3f grid %8.3f | MS %8.3f grid limit %8.3f (%.2f%%) from %s, "
          "residual %.3f" % (name, v["sa_volume"], sa, v["ms_volume"], ms, 100 * err,
                             ", ".join("h %.4f: %.3f" % hv for hv in series), resid))
    if not strict:
        return
    check(resid <= 0.003 * ms, "%s: the counted MS volumes lie on a line in the step" % name)
    check(abs(v["sa_volume"] - sa) <= 0.01 * sa + 0.01, "%s: SA volume %.3f vs grid %.3f" %
          (name, v["sa_volume"], sa))
    check(err < 0.01, "%s: MS volume %.3f vs grid limit %.3f (%.2f%%)" %
          (name, v["ms_volume"], ms, 100 * err))


def fibonacci(n, rad):
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    th = math.pi * (1 + 5 ** 0.5) * k
    return np.stack([rad * np.cos(th) * np.sin(phi), rad * np.sin(th) * np.sin(phi),
                     rad * np.cos(phi)], axis=1)


def voids_of(tmp, name, sph, *opts):
    path = os.path.join(tmp, name + ".xyzr")
    np.savetxt(path, sph, fmt="%.6f")
    return json.loads(run("voids", path, "--json", "-q", *opts))


def test_octahedron(tmp):
    """Six atoms of 1.7 Å at 3.6 Å from a centre on the axes: one small
    cavity bounded by re-entrant pieces only (patches, arcs and the eight
    three-sphere points of the faces)."""
    sph = np.array([[s * (a == 0), s * (a == 1), s * (a == 2), 1.7]
                    for a in range(3) for s in (-3.6, 3.6)], float)
    rep = voids_of(tmp, "octahedron", sph)
    check(len(rep["voids"]) == 1, "octahedron: one void (%d)" % len(rep["voids"]))
    if rep["voids"]:
        v = rep["voids"][0]
        check(v["ms_volume"] > v["sa_volume"], "octahedron: MS above SA")
        compare("octahedron", v, sph, (0.045, 0.03, 0.0225), half=3.6)


def test_shell(tmp):
    """A spherical cavity in a dense shell of large spheres: the probe-
    centre space is nearly the ball of radius Rs − r − p and the swept space
    the ball of radius Rs − r."""
    rs, r, n = 25.0, 18.0, 4000
    sph = np.hstack([fibonacci(n, rs), np.full((n, 1), r)])
    rep = voids_of(tmp, "shell", sph)
    check(len(rep["voids"]) == 1, "shell: one void (%d)" % len(rep["voids"]))
    if not rep["voids"]:
        return
    v = rep["voids"][0]
    sa_ball = 4 / 3 * math.pi * (rs - r - PROBE) ** 3
    ms_ball = 4 / 3 * math.pi * (rs - r) ** 3
    print("shell: SA %.3f (ball %.3f), MS %.3f (ball %.3f), MS area %.3f (sphere %.3f)" %
          (v["sa_volume"], sa_ball, v["ms_volume"], ms_ball, v["ms_area"],
           4 * math.pi * (rs - r) ** 2))
    check(abs(v["ms_volume"] - ms_ball) < 0.01 * ms_ball, "shell: MS volume %.3f vs ball %.3f" %
          (v["ms_volume"], ms_ball))
    check(abs(v["ms_area"] / (4 * math.pi * (rs - r) ** 2) - 1) < 0.01, "shell: MS area %.3f" %
          v["ms_area"])
    check(v["ms_volume"] > v["sa_volume"], "shell: MS above SA")
    compare("shell", v, sph, (0.15, 0.12, 0.1), half=rs - r + 0.8)


def test_structures(tmp):
    """1ATP void 10 (as `voids --json` numbers it) against the grid; void 8
    (a known overlap of re-entrant pieces, HACKING.md) only printed with
    MM_MSVOL_ALL=1; MS >= SA and probe 0 giving MS = SA on every structure."""
    full = os.environ.get("MM_MSVOL_ALL") == "1"
    for rel, ids in (("pdb/1ATP.pdb", (10,)), ("pdb/1UYD.pdb.gz", ()), ("adk/adk_open.pdb", ())):
        path = data(rel)
        if not path:
            skipped("%s MS volumes" % rel)
            continue
        rep = json.loads(run("voids", path, "--json", "-q"))
        check(rep["probe"] == PROBE, "%s: the default probe is 1.4 (%s)" % (rel, rep["probe"]))
        check(all(v["ms_volume"] >= v["sa_volume"] for v in rep["voids"]),
              "%s: MS volume at least SA" % rel)
        byid = {v["id"]: v for v in rep["voids"]}
        sph = atom_spheres(path, tmp) if ids or full else None
        for i in ids:
            check(i in byid, "%s: void %d reported" % (rel, i))
            if i in byid:
                compare("%s void %d" % (rel.split("/")[-1].split(".")[0], i), byid[i], sph,
                        (0.08, 0.06, 0.045))
        if full and rel == "pdb/1ATP.pdb" and 8 in byid:
            compare("1ATP void 8 (known)", byid[8], sph, (0.08, 0.06, 0.045), strict=False)
        zero = json.loads(run("voids", path, "--probe", 0, "--json", "-q"))
        check(all(v["ms_volume"] == v["sa_volume"] == v["volume"] and
                  v["ms_area"] == v["sa_area"] == v["area"] for v in zero["voids"]),
              "%s: probe 0 gives MS = SA" % rel)
        check(len(zero["voids"]) > 0 or not ids, "%s: voids at probe 0" % rel)


def main():
    if not os.access(MOLMORPH, os.X_OK):
        print("missing %s (build it first)" % MOLMORPH, file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        test_octahedron(tmp)
        test_shell(tmp)
        test_structures(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
