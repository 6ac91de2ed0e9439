#!/bin/sh
# Benchmark: reading a long XTC (2,000 frames of AdK's 3,341 atoms, written
# by MDAnalysis from the DCD excerpt with thermal noise), molmorph's reader
# (tests/tools/trajdump -q: open, index, decode every frame to Å) against
# MDAnalysis' XTCReader alone (open and index, no topology, then every
# frame's positions), best of 3 runs each, plus seeking to the last frame
# alone.  Prints wall-clock and CPU times and both ratios (goal: >= 2); on
# a machine shared with other jobs the CPU ratio is the stable one.
M=${1:-bin/molmorph}; B=${2:-build}
FRAMES=${MM_XTC_FRAMES:-2000}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
/usr/bin/python3 - "$T/long.xtc" "$FRAMES" <<'PY' 2>/dev/null
import sys, warnings
warnings.filterwarnings("ignore")
import numpy as np, MDAnalysis as mda
u = mda.Universe("tests/data/adk/adk_closed.pdb", "tests/data/adk/adk_dims_excerpt.dcd")
base = [u.atoms.positions.copy() for _ in u.trajectory]
rng = np.random.default_rng(1)
with mda.Writer(sys.argv[1], u.atoms.n_atoms) as w:
    for k in range(int(sys.argv[2])):
        u.atoms.positions = base[k % len(base)] + rng.normal(0, 0.3, base[0].shape)
        u.dimensions = [80, 80, 80, 90, 90, 90]
        w.write(u.atoms)
PY
runs=$(for i in 1 2 3; do "$B/tools/trajdump" "$T/long.xtc" -q; done)
wall=$(echo "$runs" | cut -d' ' -f1 | sort -n | head -n 1)
cpu=$(echo "$runs" | cut -d' ' -f2 | sort -n | head -n 1)
seek=$(for i in 1 2 3; do "$B/tools/trajdump" "$T/long.xtc" -f $((FRAMES - 1)) >/dev/null; done; \
       s=$(date +%s.%N); "$B/tools/trajdump" "$T/long.xtc" -f $((FRAMES - 1)) >/dev/null; e=$(date +%s.%N); \
       echo "$s $e" | awk '{printf "%.4f", $2-$1}')
theirs=$(/usr/bin/python3 - "$T/long.xtc" <<'PY' 2>/dev/null
import sys, time, warnings
warnings.filterwarnings("ignore")
from MDAnalysis.coordinates.XTC import XTCReader
best = cpu = 1e9
for _ in range(3):
    t, c = time.perf_counter(), time.process_time()
    r = XTCReader(sys.argv[1], refresh_offsets=True)
    s = 0.0
    for ts in r:
        s += float(ts.positions[0, 0])
    best = min(best, time.perf_counter() - t)
    cpu = min(cpu, time.process_time() - c)
print("%.6f %.6f %d" % (best, cpu, len(r)))
PY
)
size=$(du -m "$T/long.xtc" | cut -f1)
set -- $theirs
echo "xtc: long.xtc ($FRAMES frames x 3341 atoms, $size MB, $3 frames read by MDAnalysis)"
echo "xtc: wall clock: molmorph $wall s, MDAnalysis $1 s, ratio $(echo "$1 $wall" | awk '{printf "%.2f", $1/$2}')"
echo "xtc: CPU time:   molmorph $cpu s, MDAnalysis $2 s, ratio $(echo "$2 $cpu" | awk '{printf "%.2f", $1/$2}') (goal >= 2)"
echo "xtc: open + index + decode only the last frame (whole process): $seek s"
