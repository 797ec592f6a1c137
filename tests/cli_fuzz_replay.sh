#!/bin/sh
# Replays the committed fuzz corpus (tests/fuzz/corpus/TARGET/) as a regression test,
# without a fuzzing engine: every tests/fuzz/fuzz_TARGET.c is linked with the driver
# tests/fuzz/replay.c, once against the shipped objects (build/rel) and once against the
# ASan/UBSan objects (build/san), with $CC (default gcc), and run on its corpus. A check
# passes when every input was replayed, the exit status is 0 and no sanitizer spoke.
# (make check builds build/rel and build/san first; this script only links.)
# Prints "cli_fuzz_replay: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
CC=${CC:-gcc}
B=build/fuzz-replay
WARN="-std=c99 -Wall -Wextra -pedantic -Werror -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc"
SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$B" || exit 2
cli_begin cli_fuzz_replay fuzz_replay
for src in tests/fuzz/fuzz_*.c; do
    t=$(basename "$src" .c | sed 's/^fuzz_//')
    corpus=tests/fuzz/corpus/$t
    n=$(ls "$corpus" 2>/dev/null | wc -l)
    [ "$n" -gt 0 ] && ok || bad "fuzz_$t: no committed corpus in $corpus"
    for kind in rel san; do
        objs=""
        for s in src/*/*.c; do
            o=build/$kind/$(printf %s "${s#src/}" | sed "s/\.c$/.o/")
            case $o in */main.o) continue ;; esac
            objs="$objs $o"
        done
        flags="-O1"
        [ $kind = san ] && flags="-O1 -g $SAN"
        exe=$B/fuzz_${t}_$kind
        # relink when the binary is older than a fuzz source or a library object
        if [ ! -x "$exe" ] || [ -n "$(find tests/fuzz -name '*.[ch]' -newer "$exe" | head -n 1)" ] \
           || [ -n "$(for o in $objs; do [ "$o" -nt "$exe" ] && echo "$o"; done | head -n 1)" ]; then
            if ! $CC $flags $WARN -DFUZZ_ROOT="\"$PWD\"" -o "$exe" "$src" tests/fuzz/replay.c $objs \
                 -lm -lpthread 2>"$T/cc"; then
                bad "fuzz_$t [$kind]: does not build: $(head -n 5 "$T/cc")"
                continue
            fi
        fi
        FUZZ_TMPDIR=$T "./$exe" "$corpus" >"$T/out" 2>&1; rc=$?
        if [ $rc -eq 0 ] && grep -q ": $n inputs replayed" "$T/out" \
           && ! grep -q 'runtime error:\|AddressSanitizer\|LeakSanitizer\|fuzz harness' "$T/out"; then
            ok
        else
            bad "fuzz_$t [$kind]: exit $rc on $corpus: $(tail -n 20 "$T/out")"
        fi
    done
done
# the replay driver itself: a missing input is an error, not a silent pass
if [ -x "$B/fuzz_xml_rel" ]; then
    "./$B/fuzz_xml_rel" "$T/no_such_input" >/dev/null 2>&1 && bad "replay of a missing input exits 0" || ok
fi
cli_end
