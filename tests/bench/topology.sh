#!/bin/sh
# Benchmark: `molmorph voids` against GUDHI's exact weighted alpha complex on
# the same spheres (1ATP and 2P0R, probe 1.4), whole processes, best of 3,
# with the ratio (goal: molmorph >= 20x faster); what molmorph adds on top of
# CGAL's bare regular triangulation (goal <= 30%): the CPU time of the
# whole engine (adapter, Betti numbers, void measures) against that of the
# bare triangulation of the same spheres, each the first and only work of a
# fresh process (best of 7), so both pay the same first-touch costs; and
# the peak memory per atom on the largest structure (goal <= 1 KiB): the
# whole process, the process baseline (binary and shared libraries,
# `molmorph --version`), and the growth per atom between the smallest and
# the largest structure, for molmorph and for the bare triangulation.
M=${1:-bin/molmorph}; B=${2:-build}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA); the benchmarks do not run on tests/data" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
best() { for i in 1 2 3; do s=$(date +%s.%N); "$@" >/dev/null 2>&1; e=$(date +%s.%N); echo "$s $e" | awk '{print $2-$1}'; done | sort -n | head -n 1; }
stage() { for i in 1 2 3 4 5 6 7; do "$B/tools/topo_time" "$1" once "$2"; done | sort -n | head -n 1; }
for id in 1ATP 2P0R; do
    "$M" spheres "$DATA/pdb/$id.pdb" --probe 1.4 -q -o "$T/$id.xyzr"
    ours=$(best "$M" voids "$T/$id.xyzr" --json -o "$T/out.json")
    theirs=$(best /usr/bin/python3 tests/bench/gudhi_betti.py "$T/$id.xyzr")
    bo=$("$M" voids "$T/$id.xyzr" --json | /usr/bin/python3 -c 'import json,sys; print(*json.load(sys.stdin)["betti"])')
    bg=$(/usr/bin/python3 tests/bench/gudhi_betti.py "$T/$id.xyzr")
    echo "topology: $id ($(wc -l < "$T/$id.xyzr") spheres, probe 1.4): molmorph ${ours}s, GUDHI ${theirs}s, ratio $(echo "$theirs $ours" | awk '{printf "%.1f", $1/$2}')x (goal >= 20x); betti ours [$bo] GUDHI [$bg]"
    tri=$(stage "$T/$id.xyzr" triangulation); eng=$(stage "$T/$id.xyzr" engine)
    echo "topology: $id engine (CPU, fresh process, best of 7): bare CGAL triangulation ${tri}s, whole engine ${eng}s; on top of the bare triangulation: $(echo "$tri $eng" | awk '{printf "%.0f", 100*($2-$1)/$1}')% (goal <= 30%)"
    "$B/tools/topo_time" "$T/$id.xyzr" | awk -v id=$id '{printf "topology: %s stages (CPU, in one process, best of 5, warm memory: for the split, not the ratio): triangulation %.4fs, adapter %.4fs (lean mode, includes it; full mode %.4fs), betti %.4fs, voids %.4fs\n", id, $2, $4, $10, $6, $8}'
done
small="$DATA/pdb/1ATP.pdb"; big=$(ls -S "$DATA"/pdb/*.pdb | head -n 1)
ns=$("$M" spheres "$small" --probe 1.4 -q -o "$T/small.xyzr" && wc -l < "$T/small.xyzr")
n=$("$M" spheres "$big" --probe 1.4 -q -o "$T/big.xyzr" && wc -l < "$T/big.xyzr")
peak() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -n 1; }
rss=$(peak "$M" voids "$big" --probe 1.4 -q -o /dev/null)
rss_s=$(peak "$M" voids "$small" --probe 1.4 -q -o /dev/null)
base=$(peak "$M" --version)
tri=$(peak "$B/tools/topo_time" "$T/big.xyzr" once triangulation)
gud=$(peak /usr/bin/python3 tests/bench/gudhi_betti.py "$T/big.xyzr")
tri_s=$(peak "$B/tools/topo_time" "$T/small.xyzr" once triangulation)
echo "topology: peak RSS $(basename "$big") ($n spheres): ${rss} KiB = $(echo "$rss $n" | awk '{printf "%.2f", $1/$2}') KiB per atom (goal <= 1); baseline ${base} KiB (binary and shared libraries), data $(echo "$rss $base $n" | awk '{printf "%d KiB = %.2f KiB per atom", $1-$2, ($1-$2)/$3}'); GUDHI on the same spheres ${gud} KiB"
echo "topology: growth per atom from $(basename "$small") ($ns) to $(basename "$big") ($n): molmorph voids $(echo "$rss_s $rss $ns $n" | awk '{printf "%.2f", ($2-$1)/($4-$3)}') KiB, CGAL's bare triangulation alone $(echo "$tri_s $tri $ns $n" | awk '{printf "%.2f", ($2-$1)/($4-$3)}') KiB"
