"""Paths against simulation: our morph of AdK closed -> open against the
DIMS transition path (../shared/data/adk/adk_dims.dcd, 98 frames; the
11-frame excerpt in tests/data without it) by Path Similarity Analysis,
with MDAnalysis.analysis.psa's discrete Frechet and Hausdorff distances as
the oracle (Seyler et al. 2015).  Every frame of both paths is superposed
onto the closed structure on CA atoms first (MDAnalysis.analysis.align's
rotation_matrix), as PSAnalysis does.  Prints the table for --method
corkscrew, residue and linear; the default must be no farther from DIMS
than linear by Frechet.

Domains: AdK's domains against the literature (Beckstein et al. 2009,
J Mol Biol 394:160, the DIMS paper: NMP 30-59, LID 122-159, CORE the
rest; hinges near 30, 59, 122 and 159)."""
import json
import os
import subprocess
import sys
import tempfile
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oracle import MOLMORPH, data, report, shared  # noqa: E402
from oracle import check as _check  # noqa: E402


def check(cond, what, got=None):
    """oracle.check, with what we got in the message."""
    _check(cond, what if got is None else f"{what} (got {got})")

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.analysis import psa  # noqa: E402
from MDAnalysis.analysis.align import rotation_matrix  # noqa: E402

CLOSED, OPEN = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
PSF = data("adk/adk.psf")
DCD = shared("adk/adk_dims.dcd") or data("adk/adk_dims_excerpt.dcd")


def fitted(frames, ref):
    """Each frame (N x 3) superposed onto ref on all its atoms."""
    rc = ref - ref.mean(axis=0)
    out = []
    for x in frames:
        xc = x - x.mean(axis=0)
        R, _ = rotation_matrix(xc, rc)
        out.append(xc @ np.asarray(R).T)
    return np.array(out)


def ca_path(u, ref):
    ca = u.select_atoms("name CA")
    return fitted([ca.positions.astype(float).copy() for _ in u.trajectory], ref)


def morph(tmp, method):
    tag = (method or "default").replace(" ", "_")
    out, rep = os.path.join(tmp, tag + ".pdb"), os.path.join(tmp, tag + ".json")
    args = [MOLMORPH, "morph", CLOSED, OPEN, "--frames", "50", "-q", "--no-timing", "-o", out,
            "--report", rep] + (["--method"] + method.split() if method else [])
    r = subprocess.run(args, capture_output=True, text=True)
    check(r.returncode == 0, f"morph --method {method or '(default)'} exits 0", r.stderr[-300:])
    return out, json.load(open(rep)) if r.returncode == 0 else None


def paths():
    ref = mda.Universe(CLOSED).select_atoms("name CA").positions.astype(float)
    dims = ca_path(mda.Universe(PSF, DCD), ref)
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for method in ("corkscrew", "corkscrew --stagger 0", "residue", "linear", None):
            out, rep = morph(tmp, method)
            path = ca_path(mda.Universe(out), ref)
            check(path.shape[1] == dims.shape[1], f"{method}: CA atoms as many as DIMS's",
                  f"{path.shape} vs {dims.shape}")
            name = method or "default (" + rep["interpolation"]["method"] + ")"
            rows[name] = (psa.discrete_frechet(path, dims), psa.hausdorff(path, dims))
    print(f"PSA against DIMS ({os.path.basename(DCD)}, {len(dims)} frames), CA, Å:")
    print("  %-24s %8s %9s" % ("method", "Fréchet", "Hausdorff"))
    for name, (f, h) in rows.items():
        print("  %-24s %8.3f %9.3f" % (name, f, h))
    default = [v for k, v in rows.items() if k.startswith("default")][0]
    check(default[0] <= rows["linear"][0] + 1e-6, "default no farther from DIMS than linear by "
          "Fréchet", f"{default[0]:.3f} vs {rows['linear'][0]:.3f}")
    for name, (f, h) in rows.items():
        check(h <= f + 1e-9, f"{name}: Hausdorff <= Fréchet (a property of the two distances)")


def ranges(text):
    """'1-29,60-121' -> set of residue numbers (chain prefixes dropped)."""
    out = set()
    for part in filter(None, text.split(",")):
        part = part.split(":")[-1]
        lo, _, hi = part.partition("-")
        out |= set(range(int(lo), int(hi or lo) + 1))
    return out


def domains():
    with tempfile.TemporaryDirectory() as tmp:
        rep = os.path.join(tmp, "r.json")
        r = subprocess.run([MOLMORPH, "morph", CLOSED, OPEN, "--domains", "-q", "--no-timing",
                            "-o", os.path.join(tmp, "m.pdb"), "--report", rep],
                           capture_output=True, text=True)
        check(r.returncode == 0, "morph --domains exits 0", r.stderr[-300:])
        d = json.load(open(rep))["domains"]
    check(len(d["domains"]) == 3, "AdK: three domains", len(d["domains"]))
    lit = {"NMP": set(range(30, 60)), "LID": set(range(122, 160))}
    lit["CORE"] = set(range(1, 215)) - lit["NMP"] - lit["LID"]
    found = [ranges(x["residues"]) for x in d["domains"]]
    for name, want in lit.items():
        best = max(found, key=lambda s: len(s & want) / len(s | want))
        jac = len(best & want) / len(best | want)
        print(f"  {name}: literature {len(want)} residues, ours {len(best)}, Jaccard {jac:.2f}")
        check(jac >= 0.6, f"AdK {name} overlaps the literature's (Jaccard >= 0.6)", jac)
    hinges = sorted(ranges(d["hinges"]))
    for h in (30, 59, 122, 159):
        near = min(abs(h - x) for x in hinges) if hinges else 999
        print(f"  literature hinge {h}: nearest hinge residue {near} away")
        check(near <= 16, f"a hinge residue within 16 of residue {h}", near)


def waypoints():
    """morph A B A --frames 21: 10 steps a segment, frame 11 is B and frame
    21 is A exactly (as MDAnalysis reads the trajectory)."""
    with tempfile.TemporaryDirectory() as tmp:
        out, rep = os.path.join(tmp, "w.pdb"), os.path.join(tmp, "w.json")
        r = subprocess.run([MOLMORPH, "morph", CLOSED, OPEN, CLOSED, "--frames", "21", "-q",
                            "--no-timing", "-o", out, "--report", rep], capture_output=True,
                           text=True)
        check(r.returncode == 0, "morph A B A exits 0", r.stderr[-300:])
        u = mda.Universe(out)
        check(len(u.trajectory) == 21, "waypoints: 21 frames", len(u.trajectory))
        ca = u.select_atoms("name CA")
        for frame, path in ((10, OPEN), (20, CLOSED), (0, CLOSED)):
            u.trajectory[frame]
            want = mda.Universe(path).select_atoms("name CA").positions
            err = float(np.abs(ca.positions - want).max())
            check(err < 1e-3, f"waypoints: frame {frame + 1} is {os.path.basename(path)}", err)
        segs = json.load(open(rep))["waypoints"]
        check([w["frames"] for w in segs] == [11, 11], "waypoints: 11 frames a segment",
              [w["frames"] for w in segs])


def options():
    """Bad values are usage errors (exit 1); a rate changes the inner frames
    but not the ends; the same options give byte-identical output."""
    base = [MOLMORPH, "morph", CLOSED, OPEN, "--frames", "5", "-q"]
    for bad in (["--method", "spiral"], ["--rate", "fast"], ["--stagger", "1"],
                ["--stagger", "-0.1"]):
        r = subprocess.run(base + bad + ["-o", "-"], capture_output=True, text=True)
        check(r.returncode == 1 and "morph" in r.stderr, f"{' '.join(bad)} is a usage error",
              r.returncode)
    outs = {}
    for rate in ("linear", "sinusoidal", "sinusoidal"):
        r = subprocess.run(base + ["--rate", rate, "-o", "-"], capture_output=True, text=True)
        models = r.stdout.split("MODEL")
        outs.setdefault(rate, []).append(models)
    lin, sin = outs["linear"][0], outs["sinusoidal"][0]
    check(outs["sinusoidal"][0] == outs["sinusoidal"][1], "same options, identical output")
    check(lin[1] == sin[1] and lin[-1] == sin[-1], "--rate keeps the end frames")
    check(lin[2] != sin[2], "--rate sinusoidal moves the inner frames")


if __name__ == "__main__":
    if not (CLOSED and OPEN and PSF and DCD):
        print("skipped: AdK data missing")
    else:
        paths()
        domains()
        waypoints()
        options()
    sys.exit(report())
