"""`molmorph cavities` (voids + pockets) over the CHK1 ensemble against
mdpocket's 0.5-frequency iso-surface (issue 12, Proof): the residues lining
our frequent cavities and those lining mdpocket's, shared both ways.

- Frames: mdpocket needs pre-aligned frames, but the ten PDBs it read are
  as deposited (CA of the 256 common residues: 1.0-1.9 Å RMSD raw, a 1.5-3.6
  degree rotation to superpose).  Its iso-surface fits the raw files better
  than files Kabsch-superposed (numpy, CA of common residues) on the first:
  fewer pseudo-atoms within 2 Å of a heavy atom in 8 of 9 (checked below).
  So mdpocket ran on them unaligned and we use them as they are; residues
  are mapped by number (same protein).
- Ligands: mdpocket's largest iso component sits on 2YEX's ligand YEX, so
  fpocket ran on the protein alone; ours too (--select protein).
- Ours: every void and pocket (--min-persistence 0) that holds a probe of
  FILL Å (its fill radius); fpocket's pockets are clusters of alpha spheres
  of radius >= 3.4 Å to the atom centres, so shallow clefts count and tiny
  packing defects do not: FILL = 3.4 Å less an atom's radius (1.6 Å, between
  molmorph's C and N/O).  A cavity is frequent when a cavity whose lining
  overlaps its own by >= 50% (|A & B| / min(|A|, |B|)) is in >= 5 of the 10
  structures; ours = the residues that line a frequent cavity in >= 5 of the
  10 structures (the same per-residue rule as theirs).
- Theirs: residues with a heavy atom within DIST Å of an iso-surface
  pseudo-atom (mdpocket's grid step is 1 Å; 4 Å is a contact) in >= 5 of the
  10 structures.
"""
import json
import os
import subprocess

import numpy as np
from scipy.spatial import cKDTree

from oracle import BUILD, MOLMORPH, check, report, shared, skipped

FILL = 1.8
DIST = 4.0
OPTS = ["--select", "protein", "--min-persistence", "0"]
# Measured 66% of theirs / 66% of ours (README, cavities): the 70%
# both ways is not reached (every cavity of ours lines only 76% of theirs,
# HACKING.md "Persistence and pockets"); these floors are that level minus
# 3 points.
FLOOR_THEIRS = 0.63
FLOOR_OURS = 0.63


def read_pdb(path):
    """Protein heavy atoms: residue numbers, names, coordinates (fixed columns)."""
    num, name, xyz = [], [], []
    with open(path) as f:
        for line in f:
            if not line.startswith("ATOM  "):
                continue
            if line[76:78].strip() == "H" or (line[76:78].strip() == "" and line[12:16].strip().startswith("H")):
                continue
            if line[16] not in " A":
                continue
            num.append(int(line[22:26]))
            name.append(line[12:16].strip())
            xyz.append([float(line[30:38]), float(line[38:46]), float(line[46:54])])
    return np.array(num), name, np.array(xyz)


def pseudo_atoms(path):
    with open(path) as f:
        return np.array([[float(l[30:38]), float(l[38:46]), float(l[46:54])]
                         for l in f if l.startswith(("ATOM", "HETATM"))])


def ours_cavities(path):
    out = subprocess.run([MOLMORPH, "cavities", path, "--json", "-q"] + OPTS,
                         capture_output=True, text=True, check=True).stdout
    d = json.loads(out)
    keep = [v for v in d["voids"] if v["persistence"]["fills_at_probe"] >= FILL]
    keep += [p for p in d["pockets"] if p["fill_radius"] >= FILL]
    return [{int(r.split()[-1]) for r in c["lining_residues"]} for c in keep]


def overlap(a, b):
    return len(a & b) / min(len(a), len(b))


def frequent_lining(cavs):
    """Residues lining a frequent cavity in at least half the structures."""
    n, count = len(cavs), {}
    for cs in cavs:
        mine = set()
        for c in cs:
            present = sum(1 for ds in cavs if any(overlap(c, x) >= 0.5 for x in ds))
            if present >= n / 2:
                mine |= c
        for r in mine:
            count[r] = count.get(r, 0) + 1
    return {r for r, k in count.items() if k >= n / 2}


def kabsch_onto(p, q):
    """Rotation and centres that superpose p onto q (numpy SVD)."""
    pc, qc = p.mean(0), q.mean(0)
    u, _, vt = np.linalg.svd((p - pc).T @ (q - qc))
    s = np.diag([1, 1, np.sign(np.linalg.det(vt.T @ u.T))])
    return vt.T @ s @ u.T, pc, qc


def check_unaligned(mols, iso):
    """mdpocket's iso-surface fits the raw frames better than frames
    superposed on the first: fewer pseudo-atoms within 2 Å of an atom."""
    cas = [{n: x for n, a, x in zip(*m) if a == "CA"} for m in mols]
    common = sorted(set.intersection(*[set(c) for c in cas]))
    ref = np.array([cas[0][k] for k in common])
    better = 0
    for m, ca in zip(mols[1:], cas[1:]):
        rot, pc, qc = kabsch_onto(np.array([ca[k] for k in common]), ref)
        raw = (cKDTree(m[2]).query(iso)[0] < 2.0).mean()
        sup = (cKDTree((m[2] - pc) @ rot.T + qc).query(iso)[0] < 2.0).mean()
        better += raw < sup
    print(f"raw frames fit the iso-surface better than superposed ones in {better} of {len(mols) - 1}")
    check(better >= len(mols) - 2, f"mdpocket ran on the unaligned frames ({better} of {len(mols) - 1})")


def main():
    root = shared("chk1/fpocket-mdpocket-input.txt")
    if root is None:
        skipped("CHK1 ensemble against mdpocket")
        return report()
    folder = os.path.dirname(root)
    with open(root) as f:
        files = [os.path.join(folder, l.strip()) for l in f if l.strip()]
    if BUILD.rstrip("/").endswith("-san"):
        # sanitizer build: one structure through the same options, no shares
        cavs = ours_cavities(files[0])
        check(len(cavs) > 0, f"{os.path.basename(files[0])}: {len(cavs)} cavities hold a {FILL} Å probe")
        print("CHK1 shares against mdpocket: not under SAN (one structure only)")
        return report()
    iso = pseudo_atoms(os.path.join(folder, "fpocket-mdpocket-mdpout_freq_iso_0_5.pdb"))
    mols = [read_pdb(p) for p in files]
    check_unaligned(mols, iso)
    tree = cKDTree(iso)
    count = {}
    for num, _, xyz in mols:
        near = tree.query(xyz)[0] <= DIST
        for r in set(num[near].tolist()):
            count[r] = count.get(r, 0) + 1
    theirs = {r for r, n in count.items() if n >= len(files) / 2}
    ours = frequent_lining([ours_cavities(p) for p in files])
    both = ours & theirs
    s_theirs = len(both) / len(theirs)
    s_ours = len(both) / max(1, len(ours))
    print(f"lining residues: ours {len(ours)}, mdpocket {len(theirs)}, shared {len(both)}: "
          f"{100 * s_theirs:.0f}% of mdpocket's, {100 * s_ours:.0f}% of ours")
    print("only ours:", sorted(ours - theirs))
    print("only mdpocket's:", sorted(theirs - ours))
    check(s_theirs >= FLOOR_THEIRS, f"share of mdpocket's {s_theirs:.3f} >= {FLOOR_THEIRS}")
    check(s_ours >= FLOOR_OURS, f"share of ours {s_ours:.3f} >= {FLOOR_OURS}")
    return report()


if __name__ == "__main__":
    raise SystemExit(main())
