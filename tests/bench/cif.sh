#!/bin/sh
# Benchmark: reading a large mmCIF, molmorph's reader (formats/cif.cpp over
# gemmi's CIF parser) against gemmi.read_structure (both in-process, best of
# 3 runs of N reads), plus the whole `molmorph info` process.  The input is
# built here by gemmi: 1UYD tiled into 100 chains (ids C0..C99, each shifted
# by 60 Å) and 2 models, about 390,000 atom rows.  Prints the ratio (goal:
# molmorph >= gemmi), wall and CPU seconds per read side by side.
M=${1:-bin/molmorph}; B=${2:-build}
N=${CIF_BENCH_READS:-1}
DATA=${MM_SHARED_DATA:-../shared/data}
SRC=$DATA/pdb/1UYD.cif
[ -f "$SRC" ] || SRC=tests/data/pdb/1UYD.cif.gz
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
F=$TMP/tiled.cif
/usr/bin/python3 - "$SRC" "$F" <<'PY'
import sys, gemmi
st = gemmi.read_structure(sys.argv[1])
st.remove_alternative_conformations()
chain = st[0][0]
out = gemmi.Structure()
out.cell = st.cell
for k in range(2):
    m = gemmi.Model(str(k + 1))
    for c in range(100):
        ch = chain.clone()
        ch.name = "C%d" % c
        for r in ch:
            for a in r:
                a.pos = gemmi.Position(a.pos.x + 60 * (c % 10), a.pos.y + 60 * (c // 10), a.pos.z + k)
        m.add_chain(ch)
    out.add_model(m)
out.setup_entities()
out.make_mmcif_document().write_file(sys.argv[2])
PY
ours=$(for i in 1 2 3; do "$B/tools/readbench" "$F" "$N"; done | sort -n | head -n 1)
theirs=$(/usr/bin/python3 - "$F" "$N" <<'PY'
import sys, time, gemmi
best = 1e9
for _ in range(3):
    t = time.perf_counter()
    for _ in range(int(sys.argv[2])):
        st = gemmi.read_structure(sys.argv[1])
    best = min(best, (time.perf_counter() - t) / int(sys.argv[2]))
print("%.6f %d" % (best, sum(m.count_atom_sites() for m in st)))
PY
)
# CPU seconds (user + system) of one read each, which a loaded machine
# disturbs less than wall time: readbench as a process, gemmi in-process.
cpu_ours=$(for i in 1 2 3; do /usr/bin/time -f "%U %S" "$B/tools/readbench" "$F" 1 2>&1 >/dev/null | awk '{print $1 + $2}'; done | sort -n | head -n 1)
cpu_theirs=$(/usr/bin/python3 - "$F" <<'PY'
import sys, time, gemmi
best = 1e9
for _ in range(3):
    t = time.process_time()
    st = gemmi.read_structure(sys.argv[1])
    best = min(best, time.process_time() - t)
    del st
print("%.3f" % best)
PY
)
t0=$(date +%s.%N); "$M" info "$F" >/dev/null; t1=$(date +%s.%N)
atoms_ours=$(echo $ours | cut -d' ' -f2); atoms_theirs=$(echo $theirs | cut -d' ' -f2)
wall_ours=$(echo $ours | cut -d' ' -f1); wall_theirs=$(echo $theirs | cut -d' ' -f1)
echo "cif: tiled 1UYD ($(du -k "$F" | cut -f1) KiB, $atoms_ours atoms read by molmorph, $atoms_theirs by gemmi)"
echo "cif:        molmorph    gemmi   ratio gemmi/molmorph (>= 1: molmorph is faster)"
echo "$wall_ours $wall_theirs" | awk '{printf "cif: wall  %8.3f %8.3f   %.2f\n", $1, $2, $2/$1}'
echo "$cpu_ours $cpu_theirs" | awk '{printf "cif: CPU   %8.3f %8.3f   %.2f   (the honest measure on a loaded machine)\n", $1, $2, $2/$1}'
echo "cif: whole 'molmorph info' process: $(echo "$t0 $t1" | awk '{printf "%.3f", $2-$1}') s wall"
