#!/bin/sh
# Builds one libFuzzer binary per reader into build/fuzz/ and, when given a
# number of seconds, runs each that long on a corpus seeded from
# tests/data, ../shared/data (when present) and the adversarial inputs of
# tests/fuzz/corpus/
# (text files per format, binary ones written by corpus/gen_binary.py).
# Not part of CI:  make fuzz FUZZ_SECONDS=600
set -e
SECONDS_EACH=${1:-0}
DATA=${MM_SHARED_DATA:-../shared/data}
OUT=build/fuzz
mkdir -p "$OUT"
SRC="core/alloc.c core/err.c core/mol.c core/elements.c core/spheres.c core/select.c formats/lines.c formats/pdb.c formats/xyz.c formats/read.c formats/dcd.c formats/cif_write.c"
# formats/read.c reaches the mmCIF reader, a C++ adapter over gemmi: it is
# compiled once with clang++ and the same sanitizers (vptr checks off, so the
# C driver can link it with -lstdc++) and linked into every target.
FLAGS="-g -O1 -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -fsanitize=address,undefined -fno-sanitize-recover=undefined"
clang++ $FLAGS -fno-sanitize=vptr -std=c++17 -fsanitize=fuzzer-no-link -c formats/cif.cpp -o "$OUT/cif.o"
for fmt in pdb xyz xyzr dcd; do
    target=tests/fuzz/fuzz_read.c
    [ $fmt = dcd ] && target=tests/fuzz/fuzz_dcd.c
    clang -g -O1 -std=c11 -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE \
        -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
        -DMM_FUZZ_FORMAT="\"$fmt\"" $target $SRC "$OUT/cif.o" -lstdc++ -lz -lm -o "$OUT/fuzz_$fmt"
    corpus="$OUT/corpus_$fmt"
    mkdir -p "$corpus"
    case $fmt in
        pdb) for d in tests/data "$DATA"; do
                 [ -d "$d" ] && find "$d" -name '*.pdb*' -size -300k -exec cp {} "$corpus/" \;
             done ;;
        xyz) find tests/data "$DATA" -name '*.xyz' -size -400k -exec cp {} "$corpus/" \; 2>/dev/null || : ;;
        xyzr) printf '1 2 3 1.5\n0 0 0 1\n' > "$corpus/seed.xyzr" ;;
        dcd) head -c 200000 tests/data/adk/adk_dims_excerpt.dcd > "$corpus/adk_head.dcd" ;;
    esac
    [ -d tests/fuzz/corpus/$fmt ] && cp tests/fuzz/corpus/$fmt/* "$corpus/"
    [ ! -f tests/fuzz/corpus/gen_binary.py ] || /usr/bin/python3 tests/fuzz/corpus/gen_binary.py "$OUT/corpus_gen"
    [ -d "$OUT/corpus_gen/$fmt" ] && cp "$OUT/corpus_gen/$fmt"/* "$corpus/"
    echo "built $OUT/fuzz_$fmt"
    if [ "$SECONDS_EACH" -gt 0 ]; then
        "$OUT/fuzz_$fmt" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=4096 \
            -artifact_prefix="$OUT/crash-$fmt-" "$corpus" 2>&1 | tail -n 3
    fi
done
# mmCIF: reading with both id sets, writing, reading back.
clang $FLAGS -std=c11 -fsanitize=fuzzer tests/fuzz/fuzz_cif.c $SRC "$OUT/cif.o" -lstdc++ -lz -lm \
    -o "$OUT/fuzz_cif"
corpus="$OUT/corpus_cif"
mkdir -p "$corpus"
for d in tests/data "$DATA"; do
    [ -d "$d" ] && find "$d" -name '*.cif*' -exec sh -c 'zcat -f "$1" | head -c 60000 > "$2/$(basename "$1" .gz)"' _ {} "$corpus" \;
done
[ -d tests/fuzz/corpus/cif ] && cp tests/fuzz/corpus/cif/* "$corpus/"
echo "built $OUT/fuzz_cif"
if [ "$SECONDS_EACH" -gt 0 ]; then
    "$OUT/fuzz_cif" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=4096 \
        -artifact_prefix="$OUT/crash-cif-" "$corpus" 2>&1 | tail -n 3
fi
