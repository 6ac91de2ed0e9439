#!/bin/sh
# Benchmark: `mpirun -np N molmorph track` (issue 14, item 3) on 392
# frames (adk_dims.dcd's 98 four times over, heavy atoms, probe 1.4, made
# with MDAnalysis), 1, 2 and 3 ranks against the serial binary: frames/s,
# the ratio against 1 rank, whether the JSON is the serial bytes, and what
# crossed the network (MM_MPI_STATS).  Each rank runs MM_BENCH_THREADS
# threads (default 1, so that the ranks, not OpenMP, share the cores).
# Usage: tests/bench/mpi.sh [SERIAL_BIN [MPI_BIN]] (MPI_BIN from make MPI=1).
M=${1:-bin/molmorph}
P=${2:-$(dirname "$M")/molmorph-mpi}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA)" >&2; exit 1; }
[ -x "$P" ] || { echo "$(basename "$0"): no $P: build it with make MPI=1" >&2; exit 1; }
command -v mpirun >/dev/null || { echo "$(basename "$0"): mpirun missing (Debian openmpi-bin)" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
DCD="$DATA/adk/adk_dims.dcd"; TOP="$DATA/adk/adk_closed.pdb"
N=${MM_BENCH_FRAMES:-392}
/usr/bin/python3 - "$TOP" "$DCD" "$T/t.pdb" "$T/t.dcd" "$N" <<'PY' || exit 1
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
export OMP_NUM_THREADS=${MM_BENCH_THREADS:-1}
now() { date +%s.%N; }
s=$(now); "$M" track "$T/t.dcd" --top "$T/t.pdb" -q --json -o "$T/serial.json"; e=$(now)
serial=$(echo "$s $e" | awk '{print $2-$1}')
echo "$N $serial" | awk '{printf "mpi: serial binary: %d frames in %.2fs = %.1f frames/s (OMP_NUM_THREADS='"$OMP_NUM_THREADS"')\n", $1, $2, $1/$2}'
one=
for k in 1 2 3; do
    s=$(now)
    MM_MPI_STATS=1 mpirun --allow-run-as-root --oversubscribe -np $k "$P" track "$T/t.dcd" \
        --top "$T/t.pdb" -q --json -o "$T/np$k.json" 2>"$T/np$k.err"
    e=$(now)
    t=$(echo "$s $e" | awk '{print $2-$1}')
    [ -n "$one" ] || one=$t
    same=$(cmp -s "$T/serial.json" "$T/np$k.json" && echo "identical JSON" || echo "JSON DIFFERS")
    net=$(sed -n 's/.*mpi: [0-9]* ranks; //p' "$T/np$k.err")
    echo "$k $N $t $one" | awk -v same="$same" -v net="$net" '{printf "mpi: %d rank(s): %.2fs = %.1f frames/s, %.2fx 1 rank; %s; %s\n", $1, $3, $2/$3, $4/$3, same, net}'
done
