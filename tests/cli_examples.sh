#!/bin/sh
# CLI tests of the examples (examples/*.c): each builds with only the public headers and
# build/libstance.a (`cc -std=c99 -Iinclude X.c build/libstance.a -lm -lpthread`) and
# runs; what they print agrees with `stance simulate` on the same trial: minimal's result
# line is simulate's for 90 deg and 2 s; sweep's verdicts and J at 0 and 270 deg are
# simulate's for its controller, world and translation, its count is its lines'; custom's
# built-in trial is simulate's, the hook's Eqs 1-3 give its bits and the variant without
# the speed term differs. Prints "cli_examples: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_examples examples
CC=${CC:-cc}
[ -f build/libstance.a ] || make -s build/libstance.a > /dev/null 2>&1
first() { sed 's/ steps .*//' "$1"; }     # simulate's line up to J

for x in minimal sweep custom; do
    if $CC -std=c99 -Wall -Wextra -pedantic -Werror -Iinclude -o "$T/$x" "examples/$x.c" \
           build/libstance.a -lm -lpthread 2> "$T/cc.err"; then ok
    else bad "examples/$x.c does not build on the public headers and libstance.a: $(head -n 3 "$T/cc.err")"; fi
done
[ "$(wc -l < examples/minimal.c)" -le 40 ] && ok || bad "examples/minimal.c is more than 40 lines"

# minimal: the shipped world and controller, 90 deg, 2 s
"$T/minimal" > "$T/m" 2> "$T/err" && ok || bad "minimal: $(cat "$T/err")"
[ "$(grep -c '^t .* mass center 0\.9[0-9]* m above the floor$' "$T/m")" -eq 3 ] && ok || bad "minimal: three heights ($(cat "$T/m"))"
"$S" simulate --controller params/controller/default.txt --direction 90 --duration 2 --quiet > "$T/s"
[ "$(tail -n 1 "$T/m")" = "$(first "$T/s")" ] && ok || bad "minimal: '$(tail -n 1 "$T/m")', simulate '$(first "$T/s")'"

# sweep: the 270 deg controller of the study in 12 directions
P40=params/study/knee_limit/paper_40
C270=$P40/uff_balanced_n4.97/270/best.txt
"$T/sweep" > "$T/w" 2> "$T/err" && ok || bad "sweep: $(cat "$T/err")"
[ "$(grep -c ' deg  \(stands\|falls \)  t_fall' "$T/w")" -eq 12 ] && ok || bad "sweep: 12 directions ($(cat "$T/w"))"
n=$(grep -c ' stands ' "$T/w")
grep -qx "stood in $n of 12 directions" "$T/w" && ok || bad "sweep: the count is not its lines' ($n)"
[ "$n" -ge 1 ] && [ "$n" -le 11 ] && ok || bad "sweep: no direction dependence ($n of 12 stood)"
for d in 0 270; do
    "$S" simulate --setup $P40/setup.txt --controller $C270 --direction $d --onset 0.2 --amplitude 0.12 \
        --rise 0.15 --duration 1.2 --quiet > "$T/s"
    st=$(awk '{print $2}' "$T/s"); j=$(awk '{print $10}' "$T/s")
    line=$(grep "^ *$d deg " "$T/w")
    case $st in 1) v=stands ;; *) v=falls ;; esac
    echo "$line" | grep -q " $v .* j $j\$" && ok || bad "sweep $d deg: '$line', simulate stood $st j $j"
done

# custom: the built-in controller, the hook's Eqs 1-3, no speed term
"$T/custom" > "$T/c" 2> "$T/err" && ok || bad "custom: $(cat "$T/err")"
grep -qx "the hook's Eqs 1-3 give the engine's bits: yes" "$T/c" && ok || bad "custom: the hook's bits differ ($(cat "$T/c"))"
b=$(awk '/^builtin/ {print $7}' "$T/c"); h=$(awk '/^hook/ {print $7}' "$T/c"); z=$(awk '/^no_d/ {print $7}' "$T/c")
[ -n "$b" ] && [ "$b" = "$h" ] && [ "$b" != "$z" ] && ok || bad "custom: j builtin $b hook $h no_d $z"
"$S" simulate --setup $P40/setup.txt --controller $C270 --direction 270 --duration 1.5 --quiet > "$T/s"
[ "$(printf '%.9g' "$b")" = "$(awk '{print $10}' "$T/s")" ] && ok || bad "custom: builtin j $b, simulate $(awk '{print $10}' "$T/s")"
cli_end
