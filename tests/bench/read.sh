#!/bin/sh
# Benchmark: reading the largest PDB in ../shared/data, molmorph's reader
# against gemmi's (both in-process, best of 3 runs of 20 reads each), plus the
# whole `molmorph info` process.  Prints the ratio (goal: molmorph >= gemmi).
M=${1:-bin/molmorph}; B=${2:-build}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA); the benchmarks do not run on tests/data" >&2; exit 1; }
F=$(ls -S "$DATA"/pdb/*.pdb | head -n 1)
ours=$(for i in 1 2 3; do "$B/tools/readbench" "$F" 20; done | sort -n | head -n 1)
theirs=$(/usr/bin/python3 - "$F" <<'PY'
import sys, time, gemmi
best = 1e9
for _ in range(3):
    t = time.perf_counter()
    for _ in range(20):
        st = gemmi.read_structure(sys.argv[1])
    best = min(best, (time.perf_counter() - t) / 20)
print("%.6f %d" % (best, st[0].count_atom_sites()))
PY
)
t0=$(date +%s.%N); "$M" info "$F" >/dev/null; t1=$(date +%s.%N)
echo "read: $(basename "$F"): molmorph $(echo $ours | cut -d' ' -f1) s ($(echo $ours | cut -d' ' -f2) atoms), gemmi $(echo $theirs | cut -d' ' -f1) s ($(echo $theirs | cut -d' ' -f2) atoms)"
echo "read: speed ratio gemmi/molmorph = $(echo "$theirs $ours" | awk '{printf "%.2f", $1/$3}') (>= 1 means molmorph is faster)"
echo "read: whole 'molmorph info' process: $(echo "$t0 $t1" | awk '{printf "%.3f", $2-$1}') s"
