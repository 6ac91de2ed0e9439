"""`molmorph track` decides a void's end in the void's own space (issue
12): checked against an independent grid flood fill (numpy and
scipy.ndimage) of the frame where the void ends.  At the void's last centre
(its deepest point in the frame before): "vanishes" must leave no empty
space (the point is inside a ball, by numpy distances), "opens" must leave empty space
that the flood fill connects to the outside of the molecule."""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import ndimage

from oracle import MOLMORPH, check, data, report, shared

H = 0.2  # grid step (Å)


def spheres(args, k, tmp):
    out = os.path.join(tmp, f"f{k}.xyzr")
    subprocess.run([MOLMORPH, "spheres"] + args + ["--frame", str(k), "-q", "-o", out],
                   check=True)
    a = np.loadtxt(out, usecols=(0, 1, 2, 3), ndmin=2)
    return a[:, :3], a[:, 3]


def grid(xyz, r):
    """Occupied voxels and the labels of the empty ones; label of the
    outside (the component at the box's corner) and the grid origin."""
    lo = xyz.min(0) - r.max() - 2 * H
    shape = np.ceil((xyz.max(0) + r.max() + 2 * H - lo) / H).astype(int) + 1
    occ = np.zeros(shape, bool)
    for c, rad in zip(xyz, r):
        i0 = np.floor((c - rad - lo) / H).astype(int)
        i1 = np.ceil((c + rad - lo) / H).astype(int) + 1
        ax = [lo[d] + H * np.arange(i0[d], i1[d]) - c[d] for d in range(3)]
        d2 = ax[0][:, None, None] ** 2 + ax[1][None, :, None] ** 2 + ax[2][None, None, :] ** 2
        occ[i0[0]:i1[0], i0[1]:i1[1], i0[2]:i1[2]] |= d2 < rad * rad
    lab, _ = ndimage.label(~occ)
    return occ, lab, lab[0, 0, 0], lo


def test_events():
    top, dcd = data("adk/adk_closed.pdb"), shared("adk/adk_dims.dcd") or data("adk/adk_dims_excerpt.dcd")
    args = [dcd, "--top", top, "--probe", "1.4"]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "t.json")
        subprocess.run([MOLMORPH, "track"] + args + ["-q", "-o", out], check=True)
        rep = json.load(open(out))
        centre = {}  # (frame, track) -> centre
        for fr in rep["frames"]:
            for v in fr["voids"]:
                centre.setdefault((fr["frame"], v["track"]), v["center"])
        ends = [(e["frame"], t["id"], e["type"]) for t in rep["tracks"] for e in t["events"]
                if e["type"] in ("vanishes", "opens")]
        # A few sampled frames (every event of them is checked).
        frames = sorted({f for f, _, _ in ends})[:: max(1, len({f for f, _, _ in ends}) // 6)][:6]
        n = {"vanishes": [0, 0], "opens": [0, 0]}
        for k in frames:
            xyz, r = spheres(args, k, tmp)
            occ, lab, outside, lo = grid(xyz, r)
            for f, t, typ in ends:
                if f != k or (k - 1, t) not in centre:
                    continue
                c = np.array(centre[k - 1, t])
                i = tuple(np.round((c - lo) / H).astype(int))
                gap = float((np.linalg.norm(xyz - c, axis=1) - r).min())
                # Filled is decided at the exact point (numpy distances): the
                # voxel nearest it lies up to 0.17 Å away, and on the excerpt a
                # centre 0.037 Å inside a ball rounded onto an empty voxel.
                # Connection to the outside needs the grid's flood fill.
                ok = gap < 0 if typ == "vanishes" else (not occ[i] and lab[i] == outside)
                if not ok:
                    print(f"  frame {k} track {t} {typ}: grid voxel {'filled' if occ[i] else 'empty'}, "
                          f"exact distance to the nearest sphere surface {gap:.4f} Å")
                n[typ][0] += bool(ok)
                n[typ][1] += 1
        print(f"  frames {frames}: vanishes {n['vanishes'][0]}/{n['vanishes'][1]} filled at the "
              f"last centre, opens {n['opens'][0]}/{n['opens'][1]} empty and outside")
        check(n["vanishes"][1] + n["opens"][1] > 0, "sampled frames have end events")
        check(n["vanishes"][0] == n["vanishes"][1],
              "every 'vanishes' leaves no empty space at the void's last centre")
        check(n["opens"][0] == n["opens"][1],
              "every 'opens' leaves empty space connected to the outside")


if __name__ == "__main__":
    test_events()
    sys.exit(report())
