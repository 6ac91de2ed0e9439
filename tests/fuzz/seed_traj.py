"""Writes small XTC and TRR seeds for the fuzz targets into DIR/xtc and
DIR/trr with MDAnalysis' own writers, from tests/data's AdK structure and
DCD excerpt: a few frames of the first atoms (compressed XTC frames), of 5
atoms (XTC's uncompressed frames), and TRR frames with and without
velocities, forces and box.  Usage: seed_traj.py DIR"""
import os
import sys
import warnings

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
adk = os.path.join(here, "..", "data", "adk")
out = sys.argv[1]
for sub in ("xtc", "trr"):
    os.makedirs(os.path.join(out, sub), exist_ok=True)
u = mda.Universe(os.path.join(adk, "adk_closed.pdb"), os.path.join(adk, "adk_dims_excerpt.dcd"))
for n, frames in ((60, 4), (5, 3), (400, 2)):
    sel = u.atoms[:n]
    with mda.Writer(os.path.join(out, "xtc", "adk%d.xtc" % n), n) as w:
        for ts in u.trajectory[:frames]:
            w.write(sel)
import numpy as np  # noqa: E402
from MDAnalysis.coordinates.memory import MemoryReader  # noqa: E402

for n, frames in ((40, 3), (7, 2)):
    xyz = np.array([u.atoms[:n].positions for ts in u.trajectory[:frames]])
    m = mda.Universe.empty(n, trajectory=True, velocities=True, forces=True)
    m.load_new(xyz, format=MemoryReader, velocities=xyz * 0.5, forces=-xyz,
               dimensions=np.array([[50, 60, 70, 90, 90, 90]] * frames, dtype=np.float32))
    with mda.Writer(os.path.join(out, "trr", "adk%d.trr" % n), n) as w:
        for ts in m.trajectory:
            w.write(m.atoms)
