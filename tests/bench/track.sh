#!/bin/sh
# Benchmark: `molmorph track` on adk_dims.dcd (98 frames, 1656 heavy atoms,
# probe 1.4), whole process, against GUDHI's Betti numbers of one frame;
# prints frames per second (goal >= 100 on this 2-core machine) and the
# per-frame ratio.
M=${1:-bin/molmorph}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA); the benchmarks do not run on tests/data" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
DCD="$DATA/adk/adk_dims.dcd"; TOP="$DATA/adk/adk_closed.pdb"
s=$(date +%s.%N)
"$M" track "$DCD" --top "$TOP" --probe 1.4 -q --json -o "$T/t.json"
e=$(date +%s.%N)
n=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["frames_count"])' "$T/t.json")
"$M" spheres "$DCD" --top "$TOP" --frame 1 --probe 1.4 -q -o "$T/f1.xyzr"
gs=$(date +%s.%N); /usr/bin/python3 tests/bench/gudhi_betti.py "$T/f1.xyzr" >/dev/null; ge=$(date +%s.%N)
echo "$s $e $n $gs $ge" | awk '{t=$2-$1; g=$5-$4; printf "track: adk_dims.dcd: %d frames in %.2fs = %.1f frames/s (goal >= 100); GUDHI one frame %.2fs; per-frame ratio %.0fx\n", $3, t, $3/t, g, g/(t/$3)}'
