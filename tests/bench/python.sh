#!/bin/sh
# Benchmark: the Python package's overhead over the CLI, on `track` of
# adk_dims.dcd (98 frames x 1656 spheres, probe 1.4, JSON report) and on
# `morph` AdK closed -> open (50 frames, report).  Both sides are whole
# processes timed in CPU seconds (user + system, which a loaded machine
# inflates less than wall-clock time), best of 3: the CLI writing its
# report (and, for morph, its PDB), and /usr/bin/python3 importing
# molmorph and getting the same report as a dict (and the frames as an
# array).  Prints each pair and the ratio python/CLI; goal <= 1.1.  The
# second ratio leaves out the interpreter's start (python3 -c 'import
# molmorph' alone), i.e. the cost of the binding itself.
M=${1:-bin/molmorph}; B=${2:-build}
DATA=${MM_SHARED_DATA:-../shared/data}
[ -d "$DATA" ] || { echo "$(basename "$0"): needs the larger data set $DATA (set MM_SHARED_DATA)" >&2; exit 1; }
[ -f "$B/python/molmorph/__init__.py" ] || { echo "$(basename "$0"): run make python first" >&2; exit 1; }
A="$DATA/adk/adk_closed.pdb"; O="$DATA/adk/adk_open.pdb"; D="$DATA/adk/adk_dims.dcd"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export PYTHONPATH="$B/python"

cpu() {   # cpu CMD... : the process's user + system seconds
    /usr/bin/time -f "%U %S" -o "$tmp/cpu" "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; return 1; }
    awk '{printf "%.3f\n", $1 + $2}' "$tmp/cpu"
}
best() {  # best of 3
    for i in 1 2 3; do cpu "$@" || return 1; done | sort -n | head -n 1
}
base=$(best /usr/bin/python3 -c 'import molmorph')
c_track=$(best "$M" track "$D" --top "$A" --probe 1.4 --json -q -o "$tmp/t.json")
p_track=$(best /usr/bin/python3 -c "import molmorph; molmorph.track('$D', top='$A', probe=1.4).report")
c_morph=$(best "$M" morph "$A" "$O" --frames 50 -q -o "$tmp/m.pdb" --report "$tmp/r.json")
p_morph=$(best /usr/bin/python3 -c "import molmorph; m = molmorph.morph('$A', '$O', frames=50); m.xyz, m.report")
for w in track morph; do
    eval c=\$c_$w p=\$p_$w
    awk -v w="$w" -v c="$c" -v p="$p" -v b="$base" 'BEGIN {
        printf "python %-6s %.3f s CPU, CLI %.3f s: ratio %.2f (goal <= 1.1); without the interpreter'"'"'s start (%.3f s): %.2f\n",
               w, p, c, p / c, b, (p - b) / c }'
done
