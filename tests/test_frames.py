"""Frame sources against independent readers: DCD frames against MDAnalysis,
multi-model PDB frames against gemmi, list files against the files they name;
and the header's false frame count (adk_dims.dcd claims 500, holds 98)."""
import os
import shutil
import subprocess
import sys
import tempfile
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
import gemmi  # noqa: E402
from oracle import check, report, data, shared, skipped, MOLMORPH  # noqa: E402




def spheres(*args):
    p = subprocess.run([MOLMORPH, "spheres", "-q", *args], capture_output=True, text=True)
    if p.returncode:
        print(p.stderr, file=sys.stderr)
        return np.zeros((0, 4))
    return np.loadtxt(p.stdout.splitlines(), ndmin=2)


def dcd_frames(name, dcd, frames, total):
    """Frames of `dcd` (AdK atoms) against MDAnalysis reading it with the
    PSF; frame total + 1 does not exist."""
    top = data("adk/adk_closed.pdb")
    u = mda.Universe(data("adk/adk.psf"), dcd)
    check(len(u.trajectory) == total, f"{name}: MDAnalysis sees {len(u.trajectory)} frames")
    heavy = u.select_atoms("not name H*")
    for k in frames:
        u.trajectory[k - 1]
        ours = spheres(dcd, "--top", top, "--frame", str(k))
        check(ours.shape == (len(heavy), 4), f"{name} frame {k}: {ours.shape[0]} spheres vs {len(heavy)} heavy atoms")
        if ours.shape[0] == len(heavy):
            err = np.abs(ours[:, :3] - heavy.positions).max()
            check(err < 1e-3, f"{name} frame {k}: max coordinate difference {err:.2e} vs MDAnalysis")
    p = subprocess.run([MOLMORPH, "spheres", dcd, "--top", top, "--frame", str(total + 1)], capture_output=True)
    check(p.returncode == 2 and b"no frame %d" % (total + 1) in p.stderr, f"{name}: frame {total + 1} does not exist")


def test_dcd():
    dcd_frames("adk_dims_excerpt.dcd", data("adk/adk_dims_excerpt.dcd"), (1, 2, 6, 10, 11), 11)
    full = shared("adk/adk_dims.dcd")
    if full:  # its header says 500 frames, the file holds 98
        dcd_frames("adk_dims.dcd", full, (1, 2, 49, 97, 98), 98)
    else:
        skipped("the full 98-frame adk_dims.dcd against MDAnalysis")


def test_models_and_lists():
    nmr = data("odd/nmr_neopetrosiamide.pdb")
    st = gemmi.read_structure(nmr)
    for k in (1, 7, 24):
        ref = np.array([a.pos.tolist() for ch in st[k - 1] for r in ch for a in r
                        if a.element.name not in ("H", "D")])
        ours = spheres(nmr, "--frame", str(k))
        check(ours.shape[0] == len(ref) and np.abs(ours[:, :3] - ref).max() < 1e-3
              if ours.shape[0] == len(ref) else False, f"NMR frame {k} equals gemmi's model {k}")
        check(np.array_equal(ours, spheres(nmr, "--model", str(k))), f"--frame {k} = --model {k}")
    with tempfile.TemporaryDirectory() as tmp:
        lst = os.path.join(tmp, "ensemble.txt")
        members = [data("chk1/" + n) for n in ("3ot3.pdb", "5opb.pdb", "2yex.pdb")]
        if not members[2]:
            skipped("CHK1 2yex as a list member")
        members = [os.path.abspath(m) for m in members if m]
        with open(lst, "w") as f:
            f.write("# CHK1 members\n" + "\n".join(members) + "\n")
        for k, m in enumerate(members, 1):
            check(np.array_equal(spheres(lst, "--frame", str(k)), spheres(m)),
                  f"list frame {k} is {os.path.basename(m)}")
        # A list names its members relative to its own folder.
        sub = os.path.join(tmp, "sub")
        os.mkdir(sub)
        for m in members[:2]:
            shutil.copy(m, sub)
        with open(os.path.join(sub, "list.txt"), "w") as f:
            f.write("\n".join(os.path.basename(m) for m in members[:2]) + "\n")
        check(np.array_equal(spheres(os.path.join(sub, "list.txt"), "--frame", "2"), spheres(members[1])),
              "a list's relative names resolve relative to its folder")
    rel = shared("chk1/fpocket-mdpocket-input.txt")
    if rel:
        check(np.array_equal(spheres(rel, "--frame", "2"), spheres(data("chk1/3ot3.pdb"))),
              "mdpocket's input list resolves relative to its folder")
    else:
        skipped("mdpocket's input list of the ten CHK1 structures")


if __name__ == "__main__":
    test_dcd()
    test_models_and_lists()
    sys.exit(report())
