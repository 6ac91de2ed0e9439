"""tests/test_match_assembly.py — names-free matching of rigid copies of
multi-chain assemblies, and of an NMR ensemble (issue 13, "Shape
matching").

(a) Assemblies.  One real chain (1UYD's protein, heavy atoms) is built
    here into a C2 homodimer and a C5 ring (numpy: each copy the chain
    under the symmetry's rotation, as close as 3.5 Å between chains
    allows).  B is the assembly under a random rotation and translation,
    every coordinate jittered (Gaussian, 0.05 Å), the atom records
    shuffled; `molmorph morph --match shape` pairs A with B.  The pose is
    judged by an independent Kabsch (numpy SVD) on the reported pairs,
    against the truth modulo the assembly's symmetry: the rotation error is
    the smallest angle between that fit and R·S_k over the symmetry's
    rotations S_k, and a pair is right when it is the true partner under
    that S_k (chain i of A onto chain i+k of B).  Targets: every run within
    1° and at least 99% of the pairs right.  Each run also asks the report
    to say that the pose is ambiguous (a permutation of identical chains
    scores as well) with the alternatives' scores.
(b) NMR.  Model 1 of the neopetrosiamide ensemble against every other
    model, --match shape; the rotation of our fit on the reported pairs
    must be within 5° of the rotation a Kabsch on the true (same-name)
    correspondence gives.
Prints per-run angles; "N passed, N failed"; exits non-zero on failure.
Runs: MM_ASSEMBLY_RUNS (default 20 per assembly; under the sanitizer
build, MM_BUILD ending in -san, 2 per assembly and NMR models 2-3 only:
the same checks on fewer inputs).  A, its spheres and the assembly's
spacing are the same in every run of an assembly and are made once.
"""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
import numpy as np
from scipy.spatial import cKDTree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oracle import check, report, data, skipped, MOLMORPH  # noqa: E402

MATCH = os.environ.get("MM_ASSEMBLY_MATCH", "shape")
SAN = os.environ.get("MM_BUILD", "build").rstrip("/").endswith("-san")
RUNS = int(os.environ.get("MM_ASSEMBLY_RUNS", "2" if SAN else "20"))


def chain_atoms(path):
    """Heavy atoms of the first chain's polymer residues: a list of
    (name, resname, resseq, element) and an n x 3 array."""
    st = gemmi.read_structure(path)
    st.remove_ligands_and_waters()
    st.remove_hydrogens()
    ids, xyz = [], []
    for res in st[0][0]:
        for at in res:
            if at.altloc not in ("\0", "A"):
                continue
            ids.append((at.name, res.name, res.seqid.num, at.element.name))
            xyz.append([at.pos.x, at.pos.y, at.pos.z])
    return ids, np.array(xyz)


def axis_rotation(u, deg):
    u = np.asarray(u, float) / np.linalg.norm(u)
    t = np.radians(deg)
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * (k @ k)


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def assembly(xyz, n):
    """Cn copies of the chain about the z axis through the origin, the chain
    moved out along x until no two chains come closer than 3.5 Å.  Returns
    the coordinates (chain after chain) and the symmetry's rotations."""
    ops = [axis_rotation([0, 0, 1], 360.0 * k / n) for k in range(n)]
    base = xyz - xyz.mean(axis=0)
    for d in np.arange(5.0, 200.0, 0.5):
        one = base + [d, 0, 0]
        copies = [one @ s.T for s in ops]
        t0 = cKDTree(copies[0])
        if all(t0.query(c)[0].min() >= 3.5 for c in copies[1:]):
            return np.vstack(copies), ops
    raise RuntimeError("no spacing found")


def write_pdb(path, ids, xyz, order):
    with open(path, "w") as f:
        for serial, i in enumerate(order, 1):
            name, resname, resseq, elem, chain = ids[i]
            nm = name if len(name) == 4 or len(elem) == 2 else " " + name
            f.write("ATOM  %5d %-4s %3s %1s%4d    %8.3f%8.3f%8.3f  1.00  0.00          %2s\n"
                    % (serial % 100000, nm, resname, chain, resseq,
                       xyz[i, 0], xyz[i, 1], xyz[i, 2], elem))
        f.write("END\n")


def kabsch(p, q):
    """Rotation R minimising |R (p - p̄) - (q - q̄)|, by SVD."""
    pc, qc = p - p.mean(axis=0), q - q.mean(axis=0)
    u, _, vt = np.linalg.svd(pc.T @ qc)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    return vt.T @ np.diag([1, 1, d]) @ u.T


def angle(r1, r2):
    c = (np.trace(r1.T @ r2) - 1) / 2
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


def run_morph(a, b, tmp):
    rep = os.path.join(tmp, "r.json")
    p = subprocess.run([MOLMORPH, "morph", a, b, "--match", MATCH, "--frames", "2", "-q",
                        "-o", os.path.join(tmp, "m.pdb"), "--report", rep, "--no-timing"],
                       capture_output=True)
    if not check(p.returncode == 0, "morph %s %s: %s" % (a, b, p.stderr.decode()[-300:])):
        return None
    return json.load(open(rep))


def sphere_xyz(path, tmp):
    out = os.path.join(tmp, "s.xyzr")
    p = subprocess.run([MOLMORPH, "spheres", path, "-o", out], capture_output=True)
    check(p.returncode == 0, "molmorph spheres %s" % path)
    return np.array([[float(v) for v in l.split()[:3]] for l in open(out) if l.strip()])


def sphere_index(path, xyz, tmp):
    """For each of our spheres of path, the row of xyz it is (by its
    coordinates); None when some sphere is no row."""
    rows = {tuple(np.round(x, 3)): i for i, x in enumerate(xyz)}
    idx = [rows.get(tuple(np.round(x, 3))) for x in sphere_xyz(path, tmp)]
    ok = len(idx) == len(xyz) and None not in idx
    check(ok, "%s: our spheres are exactly the atoms written" % path)
    return np.array(idx) if ok else None


def one_assembly(label, ids1, built, nchains, seed, tmp):
    """One run on the assembly built by build_a (A written, its spheres
    mapped): B is A under seed's rotation, jitter and shuffle."""
    raw, xyz, ops, ids, a, sa = built
    m = len(ids1)
    rng = np.random.default_rng(seed)
    r_true = random_rotation(rng)
    xyz_b = raw @ r_true.T + rng.uniform(-30, 30, size=3) + rng.normal(0, 0.05, size=xyz.shape)
    xyz_b = np.round(xyz_b, 3)
    order = rng.permutation(len(ids))
    b = os.path.join(tmp, "b.pdb")
    write_pdb(b, ids, xyz_b, order)
    rep = run_morph(a, b, tmp)
    if rep is None:
        return None
    # Our sphere order need not be the file's: map both by coordinates.
    sb = sphere_index(b, xyz_b, tmp)
    if sa is None or sb is None:
        return None
    pairs = np.array(rep["pairs"])
    pairs = np.column_stack([sa[pairs[:, 0]], sb[pairs[:, 1]]])
    r_fit = kabsch(xyz[pairs[:, 0]], xyz_b[pairs[:, 1]])
    errs = [angle(r_fit, r_true @ s) for s in ops]
    k = int(np.argmin(errs))
    # Under S_k atom j of chain c is atom j of chain c + k.
    img = (pairs[:, 0] // m + k) % nchains * m + pairs[:, 0] % m
    right = float(np.mean(img == pairs[:, 1]))
    amb = rep["match"].get("ambiguous")
    print("%s run %2d: rotation error %.3f deg (symmetry op %d), %.2f%% pairs right, "
          "overlap %.3f, ambiguous %s" % (label, seed, errs[k], k, 100 * right,
                                          rep["match"].get("overlap", 0),
                                          None if amb is None else [round(x["score"], 3) for x in amb["alternatives"]]),
          flush=True)
    # Rigid copies: some pose puts every centre inside B's union, so the
    # global search must not keep a partial fit (it kept 0.45 on run 211
    # before the reserve of seeds).
    check(rep["match"]["overlap"] >= 0.99, "%s run %d: global overlap %.3f, want >= 0.99"
          % (label, seed, rep["match"]["overlap"]))
    check(right >= 0.99, "%s run %d: %.2f%% of the pairs right up to the symmetry, want >= 99%%"
          % (label, seed, 100 * right))
    check(amb is not None and len(amb["alternatives"]) >= 2,
          "%s run %d: the report names the pose ambiguous with its alternatives" % (label, seed))
    return errs[k]


def build_a(ids1, xyz1, nchains, tmp):
    """The assembly (as computed and rounded as written), its symmetry, the atom records,
    A's file and A's sphere index: the same for every run."""
    raw, ops = assembly(xyz1, nchains)
    xyz = np.round(raw, 3)
    ids = [ident + ("ABCDEFGH"[c],) for c in range(nchains) for ident in ids1]
    a = os.path.join(tmp, "a%d.pdb" % nchains)
    write_pdb(a, ids, xyz, range(len(ids)))
    return raw, xyz, ops, ids, a, sphere_index(a, xyz, tmp)


def assemblies(tmp):
    ids1, xyz1 = chain_atoms(data("pdb/1UYD.pdb.gz"))
    for label, n, base in (("dimer", 2, 100), ("C5 ring", 5, 200)):
        built = build_a(ids1, xyz1, n, tmp)
        if built[5] is None:
            continue
        angles = [one_assembly(label, ids1, built, n, base + s, tmp) for s in range(RUNS)]
        good = sum(1 for x in angles if x is not None and x <= 1.0)
        print("%s: %d of %d runs within 1 deg" % (label, good, RUNS))
        check(good == RUNS, "%s: %d of %d runs within 1 deg, want all" % (label, good, RUNS))


def nmr(tmp):
    path = data("odd/nmr_neopetrosiamide.pdb")
    if path is None:
        skipped("NMR ensemble odd/nmr_neopetrosiamide.pdb")
        return
    st = gemmi.read_structure(path)
    st.remove_hydrogens()
    models = []
    for mdl in st:
        models.append({(ch.name, r.seqid.num, r.seqid.icode, a.name): np.array([a.pos.x, a.pos.y, a.pos.z])
                       for ch in mdl for r in ch for a in r})
    worst = 0.0
    xa = sphere_xyz("%s@1" % path, tmp)
    for k in range(2, (3 if SAN else len(models)) + 1):
        rep = run_morph("%s@1" % path, "%s@%d" % (path, k), tmp)
        if rep is None:
            continue
        xb = sphere_xyz("%s@%d" % (path, k), tmp)
        pairs = np.array(rep["pairs"])
        r_fit = kabsch(xa[pairs[:, 0]], xb[pairs[:, 1]])
        keys = [key for key in models[0] if key in models[k - 1]]
        r_true = kabsch(np.array([models[0][q] for q in keys]), np.array([models[k - 1][q] for q in keys]))
        e = angle(r_fit, r_true)
        e_rep = angle(np.array(rep["transform"]["rotation"]), r_true)
        worst = max(worst, e)
        print("NMR model 1 -> %d: %.2f deg from the same-name Kabsch (the report's transform %.2f), "
              "overlap %.3f" % (k, e, e_rep, rep["match"].get("overlap", 0)), flush=True)
        check(e <= 5.0, "NMR model 1 -> %d: %.2f deg off, want <= 5" % (k, e))
    print("NMR: worst %.2f deg" % worst)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        if os.environ.get("MM_ASSEMBLY_ONLY") != "nmr":
            assemblies(tmp)
        if os.environ.get("MM_ASSEMBLY_ONLY") != "assembly":
            nmr(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
