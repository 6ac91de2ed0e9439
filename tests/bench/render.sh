#!/bin/sh
# Benchmark: `molmorph render` of a 50-frame AdK closed -> open morph (1656
# heavy atoms) into a 640x480 animated GIF, the whole process (its private
# Xvfb included when DISPLAY is unset), best of 3; prints frames per second
# (goal >= 10 on this 2-core machine).  Reference: PyMOL ray-tracing the same
# spheres at the same size for 5 frames, per-frame ratio.  The same morph
# drawn as a cartoon (--style cartoon: ribbon rebuilt every frame) is timed
# the same way and printed beside the spheres, and so is the cartoon with
# every void and tunnel as a surface (--cavities: analysis and meshes rebuilt
# every frame), with its ratio to today's sphere render.
M=${1:-bin/molmorph}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA); the benchmarks do not run on tests/data" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$M" morph "$DATA/adk/adk_closed.pdb" "$DATA/adk/adk_open.pdb" --frames 50 -o "$T/m.pdb" -q ||
    exit 1
# best of 3 wall times of `molmorph render m.pdb -o m.gif --size 640x480 ARGS`
best_of3() {
    b=""
    for run in 1 2 3; do
        s=$(date +%s.%N)
        "$M" render "$T/m.pdb" -o "$T/m.gif" --size 640x480 -q "$@" || exit 1
        e=$(date +%s.%N)
        b=$(echo "$s $e $b" | awk '{t=$2-$1; if ($3 == "" || t < $3) print t; else print $3}')
    done
    echo "$b"
}
cbest=$(best_of3 --style cartoon --color rainbow)
kbest=$(best_of3 --cavities)
best=$(best_of3)
n=$(iinfo "$T/m.gif" | sed -n 's/.*(\([0-9]*\) subimages).*/\1/p')
[ -n "$n" ] || n=1
ref="n/a"
if command -v pymol >/dev/null 2>&1; then
    cat >"$T/ref.py" <<EOF
from pymol import cmd, util
cmd.load("$T/m.pdb", "m")
cmd.hide("everything")
cmd.show("spheres")
util.cbag("m")
cmd.orient("m")
for k in range(1, 6):
    cmd.frame(k)
    cmd.png("$T/ref%d.png" % k, width=640, height=480, ray=1)
EOF
    rs=$(date +%s.%N)
    PATH=/usr/bin:/bin pymol -cq "$T/ref.py" >/dev/null 2>&1 && ref=$(echo "$rs $(date +%s.%N)" | awk '{print ($2-$1)/5}')
fi
echo "$cbest $best $n" | awk '{printf "render: AdK morph, %d frames 640x480 GIF: cartoon %.1f frames/s, spheres %.1f frames/s\n", $3, $3/$1, $3/$2}'
echo "$kbest $best $n" | awk '{printf "render: AdK morph, %d frames 640x480 GIF: cartoon + cavity surfaces %.1f frames/s, spheres %.1f frames/s (ratio %.2f; goal >= 10)\n", $3, $3/$1, $3/$2, $2/$1}'
echo "$best $n $ref" | awk '{fps=$2/$1; r=($3=="n/a") ? "PyMOL n/a" : sprintf("PyMOL ray %.3fs/frame, per-frame ratio %.1fx", $3, $3/($1/$2)); printf "render: AdK morph, %d frames 640x480 GIF in %.2fs = %.1f frames/s (goal >= 10); %s\n", $2, $1, fps, r}'
