#!/bin/sh
# Benchmark: the whole `molmorph morph` process on AdK closed -> open (1656
# heavy atoms each), 50 frames written as PDB, once with --match auto (which
# picks names) and once with --match shape (the hierarchical matcher, names
# never looked at); best of 3 runs by total.  Prints the per-stage times of
# the report's "timing" and the wall-clock time of the process.  Goals:
# names <= 1 s, shape <= 3 s (of which the matching stages -- hierarchy,
# signatures, alignment, matching -- <= 2 s).  Frames include the
# restoration (bonds, angles, planarity, chirality, steric relief) and the
# quality of every frame and of the linear baseline; "restore" and
# "quality" are their seconds summed over frames (frames run in parallel,
# so the sum may exceed "frames").  Then the peak memory of streamed
# morphs (below).
M=${1:-bin/molmorph}; B=${2:-build}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA); the benchmarks do not run on tests/data" >&2; exit 1; }
A="$DATA/adk/adk_closed.pdb"; O="$DATA/adk/adk_open.pdb"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# One run: prints "total wall hierarchy signatures alignment matching frames writing restore
# quality cpu" (cpu: the process's user + system seconds, which a loaded machine does not inflate
# as it does wall-clock time).
one() {
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$tmp/cpu" \
        "$M" morph "$A" "$O" --frames 50 --match "$1" -q -o "$tmp/m.pdb" --report "$tmp/r.json" ||
        return 1
    t1=$(date +%s.%N)
    /usr/bin/python3 - "$tmp/r.json" "$t0" "$t1" "$tmp/cpu" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))["timing"]
wall = float(sys.argv[3]) - float(sys.argv[2])
cpu = sum(float(v) for v in open(sys.argv[4]).read().split()[-2:])
print("%.3f %.3f" % (t["total"], wall),
      " ".join("%.3f" % t[k] for k in
               ("hierarchy", "signatures", "alignment", "matching", "frames", "writing",
                "restore", "quality")), "%.3f" % cpu)
PY
}

bench() {
    best=$(for i in 1 2 3; do one "$1" || exit 1; done | sort -n | head -n 1)
    [ -n "$best" ] || { echo "morph: $1 run failed" >&2; return 1; }
    echo "$best" | awk -v mode="$1" -v goal="$2" '{
        printf "morph: adk %-5s hierarchy %s signatures %s alignment %s matching %s frames %s (restore %s quality %s) writing %s total %s s (process %s s, CPU %s s; goal <= %s s)%s\n",
               mode, $3, $4, $5, $6, $7, $9, $10, $8, $1, $2, $11, goal, ($2 <= goal ? "" : " MISSED")
        m = $3 + $4 + $5 + $6
        if (mode == "shape")
            printf "morph: adk shape matching stages %.3f s (goal <= 2 s)%s\n", m, (m <= 2 ? "" : " MISSED")
    }'
}

bench auto 1 && bench shape 3

# Peak memory (/usr/bin/time %M) of streamed morphs, written as DCD: AdK
# closed -> open at 10,000 frames (goal < 50 MB, issue #14), and a morph
# through three inputs (closed -> open -> closed) at 1,000 and 5,000 frames,
# which should not differ by much more than noise: frames stream to the
# writer segment by segment (core/morph_chain.h).  MORPH_BENCH_RSS=0 skips
# this part (it computes 16,000 frames: minutes on a loaded machine).
rss() {
    /usr/bin/time -f "%M" -o "$tmp/rss" "$M" morph "$@" -q -o "$tmp/r.dcd" || return 1
    tail -n 1 "$tmp/rss"
}
if [ "${MORPH_BENCH_RSS:-1}" != 0 ]; then
    two=$(rss "$A" "$O" --frames 10000) || { echo "morph: 10000-frame run failed" >&2; exit 1; }
    w1=$(rss "$A" "$O" "$A" --frames 1000) || { echo "morph: waypoint run failed" >&2; exit 1; }
    w5=$(rss "$A" "$O" "$A" --frames 5000) || { echo "morph: waypoint run failed" >&2; exit 1; }
    echo "$two" | awk '{printf "morph: peak RSS adk closed -> open, 10000 frames: %.1f MB (goal < 50 MB)%s\n", $1 / 1024, ($1 < 50 * 1024 ? "" : " MISSED")}'
    echo "$w1 $w5" | awk '{printf "morph: peak RSS waypoints closed -> open -> closed: %.1f MB at 1000 frames, %.1f MB at 5000 (%+.1f MB: flat when near 0; kept frames would add %.0f MB)\n", $1 / 1024, $2 / 1024, ($2 - $1) / 1024, 4000 * 1656 * 24 / 1048576}'
fi
