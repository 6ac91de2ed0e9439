#!/bin/sh
# Benchmark: n atoms at one centre (n = 1e3, 1e4, 1e5), `hierarchy` and a
# shape `morph` of the file onto itself against `voids` on the same file:
# wall time and peak memory of each, and the ratio hierarchy/voids, which
# must stay roughly flat as n grows (it grew with n when the hierarchy made
# n levels: 80 s and 5.1 GB at n = 1e4).  Not part of `make test`.
M=${1:-bin/molmorph}
SIZES=${SIZES:-"1000 10000 100000"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {   # prints "seconds peak_KB" of one command
    /usr/bin/time -f "%e %M" -o "$tmp/t" "$@" >/dev/null 2>&1
    cat "$tmp/t"
}
for n in $SIZES; do
    f="$tmp/co$n.xyz"
    /usr/bin/python3 -c "import sys; n = int(sys.argv[1]); sys.stdout.write('%d\n\n' % n + 'C 1.0 2.0 3.0\n' * n)" "$n" > "$f"
    v=$(run "$M" voids "$f")
    h=$(run "$M" hierarchy "$f")
    m=$(run "$M" morph "$f" "$f" --match shape --frames 2 -o "$tmp/m.xyz")
    echo "$n $v $h $m" | awk '{
        printf "coincident n=%-7d voids %6.2f s %7d KB | hierarchy %6.2f s %7d KB | morph %6.2f s %7d KB | hierarchy/voids %.1f\n",
               $1, $2, $3, $4, $5, $6, $7, ($2 > 0.01 ? $4 / $2 : $4 / 0.01) }'
done
