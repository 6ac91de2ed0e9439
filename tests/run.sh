#!/bin/sh
# Runs every test program and sums their "N passed, N failed" lines.
#   tests/run.sh BUILD MOLMORPH
# C tests are $BUILD/tests/test_*; Python tests (tests/test_*.py) run under
# Debian's /usr/bin/python3, which has the oracles (GUDHI, scipy, gemmi).
# Each test sees MOLMORPH (the binary), MM_BUILD, MM_TEST_DATA (the curated
# structures in the repository, tests/data) and MM_SHARED_DATA (the larger
# set, ../shared/data, used in addition when it is present).  Checks that
# need the larger set print "skipped: ..." without it; those lines are shown.
BUILD=$1
MOLMORPH=$2
MM_TEST_DATA=${MM_TEST_DATA:-tests/data}
MM_SHARED_DATA=${MM_SHARED_DATA:-../shared/data}
export MOLMORPH MM_BUILD="$BUILD" MM_TEST_DATA MM_SHARED_DATA
[ -d "$MM_TEST_DATA" ] || { echo "tests: $MM_TEST_DATA is missing" >&2; exit 1; }
if [ -d "$MM_SHARED_DATA" ]; then
    echo "data: $MM_TEST_DATA + $MM_SHARED_DATA"
else
    echo "data: $MM_TEST_DATA only ($MM_SHARED_DATA is missing; the checks that need it are skipped)"
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: >"$tmp/skips"
: >"$tmp/why"
pass=0; fail=0; broken=""
for t in "$BUILD"/tests/test_* tests/test_*.py; do
    case "$t" in *.o|*.d) continue ;; esac
    [ -f "$t" ] || continue
    name=$(basename "$t")
    case "$t" in
        *.py) runner="/usr/bin/python3 $t" ;;
        *) runner="$t" ;;
    esac
    echo "== $name"
    t0=$(date +%s)
    $runner >"$tmp/out" 2>"$tmp/err"
    rc=$?
    secs=$(($(date +%s) - t0))
    line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$tmp/out" | tail -n 1)
    if [ -z "$line" ] || [ $rc -ne 0 ]; then
        cat "$tmp/err" >&2
        # the summary repeats why, so that the last lines of a long log say it
        { echo "-- $name (exit $rc):"; grep -E '^FAIL' "$tmp/err" | head -n 20
          grep -vE '^FAIL' "$tmp/err" | tail -n 15; } >>"$tmp/why"
    fi
    if [ -z "$line" ]; then
        echo "   no result line (exit $rc)"
        fail=$((fail + 1)); broken="$broken $name"
        continue
    fi
    grep -E '^skipped: ' "$tmp/out" | tee -a "$tmp/skips" | sed 's/^/   /'
    grep -E '^note: ' "$tmp/out" | sed 's/^/   /'
    echo "   $line (${secs} s)"
    p=${line%% passed*}; f=${line#*passed, }; f=${f%% failed*}
    pass=$((pass + p)); fail=$((fail + f))
    [ $rc -ne 0 ] && [ "$f" = 0 ] && { fail=$((fail + 1)); broken="$broken $name"; }
    [ "$f" != 0 ] && broken="$broken $name"
done
[ -s "$tmp/why" ] && { echo "why the failing tests failed:"; cat "$tmp/why"; }
[ -n "$broken" ] && echo "failing:$broken"
echo "total: $pass passed, $fail failed"
[ -s "$tmp/skips" ] && echo "skipped: $(wc -l <"$tmp/skips") checks that need $MM_SHARED_DATA"
[ $fail -eq 0 ]
