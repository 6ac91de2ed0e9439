#!/usr/bin/python3
"""Persistence diagram of the weighted alpha filtration: core/persist
(through tests/tools/xyzr_persist) against GUDHI's weighted AlphaComplex
with exact arithmetic (weights r^2, filtration values = squared radii),
homology over Z2.

1. Shapes built here (a hollow shell, duplicates and buried small balls that
   the regular triangulation hides, a random cloud of unequal balls).
2. Every structure of tests/data and, when present, ../shared/data (pdb/,
   chk1/ without the fpocket files, adk/) at probe 0 and 1.4 (`molmorph
   spheres FILE --probe P`); structures over MAX_SPHERES spheres are cut to
   the spheres within a box around their centre, so the run stays short.
Same finite pairs (death > birth) per dimension, birth and death to 1e-9
(relative above 1), and one essential class (dimension 0).

Environment: MOLMORPH, MM_BUILD, MM_TEST_DATA, MM_SHARED_DATA.
Prints "N passed, N failed" and exits non-zero on failure.
"""
import os
import subprocess
import sys
import tempfile

import gudhi
import numpy as np
from oracle import check, report, data_glob, MOLMORPH, BUILD  # noqa: E402

TOOL = os.path.join(BUILD, "tools", "xyzr_persist")
MAX_SPHERES = 6000
TOL = 1e-9


def gudhi_pairs(sph):
    ac = gudhi.AlphaComplex(points=sph[:, :3].tolist(), weights=(sph[:, 3] ** 2).tolist(),
                            precision="exact")
    st = ac.create_simplex_tree()
    out = {0: [], 1: [], 2: []}
    # Over Z2, as core/persist: with GUDHI's default field Z11, 2 of the 50
    # structure runs (5opu, 5oq5 at probe 1.4) pair three dimension-1 births
    # with the same three deaths differently (a 1-cycle that becomes twice
    # another: the map's rank depends on the field).
    for d, (b, e) in st.persistence(homology_coeff_field=2):
        if e != float("inf") and e > b:
            out[d].append((b, e))
    return {d: sorted(v) for d, v in out.items()}


def mine(path):
    p = subprocess.run([TOOL, path], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("xyzr_persist %s: %s" % (path, p.stderr.strip()))
    out = {0: [], 1: [], 2: []}
    ess = None
    for line in p.stdout.splitlines():
        f = line.split()
        if f[0] == "essential":
            ess = tuple(int(x) for x in f[1:])
        else:
            out[int(f[0])].append((float(f[1]), float(f[2])))
    return {d: sorted(v) for d, v in out.items()}, ess


def close(x, y):
    return abs(x - y) <= TOL * max(1.0, abs(x))


def matched(A, B):
    """Every pair of B matches a distinct pair of A within TOL (both sorted
    by birth; births that differ in the last bits may swap places, so the
    match looks among the pairs of nearly the same birth)."""
    used = [False] * len(A)
    lo = 0
    for b, d in B:
        while lo < len(A) and A[lo][0] < b and not close(A[lo][0], b):
            lo += 1
        k = lo
        while k < len(A) and (A[k][0] <= b or close(A[k][0], b)):
            if not used[k] and close(A[k][0], b) and close(A[k][1], d):
                used[k] = True
                break
            k += 1
        else:
            return False
    return True


def compare(name, sph, tmp):
    path = os.path.join(tmp, "s.xyzr")
    with open(path, "w") as f:
        for x, y, z, r in sph:
            f.write("%.6f %.6f %.6f %.6f\n" % (x, y, z, r))
    sph = np.loadtxt(path, ndmin=2)
    g = gudhi_pairs(sph)
    m, ess = mine(path)
    check(ess == (1, 0, 0), "%s: essential classes %s, expected (1, 0, 0)" % (name, ess))
    for d in range(3):
        A, B = g[d], m[d]
        if not check(len(A) == len(B), "%s dim %d: %d pairs, GUDHI %d" % (name, d, len(B), len(A))):
            continue
        check(matched(A, B), "%s dim %d: pairs differ from GUDHI's beyond %g" % (name, d, TOL))
    print("%-34s %6d spheres  pairs %5d %5d %5d" % (name, len(sph), len(m[0]), len(m[1]), len(m[2])))


def synthetic():
    rng = np.random.default_rng(7)
    u = rng.normal(size=(400, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    shell = np.hstack([8 * u, np.full((400, 1), 1.6)])
    cloud = np.hstack([rng.uniform(0, 12, size=(300, 3)), rng.uniform(0.8, 2.0, size=(300, 1))])
    hidden = np.vstack([cloud[:100], cloud[:10], cloud[10:20] * [1, 1, 1, 0.2]])
    return [("hollow shell", shell), ("unequal cloud", cloud), ("duplicates and buried", hidden)]


def structures():
    files = data_glob("pdb/*.pdb")
    files += sorted(f for f in data_glob("chk1/*.pdb")
                    if not os.path.basename(f).startswith("fpocket-"))
    files += data_glob("adk/adk_*.pdb")
    return files


def cut(sph):
    """At most MAX_SPHERES spheres: those nearest the centre (a ball cut)."""
    if len(sph) <= MAX_SPHERES:
        return sph
    c = sph[:, :3].mean(axis=0)
    d = np.linalg.norm(sph[:, :3] - c, axis=1)
    return sph[np.sort(np.argsort(d, kind="stable")[:MAX_SPHERES])]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for name, sph in synthetic():
            compare(name, sph, tmp)
        for pdb in structures():
            for probe in (0.0, 1.4):
                out = os.path.join(tmp, "p.xyzr")
                p = subprocess.run([MOLMORPH, "spheres", pdb, "--probe", "%g" % probe, "-o", out],
                                   capture_output=True, text=True)
                if not check(p.returncode == 0, "spheres %s: %s" % (pdb, p.stderr.strip())):
                    continue
                compare("%s probe %g" % (os.path.basename(pdb), probe), cut(np.loadtxt(out, ndmin=2)), tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
