#!/bin/sh
# Benchmark: `molmorph cavities` (voids + persistence + pockets + tunnels,
# MS volumes, all on one triangulation) against `molmorph voids`, both at
# probe 1.4, on 1ATP and 2P0R (tests/data/pdb or ../shared/data/pdb): the
# CPU time (user + system) of the whole process, best of 5 runs (MM_BENCH_RUNS),
# one thread (OMP_NUM_THREADS=1) — CPU time because the machine is shared
# and wall clock there measures the others' load.  Prints one table, the
# two times side by side and their ratio (goal: <= 2).  With
# MM_BENCH_IR=1 and valgrind installed it adds the instruction counts
# (callgrind, one run each) and their ratio, which do not depend on the
# machine's load at all.
#   sh tests/bench/cavities.sh [bin/molmorph]
M=${1:-bin/molmorph}
DATA=${MM_SHARED_DATA:-../shared/data}
RUNS=${MM_BENCH_RUNS:-5}
best() {
    /usr/bin/python3 - "$RUNS" "$@" <<'PY'
import os, resource, subprocess, sys
env = dict(os.environ, OMP_NUM_THREADS="1")
ts = []
for _ in range(int(sys.argv[1])):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    ts.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
print("%.4f" % min(ts))
PY
}
# Instructions of one run (callgrind's "Collected" count).
instr() {
    T=$(mktemp -d)
    OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$T/cg" "$@" \
        >/dev/null 2>"$T/log" || { rm -rf "$T"; return 1; }
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$T/log"
    rm -rf "$T"
}
IR=
[ "${MM_BENCH_IR:-0}" = 1 ] && command -v valgrind >/dev/null && IR=1
printf '%-6s %12s %15s %7s' structure "voids s CPU" "cavities s CPU" ratio
[ -n "$IR" ] && printf ' %14s %14s %8s' "voids Ir" "cavities Ir" "Ir ratio"
printf '   (min of %s runs, probe 1.4, one thread; goal: ratio <= 2)\n' "$RUNS"
for name in 1ATP 2P0R; do
    f=tests/data/pdb/$name.pdb
    [ -f "$f" ] || f=$DATA/pdb/$name.pdb
    [ -f "$f" ] || { echo "$name: not found (skipped)"; continue; }
    tv=$(best "$M" voids "$f" --probe 1.4 --json) || exit 1
    tc=$(best "$M" cavities "$f" --probe 1.4 --json) || exit 1
    printf '%-6s %12s %15s %7s' "$name" "$tv" "$tc" "$(echo "$tc $tv" | awk '{printf "%.2f", $1 / $2}')"
    if [ -n "$IR" ]; then
        iv=$(instr "$M" voids "$f" --probe 1.4 --json) || exit 1
        ic=$(instr "$M" cavities "$f" --probe 1.4 --json) || exit 1
        printf ' %14s %14s %8s' "$iv" "$ic" "$(echo "$ic $iv" | awk '{printf "%.2f", $1 / $2}')"
    fi
    printf '\n'
done
