#!/bin/sh
# Builds one libFuzzer binary per reader into build/fuzz/ and, when given a
# number of seconds, runs each that long on a corpus seeded from
# tests/data, ../shared/data (when present) and the adversarial inputs of
# tests/fuzz/corpus/ (text files per format, binary ones written by
# corpus/gen_binary.py when present), small XTC and TRR files written by
# MDAnalysis (seed_traj.py) and GRO/PSF seeds (seed_md.py).
# MM_FUZZ_ONLY="gro psf" limits the formats.  Not part of CI:
#   make fuzz FUZZ_SECONDS=600
set -e
SECONDS_EACH=${1:-0}
DATA=${MM_SHARED_DATA:-../shared/data}
OUT=build/fuzz
mkdir -p "$OUT"
SRC="core/alloc.c core/err.c core/mol.c core/elements.c core/spheres.c core/select.c core/atomsel.c core/kdtree.c formats/lines.c formats/pdb.c formats/xyz.c formats/read.c formats/dcd.c formats/traj.c formats/xtc.c formats/trr.c formats/gro.c formats/psf.c formats/cif_write.c"
# The readers call the mmCIF adapter (C++, over gemmi): every target is
# linked by clang++ with it, all built with the same sanitizers.
FLAGS="-g -O1 -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -fsanitize=address,undefined -fno-sanitize-recover=undefined"
clang++ $FLAGS -std=c++17 -fsanitize=fuzzer-no-link -c formats/cif.cpp -o "$OUT/cif.o"
run() {
    fmt=$1
    target=$2
    mkdir -p "$OUT/obj_$fmt"
    for c in $SRC $target; do
        clang $FLAGS -std=c11 -fsanitize=fuzzer-no-link -DMM_FUZZ_FORMAT="\"$fmt\"" -c "$c" \
            -o "$OUT/obj_$fmt/$(basename "$c" .c).o"
    done
    clang++ $FLAGS -fsanitize=fuzzer "$OUT/obj_$fmt"/*.o "$OUT/cif.o" -lz -lm -o "$OUT/fuzz_$fmt"
    corpus="$OUT/corpus_$fmt"
    mkdir -p "$corpus"
    case $fmt in
        pdb) for d in tests/data "$DATA"; do
                 [ -d "$d" ] && find "$d" -name '*.pdb*' -size -300k -exec cp {} "$corpus/" \;
             done ;;
        xyz) find tests/data "$DATA" -name '*.xyz' -size -400k -exec cp {} "$corpus/" \; 2>/dev/null || : ;;
        xyzr) printf '1 2 3 1.5\n0 0 0 1\n' > "$corpus/seed.xyzr" ;;
        dcd) head -c 200000 tests/data/adk/adk_dims_excerpt.dcd > "$corpus/adk_head.dcd" ;;
        xtc|trr) [ -d "$OUT/seed_traj" ] || /usr/bin/python3 tests/fuzz/seed_traj.py "$OUT/seed_traj"
             cp "$OUT/seed_traj/$fmt"/* "$corpus/" ;;
        gro) find tests/data "$DATA" -name '*.gro*' -size -300k -exec cp {} "$corpus/" \; 2>/dev/null || :
             /usr/bin/python3 tests/fuzz/seed_md.py gro "$corpus" ;;
        psf) /usr/bin/python3 tests/fuzz/seed_md.py psf "$corpus" ;;
        atomsel) ;;  # expressions: tests/fuzz/corpus/atomsel when present
        cif) for d in tests/data "$DATA"; do
                 [ -d "$d" ] && find "$d" -name '*.cif*' -exec sh -c 'zcat -f "$1" | head -c 60000 > "$2/$(basename "$1" .gz)"' _ {} "$corpus" \;
             done ;;
    esac
    [ -d tests/fuzz/corpus/$fmt ] && cp tests/fuzz/corpus/$fmt/* "$corpus/"
    [ -f tests/fuzz/corpus/gen_binary.py ] && /usr/bin/python3 tests/fuzz/corpus/gen_binary.py "$OUT/corpus_gen"
    [ -d "$OUT/corpus_gen/$fmt" ] && cp "$OUT/corpus_gen/$fmt"/* "$corpus/"
    echo "built $OUT/fuzz_$fmt"
    if [ "$SECONDS_EACH" -gt 0 ]; then
        "$OUT/fuzz_$fmt" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=4096 \
            -artifact_prefix="$OUT/crash-$fmt-" "$corpus" 2>&1 | tail -n 3
    fi
}
for fmt in ${MM_FUZZ_ONLY:-pdb xyz xyzr dcd xtc trr gro psf cif atomsel}; do
    case $fmt in
        dcd|xtc|trr|gro|psf|cif|atomsel) run $fmt tests/fuzz/fuzz_$fmt.c ;;
        *) run $fmt tests/fuzz/fuzz_read.c ;;
    esac
done
