#!/bin/sh
# Benchmark: the regular triangulation of one big structure on 2 cores
# against 1 core and against CGAL's bare serial triangulation.  N spheres
# (default 1,000,000) are built by tiling a protein (1UYD, probe 1.4) on a
# grid of translated copies 44 Å apart (its extent is about 43-45 Å, so the
# copies touch), as the cif benchmark tiles 1UYD.  Printed: the wall time
# of `molmorph voids` with OMP_NUM_THREADS=1 (the serial path) and =2 (the
# parallel path, CGAL's Parallel_tag insertion, switched on here by
# MM_ALPHA_PARALLEL_MIN, default 100000), and of a process running
# only CGAL's bare serial triangulation of the same spheres
# (tests/tools/topo_time FILE once triangulation, the anchor of
# tests/bench/topology.sh, whose own CPU seconds are printed too), each the
# best of MM_BENCH_REPS (default 3) fresh processes, with the ratios; and whether the two voids
# reports are byte-identical (they must be).
#   tests/bench/parallel.sh [MOLMORPH [BUILD [N]]]
M=${1:-bin/molmorph}; B=${2:-build}; N=${3:-1000000}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA)" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$M" spheres "$DATA/pdb/1UYD.pdb" --probe 1.4 -q -o "$T/one.xyzr" || exit 1
awk -v n="$N" '{ x[NR] = $1; y[NR] = $2; z[NR] = $3; r[NR] = $4 }
END {
    side = 1; while (side * side * side * NR < n) side++
    for (i = 0; i < side && made < n; i++)
        for (j = 0; j < side && made < n; j++)
            for (k = 0; k < side && made < n; k++)
                for (a = 1; a <= NR && made < n; a++) {
                    printf "%.3f %.3f %.3f %.3f\n", x[a] + 44 * i, y[a] + 44 * j, z[a] + 44 * k, r[a]
                    made++
                }
}' "$T/one.xyzr" > "$T/big.xyzr"
n=$(wc -l < "$T/big.xyzr")
# each run: "wall cpu" seconds of the whole process (cpu = user + system)
run() { /usr/bin/time -f '%e %U %S' -o "$T/time" "$@" >/dev/null 2>&1; awk '{printf "%.2f %.2f\n", $1, $2 + $3}' "$T/time"; }
REPS=${MM_BENCH_REPS:-3}
best() { for i in $(seq "$REPS"); do run "$@"; done | sort -n | head -n 1; }
one=$(best env OMP_NUM_THREADS=1 "$M" voids "$T/big.xyzr" --json -o "$T/one.json")
two=$(best env OMP_NUM_THREADS=2 MM_ALPHA_PARALLEL_MIN=${MM_ALPHA_PARALLEL_MIN:-100000} "$M" voids "$T/big.xyzr" --json -o "$T/two.json")
cgal=$(best "$B/tools/topo_time" "$T/big.xyzr" once triangulation)
cgal_cpu=$(for i in $(seq "$REPS"); do "$B/tools/topo_time" "$T/big.xyzr" once triangulation; done | sort -n | head -n 1)
same=$(cmp -s "$T/one.json" "$T/two.json" && echo "byte-identical" || echo "DIFFERENT")
w() { echo "$1" | cut -d' ' -f1; }
c() { echo "$1" | cut -d' ' -f2; }
echo "parallel: $n spheres (1UYD tiled), whole processes, best of $REPS by wall: voids 1 core $(w "$one")s wall ($(c "$one")s CPU), voids 2 cores $(w "$two")s wall ($(c "$two")s CPU), CGAL's bare serial triangulation $(w "$cgal")s wall ($(c "$cgal")s CPU, of which the insertion ${cgal_cpu}s; the rest is reading the xyzr text)"
echo "parallel: wall ratios: 1 core / 2 cores $(echo "$(w "$one") $(w "$two")" | awk '{printf "%.2f", $1/$2}')x; 2 cores / bare CGAL $(echo "$(w "$two") $(w "$cgal")" | awk '{printf "%.2f", $1/$2}') (goal < 1); 1 core / bare CGAL $(echo "$(w "$one") $(w "$cgal")" | awk '{printf "%.2f", $1/$2}'); reports at 1 and 2 threads: $same"
echo "parallel: load average while measuring: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores (wall ratios mean little when it is above the core count)"
