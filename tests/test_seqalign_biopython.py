"""tests/test_seqalign_biopython.py — core/seqalign against Biopython.

Drives $MM_BUILD/tools/seqalign_run and compares with
Bio.Align.PairwiseAligner (global mode): every BLOSUM62 entry, then optimal
scores of unrelated and of related (mutated, gapped, truncated) protein
pairs and of nucleotide pairs, with free and with charged end gaps.  The
alignment we return is rescored here with Biopython's matrix and must reach
the optimum too.  Needs python3-biopython.
"""
import os
import subprocess
import sys

import numpy as np
from Bio.Align import PairwiseAligner, substitution_matrices
from oracle import check, report, rescore  # noqa: E402

TOOL = os.path.join(os.environ.get("MM_BUILD", "build"), "tools", "seqalign_run")
AA = "ARNDCQEGHILKMFPSTWYV"



def nucleic_matrix():
    m = substitution_matrices.Array(alphabet="ACGTN", dims=2)
    for x in "ACGTN":
        for y in "ACGTN":
            m[x, y] = -1 if x == y == "N" else -2 if "N" in (x, y) else 5 if x == y else -4
    return m


def aligner(matrix, go, ge, end_gaps):
    al = PairwiseAligner()
    al.mode = "global"
    al.substitution_matrix = matrix
    al.open_gap_score = -go
    al.extend_gap_score = -ge
    if not end_gaps:
        al.end_gap_score = 0.0
    return al


def run(commands):
    out = subprocess.run([TOOL], input="\n".join(commands) + "\n", capture_output=True,
                         text=True, check=True).stdout.split("\n")
    return out


def mutate(rng, s):
    out = []
    i = 0
    while i < len(s):
        r = rng.random()
        if r < 0.15:
            out.append(AA[rng.integers(20)])
        elif r < 0.18:
            i += int(rng.integers(1, 6))
            continue
        elif r < 0.21:
            out.extend(AA[k] for k in rng.integers(0, 20, size=int(rng.integers(1, 6))))
            out.append(s[i])
        else:
            out.append(s[i])
        i += 1
    t = "".join(out)
    lo, hi = int(rng.integers(0, 8)), len(t) - int(rng.integers(0, 8))
    return t[lo:hi] if hi > lo else t


def main():
    blosum = substitution_matrices.load("BLOSUM62")
    letters = blosum.alphabet
    out = run(["pair 0 %s %s" % (x, y) for x in letters for y in letters])
    k = 0
    bad = 0
    for x in letters:
        for y in letters:
            bad += int(out[k]) != int(blosum[x, y])
            k += 1
    check(bad == 0, "%d BLOSUM62 entries differ" % bad)

    rng = np.random.default_rng(4)
    cases = []
    for t in range(60):
        a = "".join(AA[k] for k in rng.integers(0, 20, size=int(rng.integers(1, 80))))
        b = "".join(AA[k] for k in rng.integers(0, 20, size=int(rng.integers(1, 80))))
        cases.append((0, a, b))
    for t in range(60):
        a = "".join(AA[k] for k in rng.integers(0, 20, size=int(rng.integers(30, 300))))
        if t % 6 == 0:
            a = a[:10] + "X" + a[10:]
        cases.append((0, a, mutate(rng, a)))
    for t in range(40):
        a = "".join("ACGT"[k] for k in rng.integers(0, 4, size=int(rng.integers(1, 120))))
        b = "".join("ACGTN"[k] for k in rng.integers(0, 5, size=int(rng.integers(1, 120))))
        cases.append((1, a, b))
    params = [(10.0, 0.5, 0), (10.0, 0.5, 1), (12.0, 1.0, 0), (3.0, 3.0, 1)]
    nuc = nucleic_matrix()
    for n, (kind, a, b) in enumerate(cases):
        go, ge, eg = params[n % len(params)]
        matrix = nuc if kind else blosum
        ref = aligner(matrix, go, ge, eg).score(a, b)
        head, amap = run(["align %d %r %r %d %s %s" % (kind, go, ge, eg, a, b)])[:2]
        f = head.split()
        score = float(f[1])
        amap = [int(x) for x in amap.split()[1:]]
        what = "case %d (kind %d, %g/%g, end gaps %d, %d x %d)" % (n, kind, go, ge, eg,
                                                                   len(a), len(b))
        check(abs(score - ref) < 1e-9, what + ": score %g, Biopython %g" % (score, ref))
        mine = rescore(a, b, [(i, j) for i, j in enumerate(amap) if j >= 0], matrix, go, ge, eg)
        check(abs(mine - ref) < 1e-9, what + ": returned alignment scores %g" % mine)
        ident = sum(1 for i, j in enumerate(amap) if j >= 0 and a[i] == b[j])
        check(int(f[5]) == ident, what + ": identical count")
    return report()


if __name__ == "__main__":
    sys.exit(main())
