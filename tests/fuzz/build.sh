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
SRC="core/alloc.c core/err.c core/mol.c core/elements.c core/spheres.c core/select.c core/atomsel.c core/kdtree.c formats/lines.c formats/pdb.c formats/xyz.c formats/read.c formats/dcd.c"
for fmt in pdb xyz xyzr dcd; do
    target=tests/fuzz/fuzz_read.c
    [ $fmt = dcd ] && target=tests/fuzz/fuzz_dcd.c
    clang -g -O1 -std=c11 -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE \
        -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
        -DMM_FUZZ_FORMAT="\"$fmt\"" $target $SRC -lz -lm -o "$OUT/fuzz_$fmt"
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
    /usr/bin/python3 tests/fuzz/corpus/gen_binary.py "$OUT/corpus_gen"
    [ -d "$OUT/corpus_gen/$fmt" ] && cp "$OUT/corpus_gen/$fmt"/* "$corpus/"
    echo "built $OUT/fuzz_$fmt"
    if [ "$SECONDS_EACH" -gt 0 ]; then
        "$OUT/fuzz_$fmt" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=4096 \
            -artifact_prefix="$OUT/crash-$fmt-" "$corpus" 2>&1 | tail -n 3
    fi
done
# The atom-selection parser (core/atomsel.h): inputs are expressions.
clang -g -O1 -std=c11 -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE \
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    tests/fuzz/fuzz_atomsel.c $SRC -lz -lm -o "$OUT/fuzz_atomsel"
mkdir -p "$OUT/corpus_atomsel"
cp tests/fuzz/corpus/atomsel/* "$OUT/corpus_atomsel/"
echo "built $OUT/fuzz_atomsel"
if [ "$SECONDS_EACH" -gt 0 ]; then
    "$OUT/fuzz_atomsel" -max_total_time="$SECONDS_EACH" -max_len=4096 -rss_limit_mb=4096 \
        -artifact_prefix="$OUT/crash-atomsel-" "$OUT/corpus_atomsel" 2>&1 | tail -n 3
fi
