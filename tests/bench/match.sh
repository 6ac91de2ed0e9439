#!/bin/sh
# Benchmark: the shape matcher alone at 10k and 100k atoms (issue #14: goal
# <= 50 us of CPU per atom at 100k).  A is 1UYD's chain (heavy atoms) tiled
# into copies on a grid 60 Å apart, each copy under its own random rotation
# (so the assembly has no symmetry and one pose is right); B is A under a
# random rotation and translation, jittered 0.05 Å and shuffled.  `molmorph
# morph --match shape --frames 2` pairs them; the report's "timing" splits
# the matcher (hierarchy + signatures + alignment + matching, wall seconds of
# one thread) from the rest, and /usr/bin/time gives the process CPU.  Also
# prints the share of pairs that are right (the same atom), which must stay
# near 100%.  Sizes: MATCH_BENCH_SIZES (default "10000 100000").
M=${1:-bin/molmorph}; B=${2:-build}
DATA=${MM_SHARED_DATA:-../shared/data}
SRC=$DATA/pdb/1UYD.pdb
[ -f "$SRC" ] || SRC=tests/data/pdb/1UYD.pdb.gz
T=${MATCH_BENCH_DIR:-$(mktemp -d)}; [ -n "$MATCH_BENCH_DIR" ] || trap 'rm -rf "$T"' EXIT
for n in ${MATCH_BENCH_SIZES:-10000 100000}; do
    /usr/bin/python3 - "$SRC" "$n" "$T" <<'PY' || exit 1
import sys, gemmi, numpy as np
src, n, tmp = sys.argv[1], int(sys.argv[2]), sys.argv[3]
st = gemmi.read_structure(src)
st.remove_ligands_and_waters(); st.remove_hydrogens(); st.remove_alternative_conformations()
rows = [(a.name, r.name, r.seqid.num, a.element.name, [a.pos.x, a.pos.y, a.pos.z])
        for r in st[0][0] for a in r]
base = np.array([x[4] for x in rows]); base -= base.mean(axis=0)
rng = np.random.default_rng(n)
def rot():
    q = rng.normal(size=4); q /= np.linalg.norm(q); w, x, y, z = q
    return np.array([[1-2*(y*y+z*z), 2*(x*y-z*w), 2*(x*z+y*w)],
                     [2*(x*y+z*w), 1-2*(x*x+z*z), 2*(y*z-x*w)],
                     [2*(x*z-y*w), 2*(y*z+x*w), 1-2*(x*x+y*y)]])
copies = -(-n // len(rows)); side = int(np.ceil(copies ** (1 / 3)))
xyz, ids = [], []
for c in range(copies):
    g = np.array([c % side, c // side % side, c // side // side]) * 60.0
    xyz.append(base @ rot().T + g)
    ids += [r[:4] + ("ABCDEFGHIJKLMNOPQRSTUVWXYZ"[c % 26],) for r in rows]
xyz = np.vstack(xyz)[:n]; ids = ids[:n]
xyz_b = xyz @ rot().T + rng.uniform(-30, 30, 3) + rng.normal(0, 0.05, xyz.shape)
order = rng.permutation(n)
def write(path, x, order):
    with open(path, "w") as f:
        for s, i in enumerate(order, 1):
            name, resname, resseq, elem, chain = ids[i]
            nm = name if len(name) == 4 or len(elem) == 2 else " " + name
            f.write("ATOM  %5d %-4s %3s %1s%4d    %8.3f%8.3f%8.3f  1.00  0.00          %2s\n"
                    % (s % 100000, nm, resname, chain, resseq, x[i, 0], x[i, 1], x[i, 2], elem))
        f.write("END\n")
write(tmp + "/a.pdb", xyz, range(n))
write(tmp + "/b.pdb", xyz_b, order)
np.save(tmp + "/order.npy", order)
PY
    /usr/bin/time -f "%U %S" -o "$T/cpu" "$M" morph "$T/a.pdb" "$T/b.pdb" --match shape --frames 2 \
        -q -o "$T/m.pdb" --report "$T/r.json" || { echo "match: morph failed at $n atoms" >&2; exit 1; }
    /usr/bin/python3 - "$T" "$n" <<'PY'
import json, sys, numpy as np
tmp, n = sys.argv[1], int(sys.argv[2])
r = json.load(open(tmp + "/r.json")); t = r["timing"]
order = np.load(tmp + "/order.npy"); inv = np.empty_like(order); inv[order] = np.arange(len(order))
p = np.array(r["pairs"]); right = float(np.mean(inv[p[:, 0]] == p[:, 1])) if len(p) else 0.0
cpu = sum(float(v) for v in open(tmp + "/cpu").read().split()[-2:])
m = sum(t[k] for k in ("hierarchy", "signatures", "alignment", "matching"))
# The stages are wall seconds, which a loaded machine inflates; their share
# of the report's total, times the process CPU, estimates the matcher's CPU.
share = m / t["total"] if t["total"] > 0 else 1.0
est = cpu * min(share, 1.0)
print("match: %d atoms: shape matcher CPU ~%.2f s = %.1f us/atom (goal <= 50 at 100k)%s; "
      "wall: hierarchy %.2f, alignment %.2f, matching %.2f s (%.0f%% of the run's %.2f s); "
      "process CPU %.2f s = %.1f us/atom; %.2f%% pairs the same atom"
      % (n, est, 1e6 * est / n, "" if est / n <= 50e-6 or n < 100000 else " MISSED",
         t["hierarchy"], t["alignment"], t["matching"], 100 * share, t["total"], cpu,
         1e6 * cpu / n, 100 * right))
PY
done
