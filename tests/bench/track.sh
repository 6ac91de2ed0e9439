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

# Memory against trajectory length: a 10,000-frame DCD made with
# MDAnalysis by repeating adk_dims' 98 frames (heavy atoms, with a PDB
# topology of the same atoms), tracked to frame 1,000, 5,000 and 10,000.
# Peak RSS (/usr/bin/time's maximum resident set) must not grow with the
# frames (goal < 100 MB at 10,000 frames); frames/s of each run.
/usr/bin/python3 - "$TOP" "$DCD" "$T/long.pdb" "$T/long.dcd" 10000 <<'PY' || exit 1
import sys, warnings
warnings.filterwarnings("ignore")
import MDAnalysis as mda
top, dcd, opdb, odcd, n = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
u = mda.Universe(top, dcd)
heavy = u.select_atoms("not name H*")
heavy.write(opdb)
with mda.Writer(odcd, heavy.n_atoms) as w:
    k = 0
    while k < n:
        for ts in u.trajectory:
            if k == n:
                break
            w.write(heavy)
            k += 1
PY
for stop in 1000 5000 10000; do
    s=$(date +%s.%N)
    /usr/bin/time -f "%M" -o "$T/rss" "$M" track "$T/long.dcd" --top "$T/long.pdb" --stop $stop \
        -q --json -o "$T/long.json" || exit 1
    e=$(date +%s.%N)
    echo "$stop $s $e $(tail -n 1 "$T/rss")" | awk '{t=$3-$2; printf "track: %5d frames (adk_dims repeated): peak RSS %.1f MB, %.1f frames/s (goal: RSS < 100 MB, flat)\n", $1, $4/1024, $1/t}'
done
