#!/usr/bin/python3
"""tests/test_msvol.py — the molecular-surface (MS) volume of voids
(core/msvol.c, `molmorph voids --json`: ms_volume) against an independent
grid, and the solvent-accessible (SA) volume beside it.

The reference: the void's probe-centre space V is the grid component (6-
connected, holding the void's reported centre) of the points farther than
atom radius + probe from every atom centre; the probe-swept space is V
dilated by the probe ball.  The grid dilation is exact on the grid (scipy's
Euclidean distance transform: every grid point within the probe radius of a
point of V's grid), plus, in the band just outside it, the points within
probe + f(b) of a boundary grid point b of V, where f(b) is b's distance to
the atom surfaces less the probe: the ball of radius f(b) about b is empty
space of V, so this stays inside the true swept space and removes the
first-order error of a grid V.  The grid is refined until two steps agree.

Cases: a spherical cavity inside a dense shell of large spheres (analytic:
SA radius Rs − r − p, MS radius Rs − r, up to the shell's bumps), and the
largest voids at probe 1.4 of the structures in tests/data/pdb (1ATP among
them) and adk; probe 0 gives MS = SA exactly.

Environment: MOLMORPH (default bin/molmorph), MM_TEST_DATA.  Prints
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


def component(sph, centre, probe, lo, hi, h):
    """(mask, f, axes) of V's grid component in the box [lo, hi], or None
    when it touches the box (not enclosed in it) or the centre is covered."""
    axes, g = box(lo, hi, h)
    f = free_distance(sph, g.reshape(-1, 3), probe).reshape(g.shape[:3])
    lab, _ = ndimage.label(f > 0)
    free = np.argwhere(f > 0)
    if len(free) == 0:
        return None
    pos = np.stack([axes[i][free[:, i]] for i in range(3)], axis=1)
    near = free[np.argmin(((pos - centre) ** 2).sum(axis=1))]
    target = lab[tuple(near)]
    faces = (lab[0], lab[-1], lab[:, 0], lab[:, -1], lab[:, :, 0], lab[:, :, -1])
    if any((x == target).any() for x in faces):
        return None
    return lab == target, f, axes


def locate(sph, centre, probe, h):
    """V's grid component at step h in a box grown until V is enclosed."""
    half = 3.0
    while half <= 14:
        c = component(sph, centre, probe, centre - half, centre + half, 0.2)
        if c is not None:
            m, _, axes = c
            idx = np.argwhere(m)
            lo = np.array([axes[i][idx[:, i].min()] for i in range(3)]) - 0.5
            hi = np.array([axes[i][idx[:, i].max()] for i in range(3)]) + 0.5
            return component(sph, centre, probe, lo, hi, h)
        half *= 1.5
    return None


def ms_sample(sph, centre, probe, hv, n=200000):
    """(SA volume, MS volume) of the void holding `centre`: V on a grid of
    step hv; the swept space sampled at n seeded random points of V's box
    grown by the probe: a point is in it when it is a point of V or within
    probe + f(b) of a boundary grid point b of V.  None when not enclosed."""
    c = locate(sph, np.asarray(centre, float), probe, hv)
    if c is None:
        return None
    m, f, axes = c
    idx = np.argwhere(m)
    pos = np.stack([axes[i][idx[:, i]] for i in range(3)], axis=1)
    edge = m & ~ndimage.binary_erosion(m)
    eb = np.argwhere(edge)
    bpos = np.stack([axes[i][eb[:, i]] for i in range(3)], axis=1)
    fb = f[edge]
    tree = cKDTree(bpos)
    lo, hi = pos.min(axis=0) - probe - hv, pos.max(axis=0) + probe + hv
    x = np.random.default_rng(12).uniform(lo, hi, size=(n, 3))
    inside = np.zeros(n, bool)
    # V's own points: the grid voxel of x is in V's component
    g = np.rint((x - [a[0] for a in axes]) / hv).astype(int)
    ok = ((g >= 0) & (g < m.shape)).all(axis=1)
    inside[ok] = m[tuple(g[ok].T)]
    for s in range(0, n, 10000):
        d, i = tree.query(x[s:s + 10000], k=min(len(bpos), 400),
                          distance_upper_bound=probe + 2 * hv)
        d = d.reshape(len(d), -1)
        i = i.reshape(len(i), -1)
        w = np.where(i < len(bpos), d - fb[np.minimum(i, len(bpos) - 1)], np.inf)
        inside[s:s + 10000] |= w.min(axis=1) <= probe
    return m.sum() * hv ** 3, float(np.prod(hi - lo) * inside.mean())


def extrapolated(sph, centre, probe, steps):
    """The MS volume sampled at grid steps `steps` and extrapolated to step
    0: the sampled value is an inner bound whose error is linear in the
    step (V's corners, where three spheres meet, are cut by about a step),
    so a least-squares line through the steps gives the limit.  Returns
    (SA at the finest step, limit, [(step, value)], residual of the line)."""
    got = []
    for h in steps:
        v = ms_sample(sph, centre, probe, h)
        if v is None:
            return None
        got.append((h, v))
    hs = np.array([h for h, _ in got])
    ms = np.array([v[1] for _, v in got])
    slope, limit = np.polyfit(hs, ms, 1)
    resid = float(np.abs(ms - (slope * hs + limit)).max())
    return got[-1][1][0], float(limit), [(h, v[1]) for h, v in got], resid


def compare(name, v, sph, steps, probe=PROBE):
    got = extrapolated(sph, v["center"], probe, steps)
    if got is None:
        check(False, "%s: void at %s not enclosed on the grid" % (name, v["center"]))
        return
    sa, ms, series, resid = got
    err = abs(v["ms_volume"] - ms) / ms
    print("%-24s SA %8.3f grid %8.3f | MS %8.3f grid limit %8.3f (%.2f%%) from %s, line "
          "residual %.3f" % (name, v["sa_volume"], sa, v["ms_volume"], ms, 100 * err,
                             ", ".join("h %.4f: %.3f" % hv for hv in series), resid))
    check(resid <= 0.003 * ms, "%s: the sampled MS volumes lie on a line in the step" % name)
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


def test_shell(tmp):
    """A spherical cavity in a dense shell of large spheres: the probe-
    centre space is nearly the ball of radius Rs − r − p and the swept space
    the ball of radius Rs − r."""
    rs, r, n = 25.0, 18.0, 4000
    sph = np.hstack([fibonacci(n, rs), np.full((n, 1), r)])
    path = os.path.join(tmp, "shell.xyzr")
    np.savetxt(path, sph, fmt="%.6f")
    rep = json.loads(run("voids", path, "--json", "-q"))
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
    compare("shell", v, sph, (0.12, 0.1, 0.08))


def test_structures(tmp):
    for rel, top in (("pdb/1ATP.pdb", 2), ("pdb/1UYD.pdb.gz", 1), ("adk/adk_open.pdb", 1)):
        path = data(rel)
        if not path:
            skipped("%s MS volumes against the grid" % rel)
            continue
        sph = atom_spheres(path, tmp)
        rep = json.loads(run("voids", path, "--json", "-q"))
        check(rep["probe"] == PROBE, "%s: the default probe is 1.4 (%s)" % (rel, rep["probe"]))
        vs = [v for v in rep["voids"] if v["clearance"] > 0.15]
        check(all(v["ms_volume"] >= v["sa_volume"] for v in rep["voids"]),
              "%s: MS volume at least SA" % rel)
        for v in sorted(vs, key=lambda v: -v["sa_volume"])[:top]:
            compare("%s void %d" % (rel, v["id"]), v, sph, (0.06, 0.045, 0.03))
        zero = json.loads(run("voids", path, "--probe", 0, "--json", "-q"))
        check(all(v["ms_volume"] == v["sa_volume"] == v["volume"] and
                  v["ms_area"] == v["sa_area"] == v["area"] for v in zero["voids"]),
              "%s: probe 0 gives MS = SA" % rel)


def main():
    if not os.access(MOLMORPH, os.X_OK):
        print("missing %s (build it first)" % MOLMORPH, file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        test_shell(tmp)
        test_structures(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
