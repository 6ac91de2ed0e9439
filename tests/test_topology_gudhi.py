#!/usr/bin/python3
"""Betti numbers of unions of balls: molmorph's topology engine against GUDHI.

The oracle is GUDHI's weighted alpha complex (exact arithmetic): its
filtration value of a simplex is the squared radius of its smallest
orthogonal sphere (-r^2 for a vertex), so the simplices with value <= 0 are
the zero alpha-shape, homotopy equivalent to the union of the balls.

1. Analytic shapes built here (ring, shell, figure eight, blobs, a hole among
   three balls): GUDHI must give the known answer (this checks that GUDHI is
   being used right) and so must tests/tools/xyzr_betti.
2. Every structure of tests/data and, when present, ../shared/data (pdb/,
   chk1/ without the fpocket files, adk/ closed and open) with probe 0 and 1.4: `$MOLMORPH spheres
   FILE --probe P -o OUT.xyzr`, then xyzr_betti and GUDHI on that file.
3. The largest voids of two structures: their volume against a flood fill
   of a fine grid (scipy.ndimage), an estimate that knows nothing of the
   triangulation.

Environment: MOLMORPH (binary), MM_BUILD (build dir holding
tools/xyzr_betti), MM_TEST_DATA (default tests/data) and MM_SHARED_DATA
(default ../shared/data, used in addition when present).
Prints "N passed, N failed" and exits non-zero on failure.
"""
import math
import os
import subprocess
import sys
import tempfile

import gudhi
import numpy as np
from scipy import ndimage
from oracle import check, report, data, data_glob, skipped, HAVE_SHARED  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MOLMORPH = os.environ.get("MOLMORPH", os.path.join(ROOT, "bin", "molmorph"))
BUILD = os.environ.get("MM_BUILD", os.path.join(ROOT, "build"))
TOOL = os.path.join(BUILD, "tools", "xyzr_betti")




def gudhi_betti(spheres):
    """(b0, b1, b2) of the zero alpha-shape of the weighted points."""
    if len(spheres) == 0:
        return (0, 0, 0)
    ac = gudhi.AlphaComplex(points=spheres[:, :3].tolist(),
                            weights=(spheres[:, 3] ** 2).tolist(),
                            precision="exact")
    st = ac.create_simplex_tree()
    st.prune_above_filtration(0.0)
    st.compute_persistence(persistence_dim_max=True)
    b = list(st.betti_numbers()) + [0, 0, 0]
    return tuple(b[:3])


def write_xyzr(path, spheres):
    with open(path, "w") as f:
        for x, y, z, r in spheres:
            f.write("%.6f %.6f %.6f %.6f\n" % (x, y, z, r))


def read_xyzr(path):
    a = np.loadtxt(path, ndmin=2)
    return a.reshape(-1, 4)


def run_tool(path, voids=False):
    """(betti, [void lines as float lists]) from xyzr_betti."""
    cmd = [TOOL, path] + (["--voids"] if voids else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(cmd), p.stderr.strip()))
    lines = p.stdout.splitlines()
    betti = tuple(int(x) for x in lines[0].split())
    vs = [[float(x) for x in l.split()[1:]] for l in lines[1:] if l.startswith("void ")]
    return betti, vs


# ---- 1. analytic shapes ----

def fibonacci(n, rad, c):
    i = np.arange(n)
    z = 1 - (2 * i + 1) / n
    rho = np.sqrt(1 - z * z)
    phi = math.pi * (3 - math.sqrt(5)) * i
    return np.stack([c[0] + rad * rho * np.cos(phi), c[1] + rad * rho * np.sin(phi),
                     c[2] + rad * z], axis=1)


def shell(n, rad, c):
    p = fibonacci(n, rad, c)
    s = fibonacci(20000, rad, c)
    # distance from each sample to its nearest centre; 1.3 x the worst covers
    d2 = ((s[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)
    br = 1.3 * math.sqrt(d2.min(axis=1).max())
    return np.hstack([p, np.full((n, 1), br)])


def ring(n, rad, br, lift, c):
    a = 2 * math.pi * np.arange(n) / n
    z = np.where(np.arange(n) % 2 == 1, lift, -lift)
    return np.stack([c[0] + rad * np.cos(a), c[1] + rad * np.sin(a), c[2] + z,
                     np.full(n, br)], axis=1)


def blob(rad, h, c, jitter=0.01):
    m = int(rad / h) + 1
    g = np.arange(-m, m + 1)
    i, j, k = [x.ravel() for x in np.meshgrid(g, g, g, indexing="ij")]
    p = np.stack([i * h + jitter * h * np.sin(3.1 * i + 1.7 * j + 0.3 * k),
                  j * h + jitter * h * np.sin(1.3 * i + 2.9 * k + 0.7),
                  k * h + jitter * h * np.cos(2.3 * j + 0.9 * k + 1.1 * i)], axis=1)
    p = p[(p ** 2).sum(axis=1) <= rad * rad] + np.asarray(c)
    return np.hstack([p, np.full((len(p), 1), 0.9 * h)])


def analytic_shapes():
    o = (0, 0, 0)
    s3 = math.sqrt(3)
    tri = np.array([[0, 0, 0, 1.1], [2, 0, 0, 1.1], [1, s3, 0, 1.1]])
    core = np.array([[0.3, -0.2, 0.1, 2.0]])
    return [
        ("planar ring", ring(12, 3, 1, 0, o), (1, 1, 0)),
        ("zigzag ring", ring(12, 3, 1, 0.3, o), (1, 1, 0)),
        ("shell", shell(200, 6, (0.3, -0.2, 0.1)), (1, 0, 1)),
        ("shell and core", np.vstack([shell(200, 6, (0.3, -0.2, 0.1)), core]), (2, 0, 1)),
        ("figure eight", np.vstack([ring(12, 3, 1, 0.2, o), ring(12, 3, 1, 0.2, (6, 0, 0))]),
         (1, 2, 0)),
        ("two blobs", np.vstack([blob(3, 1, o), blob(2.5, 1.1, (20, 1, 2))]), (2, 0, 0)),
        ("exact lattice", blob(3, 1, o, jitter=0), (1, 0, 0)),
        ("triangle with a hole", tri, (1, 1, 0)),
        ("two shells", np.vstack([shell(200, 6, o), shell(150, 4.5, (40, 1, 2))]), (2, 0, 2)),
    ]


def test_analytic(tmp):
    for name, sph, want in analytic_shapes():
        g = gudhi_betti(sph)
        check(g == want, "%s: GUDHI gives %s, expected %s" % (name, g, want))
        path = os.path.join(tmp, "shape.xyzr")
        write_xyzr(path, sph)
        ours, _ = run_tool(path)
        check(ours == want, "%s: xyzr_betti gives %s, expected %s" % (name, ours, want))


# ---- 2. real structures ----

def structures():
    files = data_glob("pdb/*.pdb")
    files += sorted(f for f in data_glob("chk1/*.pdb")
                    if not os.path.basename(f).startswith("fpocket-"))
    files += data_glob("adk/adk_*.pdb")
    return files


def make_spheres(pdb, probe, out):
    p = subprocess.run([MOLMORPH, "spheres", pdb, "--probe", "%g" % probe, "-o", out],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("molmorph spheres %s: %s" % (pdb, p.stderr.strip()))


def test_structures(tmp):
    files = structures()
    # tests/data has 6 (1ATP, 1UYD, CHK1 3ot3 and 5opb, AdK closed and open),
    # ../shared/data 17 (5 pdb/, 10 chk1/, 2 adk/).
    want = 6 + (17 if HAVE_SHARED else 0)
    check(len(files) == want, "expected %d structures, found %d" % (want, len(files)))
    for pdb in files:
        for probe in (0.0, 1.4):
            name = "%s probe %g" % (os.path.basename(pdb), probe)
            path = os.path.join(tmp, "s.xyzr")
            try:
                make_spheres(pdb, probe, path)
                ours, _ = run_tool(path)
            except (RuntimeError, OSError) as e:
                check(False, "%s: %s" % (name, e))
                continue
            g = gudhi_betti(read_xyzr(path))
            check(ours == g, "%s: xyzr_betti %s, GUDHI %s" % (name, ours, g))
            print("%-28s %6d spheres  betti %s  GUDHI %s" %
                  (name, len(read_xyzr(path)), ours, g))


# ---- 3. void volumes against a flood-filled grid ----

def grid_void(sph, point, h=0.05, half=3.0):
    """(volume, largest clearance) of the empty component, on a grid of step
    h over a box of half side `half` around `point` (a point of the void,
    away from every ball), that holds the grid point nearest to `point`;
    None if that point is covered or its component reaches the box's faces
    (not enclosed)."""
    c = np.asarray(point)
    near = sph[np.abs(sph[:, :3] - c).max(axis=1) < half + sph[:, 3].max()]
    ax = np.arange(-half, half + h / 2, h)
    gx, gy, gz = np.meshgrid(ax + c[0], ax + c[1], ax + c[2], indexing="ij")
    dist = np.full(gx.shape, np.inf)
    for x, y, z, r in near:
        dist = np.minimum(dist, np.sqrt((gx - x) ** 2 + (gy - y) ** 2 + (gz - z) ** 2) - r)
    lab, _ = ndimage.label(dist > 0)
    m = int(np.argmin(np.abs(ax)))
    target = lab[m, m, m]
    faces = (lab[0], lab[-1], lab[:, 0], lab[:, -1], lab[:, :, 0], lab[:, :, -1])
    if target == 0 or any((f == target).any() for f in faces):
        return None
    inside = lab == target
    return float(inside.sum()) * h ** 3, float(dist[inside].max())


def test_void_volumes(tmp):
    for rel in ("pdb/2P0R.pdb", "adk/adk_open.pdb"):
        path = os.path.join(tmp, "v.xyzr")
        try:
            if not data(rel):
                skipped("%s voids against a flood-filled grid" % rel)
                continue
            make_spheres(data(rel), 1.4, path)
            _, vs = run_tool(path, voids=True)
        except (RuntimeError, OSError) as e:
            check(False, "%s voids: %s" % (rel, e))
            continue
        sph = read_xyzr(path)
        # fields: id volume area centre(3) clearance deepest(3) n_lining
        big = sorted(vs, key=lambda v: -v[1])[:4]
        check(len(big) > 0, "%s: no void with probe 1.4" % rel)
        for v in big:
            h = 0.05
            ref = grid_void(sph, v[7:10])
            if ref is None:  # a long void: a bigger, coarser box
                h = 0.08
                ref = grid_void(sph, v[7:10], h=h, half=6.0)
            if ref is None:
                check(False, "%s: void at %s not enclosed in the grid box" % (rel, v[7:10]))
                continue
            vol, clear = ref
            err = abs(v[1] - vol) / vol
            print("%-18s void volume %.4f  grid %.4f  (%.2f%%)  clearance %.4f  grid %.4f" %
                  (rel, v[1], vol, 100 * err, v[6], clear))
            check(err < 0.01, "%s: void volume %.4f vs grid %.4f" % (rel, v[1], vol))
            # the grid's best point is at most h*sqrt(3)/2 from the true one
            check(clear - 1e-4 <= v[6] <= clear + h, "%s: clearance %.4f vs grid %.4f" %
                  (rel, v[6], clear))


def main():
    for what in (TOOL, MOLMORPH):
        if not os.access(what, os.X_OK):
            print("missing %s (build it first)" % what, file=sys.stderr)
            print("0 passed, 1 failed")
            return 1
    with tempfile.TemporaryDirectory() as tmp:
        test_analytic(tmp)
        test_structures(tmp)
        test_void_volumes(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
