#!/bin/sh
# Benchmark: `molmorph cavities` (voids + persistence + pockets + tunnels,
# MS volumes) against `molmorph voids`, both at probe 1.4, on 1ATP and 2P0R
# (tests/data/pdb or ../shared/data/pdb): the CPU time (user + system) of
# the whole process, best of 5 runs, one thread (OMP_NUM_THREADS=1) — CPU
# time because the machine is shared and wall clock there measures the
# others' load.  Prints the times and the ratio (goal: <= 2).
#   sh tests/bench/cavities.sh [bin/molmorph]
M=${1:-bin/molmorph}
DATA=${MM_SHARED_DATA:-../shared/data}
best() {
    /usr/bin/python3 - "$@" <<'PY'
import os, resource, subprocess, sys
env = dict(os.environ, OMP_NUM_THREADS="1")
ts = []
for _ in range(5):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    ts.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
print("%.4f" % min(ts))
PY
}
for name in 1ATP 2P0R; do
    f=tests/data/pdb/$name.pdb
    [ -f "$f" ] || f=$DATA/pdb/$name.pdb
    [ -f "$f" ] || { echo "$name: not found (skipped)"; continue; }
    tv=$(best "$M" voids "$f" --probe 1.4 --json) || exit 1
    tc=$(best "$M" cavities "$f" --probe 1.4 --json) || exit 1
    echo "$name: voids ${tv} s CPU, cavities ${tc} s CPU, ratio $(echo "$tc $tv" | awk '{printf "%.2f", $1 / $2}') (goal <= 2)"
done
