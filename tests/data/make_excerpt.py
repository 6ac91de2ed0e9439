#!/usr/bin/python3
"""Writes tests/data/adk/adk_dims_excerpt.dcd: frames 1, 11, 21, ..., 91 and 98
(the last) of the 98-frame AdK closed -> open path adk_dims.dcd from the
MDAnalysis test suite, as a CHARMM DCD written by MDAnalysis' DCDWriter.

    /usr/bin/python3 tests/data/make_excerpt.py [SHARED_DATA] [OUT]

SHARED_DATA defaults to ../shared/data, OUT to tests/data/adk/adk_dims_excerpt.dcd.
Run from the project root; the output is a copy of coordinates, so running it
again gives the same frames (MDAnalysis writes no timestamp into a DCD).
"""
import os
import sys

import MDAnalysis as mda

FRAMES = list(range(0, 98, 10)) + [97]  # 0-based: every 10th frame and the last


def main():
    shared = sys.argv[1] if len(sys.argv) > 1 else "../shared/data"
    out = sys.argv[2] if len(sys.argv) > 2 else "tests/data/adk/adk_dims_excerpt.dcd"
    u = mda.Universe(os.path.join(shared, "adk", "adk.psf"), os.path.join(shared, "adk", "adk_dims.dcd"))
    with mda.Writer(out, n_atoms=u.atoms.n_atoms) as w:
        for k in FRAMES:
            u.trajectory[k]
            w.write(u.atoms)
    print(f"{out}: {len(FRAMES)} frames of {u.atoms.n_atoms} atoms (source frames "
          f"{', '.join(str(k + 1) for k in FRAMES)})")


if __name__ == "__main__":
    main()
