#!/usr/bin/python3
"""molmorph cavities on shapes with known answers, built here.

1. A bottle: a spherical shell of balls (centres on a sphere of radius RB,
   radius R) with a round hole whose rim is a circle of balls of radius RN.
   With equal radii the weighted alpha values are analytic: the mouth (the
   rim's flat triangles, unattached) closes at alpha = RN^2 - (R+p)^2, the
   probe radius RN - R; the inside (cells with all corners on the sphere)
   fills at RB - R.  Below RN - R it is one pocket, open; between RN - R
   and RB - R it is one void, a pocket no longer; above, nothing.  The
   pocket's depth (the largest distance from the mouth's centre to a probe
   centre in it) is at least that of the probe centre on the axis,
   RB cos(theta) + RB - (R + p) (the free space of balls on a sphere holds
   the free ball of a continuous shell), and at most that of a probe
   centre sunk into the widest gap between the shell's balls (angular
   circumradius g of its hull triangles): RB cos(theta) + RB cos(g) -
   sqrt((R + p)^2 - RB^2 sin(g)^2).
2. A conical pit: a cup of balls shaped as a cone frustum that widens
   inward, from a rim circle of radius A at the top to a circle of radius B
   at depth H, closed by a flat bottom.  The rim's triangles are cocircular
   and unattached, so the mouth closes at the probe radius A - R exactly,
   and the pocket is the only large one.  Its depth is that of the probe
   centre wedged in the corner between the wall and the bottom, both
   offset inward by R + p (rho, -(H - (R + p))): at least that (balls on
   the surfaces leave more room than continuous sheets), at most that plus
   the corner's shift when both offset planes sink into the gaps between
   the balls by the sagitta s - sqrt(s^2 - h^2) (s = R + p, h = half the
   diagonal of the balls' spacing on the corner ring and along the wall).
3. Voids of real structures (unequal radii): the probe radius at which a
   void fills (alpha converted per atom, mean over the killing cell's four
   atoms) is within 0.01 Å of probe + the void's clearance, the largest
   free ball core/voids finds by its own search (measured: -0.003 .. +0.009
   Å on 1ATP, AdK, 2P0R).
4. The command's contract: --help, the first line, JSON fields, bad input
   (exit 2), bad option values (exit 1).

Environment: MOLMORPH, MM_TEST_DATA.  Prints "N passed, N failed".
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from oracle import check, report, data, MOLMORPH  # noqa: E402

R, RB, RN = 1.6, 8.0, 4.5


def bottle():
    theta0 = math.asin(RN / RB)
    zc = RB * math.cos(theta0)
    pts = []
    n_ring = int(2 * math.pi * RN / 1.0)
    for k in range(n_ring):
        a = 2 * math.pi * k / n_ring
        pts.append((RN * math.cos(a), RN * math.sin(a), zc))
    n = 900
    golden = math.pi * (3 - math.sqrt(5))
    for i in range(n):
        z = 1 - 2 * (i + 0.5) / n
        if math.acos(z) < theta0 + 0.9 / RB:
            continue
        rho = math.sqrt(1 - z * z)
        pts.append((RB * rho * math.cos(golden * i), RB * rho * math.sin(golden * i), RB * z))
    pts.append((0.0, 0.0, -RB))
    return np.array(pts), zc


def shell_sunk(pts, s):
    """How far from the shell's centre a probe centre reaches at most: in the
    widest gap between its balls, angular circumradius g of the hull
    triangles of the lower half (a probe centre above the equator is
    nearer the rim's centre than the one on the axis at the bottom)."""
    from scipy.spatial import ConvexHull
    on = pts[:, 2] < 0
    g = 0.0
    for t in ConvexHull(pts).simplices:
        if not on[t].all():
            continue
        a, b, c = pts[t] / RB
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        g = max(g, math.acos(min(1.0, abs(float(n @ a)))))
    return RB * math.cos(g) - math.sqrt(s * s - (RB * math.sin(g)) ** 2)


def run(args):
    return subprocess.run([MOLMORPH] + args, capture_output=True, text=True)


def cavities(path, probe, extra=()):
    p = run(["cavities", path, "--probe", "%g" % probe, "--json"] + list(extra))
    if p.returncode != 0:
        raise RuntimeError("cavities %s: %s" % (path, p.stderr.strip()))
    return json.loads(p.stdout)


def ms_models(name, probe, q):
    """The MS space is the SA space dilated by the probe: at least as large,
    and the same at probe 0 (core/msvol.h, computed independently of the
    pockets' own SA sum)."""
    sv, sa, mv, ma = q["sa_volume"], q["sa_area"], q["ms_volume"], q["ms_area"]
    if not check(mv is not None and ma is not None, "%s: MS volume and area given" % name):
        return
    if probe == 0:
        check(abs(mv - sv) <= 1e-9 * max(1.0, sv) and abs(ma - sa) <= 1e-9 * max(1.0, sa),
              "%s: MS = SA at probe 0 (%.9f %.9f, %.9f %.9f)" % (name, mv, sv, ma, sa))
    else:
        check(mv >= sv, "%s: MS volume %.3f >= SA %.3f" % (name, mv, sv))


def check_mouth(name, q, n, rad, radius):
    """One mouth: the rim's n cocircular balls (radius rad) give n - 2 flat
    triangles whose area is the regular n-gon's, and its radius (the largest
    probe that passes, also the narrowest and only mouth) is rad - R."""
    area = n / 2 * rad * rad * math.sin(2 * math.pi / n)
    ms = q["mouths"]
    check(len(ms) == 1 and ms[0]["triangles"] == n - 2,
          "%s: mouths %s, expected 1 of %d triangles" % (name, [m["triangles"] for m in ms], n - 2))
    check(abs(q["mouth_area"] - area) < 1e-5 and abs(ms[0]["area"] - area) < 1e-5,
          "%s: mouth area %.6f, %d-gon %.6f" % (name, q["mouth_area"], n, area))
    check(abs(q["narrowest_mouth_radius"] - radius) < 1e-6,
          "%s: narrowest mouth %.6f, analytic %.6f" % (name, q["narrowest_mouth_radius"], radius))


def test_bottle(tmp):
    pts, zc = bottle()
    path = os.path.join(tmp, "bottle.xyzr")
    with open(path, "w") as f:
        for x, y, z in pts:
            f.write("%.9f %.9f %.9f %.3f\n" % (x, y, z, R))
    mouth, fill = RN - R, RB - R
    for probe in (0.0, 1.4, 2.5):
        r = cavities(path, probe)
        name = "bottle probe %g" % probe
        big = [q for q in r["pockets"] if q["persistence"] > 1.0]
        check(len(big) == 1 and r["counts"]["voids"] == 0,
              "%s: %d large pockets, %d voids, expected 1 and 0" % (name, len(big), r["counts"]["voids"]))
        if len(big) != 1:
            continue
        q = big[0]
        check(abs(q["mouth_radius"] - mouth) < 1e-6, "%s: mouth radius %.6f, analytic %.6f" % (name, q["mouth_radius"], mouth))
        check(abs(q["fill_radius"] - fill) < 1e-6, "%s: fill radius %.6f, analytic %.6f" % (name, q["fill_radius"], fill))
        check(q["mouths"][0]["radius"] == q["mouth_radius"], "%s: widest mouth is the pocket's" % name)
        check_mouth(name, q, int(2 * math.pi * RN / 1.0), RN, mouth)
        lo, hi = zc + RB - (R + probe), zc + shell_sunk(pts, R + probe)
        check(lo - 1e-6 <= q["depth"] <= hi, "%s: depth %.6f, not in [%.6f, %.6f]" % (name, q["depth"], lo, hi))
        check(q["sa_volume"] > 0, "%s: SA volume %r" % (name, q["sa_volume"]))
        ms_models(name, probe, q)
        print("%-20s mouth %.4f fill %.4f depth %.3f SA volume %.1f" % (name, q["mouth_radius"], q["fill_radius"], q["depth"], q["sa_volume"]))
    for probe in (3.0, 6.0):
        r = cavities(path, probe)
        name = "bottle probe %g" % probe
        big = [q for q in r["pockets"] if q["persistence"] > 1.0]
        check(len(big) == 0 and r["counts"]["voids"] == 1, "%s: %d large pockets, %d voids, expected 0 and 1" % (name, len(big), r["counts"]["voids"]))
        if r["counts"]["voids"] == 1:
            v = r["voids"][0]["persistence"]
            check(abs(v["closes_at_probe"] - mouth) < 1e-6 and abs(v["fills_at_probe"] - fill) < 1e-6,
                  "%s: void closes at %.6f fills at %.6f, analytic %.6f %.6f" % (name, v["closes_at_probe"], v["fills_at_probe"], mouth, fill))
    r = cavities(path, 6.5)
    check(r["counts"]["voids"] == 0 and not [q for q in r["pockets"] if q["persistence"] > 1.0],
          "bottle probe 6.5: filled")


CA, CB, CH = 4.0, 8.0, 10.0


def cone_cup():
    pts = []
    def ring(rad, z):
        n = max(1, int(round(2 * math.pi * rad / 1.0)))
        phase = 0.37 * z
        for k in range(n):
            a = 2 * math.pi * k / n + phase
            pts.append((rad * math.cos(a), rad * math.sin(a), z))
    steps = int(math.ceil(math.hypot(CB - CA, CH) / 1.0))
    for i in range(steps + 1):
        t = i / steps
        ring(CA + (CB - CA) * t, -CH * t)
    k = int(CB / 1.0)
    for j in range(1, k):
        ring(CB * (k - j) / k, -CH)
    pts.append((0.0, 0.0, -CH))
    return np.array(pts)


def cone_depth(s):
    """Distance from the rim's centre to the corner of the wall and the
    bottom offset inward by s, and how much farther balls spaced as
    cone_cup's let a probe centre sink into that corner."""
    ln = math.hypot(CB - CA, CH)
    t = (CH - s - s * (CB - CA) / ln) / CH
    p = np.array([CA + (CB - CA) * t - s * CH / ln, -(CH - s)])
    a = 2 * math.pi * CB / round(2 * math.pi * CB)
    h = math.hypot(a, ln / math.ceil(ln)) / 2
    sag = s - math.sqrt(s * s - h * h)
    shift = np.linalg.solve(np.array([[0.0, 1.0], [-CH / ln, -(CB - CA) / ln]]), [-sag, -sag])
    return float(np.linalg.norm(p)), float(shift @ p / np.linalg.norm(p))


def test_cone(tmp):
    path = os.path.join(tmp, "cone.xyzr")
    with open(path, "w") as f:
        for x, y, z in cone_cup():
            f.write("%.9f %.9f %.9f %.3f\n" % (x, y, z, R))
    for probe in (0.0, 1.4):
        r = cavities(path, probe)
        name = "conical pit probe %g" % probe
        big = [q for q in r["pockets"] if q["persistence"] > 1.0]
        if not check(len(big) == 1, "%s: %d large pockets, expected 1" % (name, len(big))):
            continue
        q = big[0]
        check(abs(q["mouth_radius"] - (CA - R)) < 1e-6, "%s: mouth radius %.6f, analytic %.6f" % (name, q["mouth_radius"], CA - R))
        check_mouth(name, q, int(round(2 * math.pi * CA)), CA, CA - R)
        depth, tol = cone_depth(R + probe)
        check(depth - 1e-6 <= q["depth"] <= depth + tol,
              "%s: depth %.6f, analytic %.6f (+%.3f)" % (name, q["depth"], depth, tol))
        check(q["fill_radius"] > q["mouth_radius"] + 1.0, "%s: fills at %.3f" % (name, q["fill_radius"]))
        ms_models(name, probe, q)
        print("%-20s mouth %.4f fill %.4f depth %.3f SA volume %.1f" % (name, q["mouth_radius"], q["fill_radius"], q["depth"], q["sa_volume"]))


def bracelet(n=24, rr=6.0, br=1.6, h=1.0):
    """Two rings of n balls (as tests/test_tunnels_grid.py): one tunnel whose
    bottleneck is rr - br, analytic."""
    a = 2 * np.pi * np.arange(n) / n
    ring = np.stack([rr * np.cos(a), rr * np.sin(a)], axis=1)
    top = np.column_stack([ring, np.full(n, h), np.full(n, br)])
    bot = np.column_stack([ring, np.full(n, -h), np.full(n, br)])
    return np.vstack([top, bot])


def same_tunnels(name, path, probe):
    """cavities --json lists exactly the tunnels of tunnels --json, and the
    text counts them on its first line; returns the tunnels."""
    r = cavities(path, probe)
    p = run(["tunnels", path, "--probe", "%g" % probe, "--json"])
    t = json.loads(p.stdout) if p.returncode == 0 else {"tunnels": None, "count": -1}
    check(r["tunnels"] == t["tunnels"] and r["counts"]["tunnels"] == t["count"],
          "%s: cavities lists %d tunnels, tunnels %d, same: %s"
          % (name, len(r["tunnels"]), t["count"], r["tunnels"] == t["tunnels"]))
    txt = run(["cavities", path, "--probe", "%g" % probe]).stdout.splitlines()
    n = t["count"]
    check(txt and txt[0].endswith(", %d %s" % (n, "tunnel" if n == 1 else "tunnels")),
          "%s: first line %r counts %d tunnels" % (name, txt[0] if txt else "", n))
    rows = txt[txt.index(next(l for l in txt if l.startswith("tunnels,"))) + 2:] if any(
        l.startswith("tunnels,") for l in txt) else []
    got = [float(l.split()[1]) for l in rows[:n]]
    want = [round(u["bottleneck_radius"], 3) for u in t["tunnels"] or []]
    check(got == want, "%s: text tunnel rows' bottlenecks %s, JSON %s" % (name, got, want))
    return r["tunnels"]


def test_tunnels(tmp):
    path = os.path.join(tmp, "bracelet.xyzr")
    with open(path, "w") as f:
        for x, y, z, rad in bracelet():
            f.write("%.10f %.10f %.10f %.10f\n" % (x, y, z, rad))
    for probe in (0.0, 1.4):
        ts = same_tunnels("bracelet probe %g" % probe, path, probe)
        if check(len(ts) == 1, "bracelet probe %g: %d tunnels, expected 1" % (probe, len(ts))):
            b = ts[0]["bottleneck_radius"]
            check(abs(b - (6.0 - 1.6)) < 1e-6, "bracelet probe %g: bottleneck %.9f, analytic 4.4"
                  % (probe, b))
    p = run(["build-demo", tmp])
    cnt = os.path.join(tmp, "cnt66.pdb")
    if check(p.returncode == 0 and os.path.exists(cnt), "build-demo: %s" % p.stderr.strip()):
        check(len(same_tunnels("cnt66", cnt, 1.4)) == 1, "cnt66: one tunnel")
    path = data("pdb/1ATP.pdb")
    if path:
        same_tunnels("1ATP", path, 1.4)


def test_voids():
    for rel in ("pdb/1ATP.pdb", "adk/adk_closed.pdb", "pdb/2P0R.pdb"):
        path = data(rel)
        if not path:
            continue
        r = cavities(path, 1.4)
        for v in r["voids"]:
            pers = v.get("persistence")
            if not check(pers is not None, "%s void %d: no persistence" % (rel, v["id"])):
                continue
            gap = pers["fills_at_probe"] - 1.4 - v["clearance"]
            check(abs(gap) <= 0.01, "%s void %d: fills at %.4f, probe + clearance %.4f"
                  % (rel, v["id"], pers["fills_at_probe"], 1.4 + v["clearance"]))
            check(pers["closes_at_probe"] <= 1.4 + 1e-9, "%s void %d: closed only at %.4f" % (rel, v["id"], pers["closes_at_probe"]))
        for q in r["pockets"]:
            check(q["mouth_radius"] > 1.4 and q["fill_radius"] - q["mouth_radius"] >= 0.2,
                  "%s pocket %d: mouth %.3f fill %.3f" % (rel, q["rank"], q["mouth_radius"], q["fill_radius"]))
        print("%-20s %d voids, %d pockets" % (rel, len(r["voids"]), len(r["pockets"])))


def test_cli(tmp):
    p = run(["cavities", "--help"])
    check(p.returncode == 0 and "usage: molmorph cavities" in p.stdout, "cavities --help")
    path = data("pdb/1ATP.pdb")
    p = run(["cavities", path])
    first = p.stdout.splitlines()[0] if p.stdout else ""
    check(p.returncode == 0 and first.startswith("cavities that hold a 1.4 Å probe: ")
          and first.endswith(" tunnels"), "first line: %r" % first)
    r = cavities(path, 1.4)
    check(first == "cavities that hold a 1.4 Å probe: %d voids, %d pockets, %d tunnels"
          % (r["counts"]["voids"], r["counts"]["pockets"], r["counts"]["tunnels"]),
          "first line matches the JSON counts")
    out = os.path.join(tmp, "c.json")
    p = run(["cavities", path, "-o", out])
    check(p.returncode == 0 and json.load(open(out))["counts"] == r["counts"], "-o OUT.json")
    p2 = run(["cavities", path, "--json"])
    check(p2.stdout == run(["cavities", path, "--json"]).stdout, "same input, same bytes")
    bad = os.path.join(tmp, "bad.pdb")
    with open(bad, "w") as f:
        f.write("ATOM      1  CA  ALA A   1      1.0x0   2.000   3.000  1.00  0.00           C\n")
    p = run(["cavities", bad])
    check(p.returncode == 2 and "bad.pdb:1" in p.stderr, "bad input exits 2 with file:line (%d %s)" % (p.returncode, p.stderr.strip()))
    p = run(["cavities", path, "--min-persistence", "x"])
    check(p.returncode == 1, "bad --min-persistence exits 1")
    p = run(["cavities"])
    check(p.returncode == 1, "no FILE exits 1")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        test_bottle(tmp)
        test_cone(tmp)
        test_tunnels(tmp)
        test_voids()
        test_cli(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
