#!/bin/sh
# make fuzz: builds every tests/fuzz/fuzz_*.c with clang's libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer, then runs the targets one after the other (one core),
# each for FUZZ_SECONDS (default 60), and prints the executions each reached.
#   FUZZ_TARGETS="storage xml"  only these targets (names without fuzz_)
#   FUZZ_SECONDS=600            time per target
#   FUZZ_FLAGS="-seed=1"        extra libFuzzer options
# Each target starts from its committed corpus tests/fuzz/corpus/NAME/ and keeps what it
# finds in build/fuzz/corpus/NAME/ (not committed); crashes go to
# build/fuzz/artifacts/NAME/. Exit status 1 if a target crashed.
cd "$(dirname "$0")/../.." || exit 2
CLANG=${CLANG:-clang}
SECS=${FUZZ_SECONDS:-60}
B=build/fuzz
if ! "$CLANG" --version >/dev/null 2>&1; then
    echo "make fuzz: needs clang with libFuzzer (Debian: apt-get install clang)" >&2
    exit 2
fi
WARN="-std=c99 -Wall -Wextra -pedantic -Werror -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc"
SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
mkdir -p "$B/obj" || exit 2
# library objects (everything but main.c), rebuilt when a source or header is newer
objs=""
for s in src/*/*.c; do
    n=$(basename "$s" .c)
    [ "$n" = main ] && continue
    o="$B/obj/$n.o"
    if [ ! -f "$o" ] || [ -n "$(find "$s" include/stance src -name '*.h' -newer "$o" 2>/dev/null | head -n 1)" ] \
       || [ "$s" -nt "$o" ]; then
        "$CLANG" -O1 -g $SAN -fsanitize=fuzzer-no-link $WARN -c -o "$o" "$s" || exit 1
    fi
    objs="$objs $o"
done
targets=${FUZZ_TARGETS:-$(for f in tests/fuzz/fuzz_*.c; do basename "$f" .c | sed 's/^fuzz_//'; done)}
crashed=0
for t in $targets; do
    src=tests/fuzz/fuzz_$t.c
    [ -f "$src" ] || { echo "no target $src" >&2; exit 2; }
    "$CLANG" -O1 -g $SAN -fsanitize=fuzzer $WARN -DFUZZ_ROOT="\"$PWD\"" -o "$B/fuzz_$t" "$src" $objs -lm -lpthread || exit 1
    mkdir -p "$B/corpus/$t" "$B/artifacts/$t"
    [ -d "tests/fuzz/corpus/$t" ] && cp -n tests/fuzz/corpus/$t/* "$B/corpus/$t/" 2>/dev/null
    case $t in
        checkpoint) maxlen=65536 ;;
        model|osim|contact|controller) maxlen=16384 ;;
        *) maxlen=4096 ;;
    esac
    dict=""
    [ -f "tests/fuzz/$t.dict" ] && dict="-dict=tests/fuzz/$t.dict"
    log="$B/fuzz_$t.log"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "./$B/fuzz_$t" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -max_len=$maxlen \
        -print_final_stats=1 -artifact_prefix="$B/artifacts/$t/" $dict $FUZZ_FLAGS \
        "$B/corpus/$t" >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    [ -n "$runs" ] || runs=$(sed -n 's/^#\([0-9][0-9]*\).*/\1/p' "$log" | tail -n 1)
    secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
    if [ $rc -ne 0 ]; then
        crashed=1
        echo "fuzz_$t: CRASH after ${runs:-?} executions (exit $rc): see $log and $B/artifacts/$t/"
        grep -m 3 'ERROR:\|runtime error\|SUMMARY' "$log"
    else
        echo "fuzz_$t: ${runs:-?} executions in ${secs:-$SECS} s, $cov, corpus $(ls "$B/corpus/$t" | wc -l) files"
    fi
done
exit $crashed
