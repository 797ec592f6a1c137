#!/bin/sh
# CLI tests of the conventions every command shares: `--version` and `stance version`
# print the version of include/stance/base/version.h; `stance help CMD` is `stance CMD --help`
# (and an unknown CMD a usage error); `--opt=value` is `--opt value` (the same bytes
# from simulate, optimize-free commands and a -o command); `-o` and `--out` are one
# option for the commands that write a folder or a file; a bare `--` ends the splitting;
# every command's help has an Examples block whose command lines name known commands and
# options that command's help lists; a folder that holds results is refused without
# --force (evaluate, uff-candidates; simulate, plot and import in their own tests);
# simulate's progress line on a terminal (with the time left), none on a pipe; a long
# --duration without --out runs.
# Prints "cli_conventions: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_conventions cli_conv

# the version, as the header states it
want=$(sed -n 's/^#define STANCE_VERSION *"\(.*\)"$/\1/p' include/stance/base/version.h)
[ -n "$want" ] && ok || bad "no STANCE_VERSION in include/stance/base/version.h"
[ "$("$S" --version)" = "stance $want" ] && ok || bad "--version: '$("$S" --version)', want 'stance $want'"
[ "$("$S" version)" = "stance $want" ] && ok || bad "version: '$("$S" version)'"

# help CMD = CMD --help, for every command the top-level usage lists
cmds=$("$S" help | sed -n '/^commands:/,/^$/p' | awk 'NF > 1 { print $1 }')
[ "$(echo "$cmds" | wc -w)" -ge 10 ] && ok || bad "help lists too few commands: $cmds"
for c in $cmds; do
    "$S" help "$c" > "$T/a" 2>&1; ra=$?
    "$S" "$c" --help > "$T/b" 2>&1; rb=$?
    if [ $ra -eq 0 ] && [ $rb -eq 0 ] && cmp -s "$T/a" "$T/b" && grep -q "^usage: stance $c" "$T/a"; then ok
    else bad "help $c (exit $ra) differs from $c --help (exit $rb)"; fi
done
expect 2 "unknown command 'nosuch'" "$S" help nosuch

# --opt=value: the same run as --opt value (timings taken out of the summary line)
strip() { sed 's/wall_s [0-9.eE+-]*//; s/ rate [0-9.eE+-]*//' "$1"; }
"$S" simulate --direction 90 --duration 0.3 --quiet > "$T/s1" 2>&1; r1=$?
"$S" simulate --direction=90 --duration=0.3 --quiet > "$T/s2" 2>&1; r2=$?
[ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ "$(strip "$T/s1")" = "$(strip "$T/s2")" ] && ok \
    || bad "simulate --direction=90: exit $r2, '$(cat "$T/s2")' vs '$(cat "$T/s1")'"
# a value with = inside is kept whole after the first =
mkdir -p "$T/ctl/a" "$T/ctl/uff"
cp params/controller/zero-delay-p2d2.txt "$T/ctl/a/c=1.txt"
cp params/controller/groups.txt "$T/ctl/a/groups.txt"
cp params/uff/zero.txt "$T/ctl/uff/zero.txt"
"$S" simulate --controller="$T/ctl/a/c=1.txt" --duration=0.1 --quiet > "$T/s3" 2>&1 && ok \
    || bad "--controller=PATH-with-=: $(cat "$T/s3")"
# an empty value is a value (and here a bad number: a usage error naming the option)
expect 2 "--direction" "$S" simulate --direction= --quiet
# the split stops at a bare --: what follows is left as it is
expect 2 "" "$S" simulate --quiet -- --direction=90

# -o and --out are one option
"$S" simulate --duration 0.1 --quiet -o "$T/run1" > /dev/null 2>&1 && [ -f "$T/run1/summary.txt" ] && ok \
    || bad "simulate -o DIR wrote no summary.txt"
"$S" simulate --duration 0.1 --quiet --out="$T/run2" > /dev/null 2>&1 && [ -f "$T/run2/states.sto" ] && ok \
    || bad "simulate --out=DIR wrote no states.sto"
cmp -s "$T/run1/states.sto" "$T/run2/states.sto" && ok || bad "simulate -o and --out= wrote different states.sto"
"$S" posture -o "$T/p1.txt" > /dev/null 2>&1; r1=$?
"$S" posture --out "$T/p2.txt" > /dev/null 2>&1; r2=$?
"$S" posture --out="$T/p3.txt" > /dev/null 2>&1; r3=$?
[ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ $r3 -eq 0 ] && cmp -s "$T/p1.txt" "$T/p2.txt" && cmp -s "$T/p1.txt" "$T/p3.txt" && ok \
    || bad "posture -o / --out / --out= (exits $r1 $r2 $r3) differ"
if [ -f ../shared/ref/opensim-models/gait2392_millard2012muscle.osim ]; then
    "$S" import ../shared/ref/opensim-models/gait2392_millard2012muscle.osim --out "$T/m" > /dev/null 2>&1 \
        && [ -f "$T/m/model.txt" ] && ok || bad "import --out DIR wrote no model.txt"
else
    echo "cli_conventions: ../shared/ref not found: import --out not checked"
fi
# a command without an output option still refuses one, by the name it was given
expect 2 "" "$S" fk params/model/gait2392_70 params/motion/stand_and_squat.mot -o "$T/x"

# a direction outside [0, 360) is taken modulo 360, with a note: the same run as in range
"$S" simulate --direction 720 --duration 0.2 > "$T/d1" 2> "$T/d1e"; r1=$?
"$S" simulate --direction 0 --duration 0.2 > "$T/d2" 2>/dev/null; r2=$?
[ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ "$(strip "$T/d1")" = "$(strip "$T/d2")" ] && ok \
    || bad "--direction 720 ran otherwise than --direction 0: '$(cat "$T/d1")' vs '$(cat "$T/d2")'"
grep -q "direction 720 deg taken as 0 deg" "$T/d1e" && ok || bad "no note for --direction 720: $(cat "$T/d1e")"
"$S" simulate --direction -90 --duration 0.2 --quiet > "$T/d3" 2> "$T/d3e"
"$S" simulate --direction 270 --duration 0.2 --quiet > "$T/d4" 2>/dev/null
[ "$(strip "$T/d3")" = "$(strip "$T/d4")" ] && [ ! -s "$T/d3e" ] && ok \
    || bad "--direction -90 --quiet: not the 270 run, or a note despite --quiet"

# a folder where a file is expected says so
expect 1 "params: is a folder, expected a file" "$S" simulate --posture params --quiet
expect 1 "is a folder, expected a file" "$S" simulate --controller params/controller --quiet
# the row limit is about what --out records
expect 2 "rows to record" "$S" simulate --duration 1e6 --output-dt 1e-3 --out "$T/big" --quiet

# Examples: every command's help has the block; each of its command lines (parts of an
# `a && b` line too) is `stance CMD ...` with CMD a command and every --option one that
# CMD's help names
for c in $cmds; do
    "$S" help "$c" > "$T/h" 2>&1
    sed -n '/^Examples:$/,/^$/p' "$T/h" | grep '^  stance ' | sed 's/ && /\n/g' | sed 's/^ *//' > "$T/ex"
    [ -s "$T/ex" ] && ok || bad "stance help $c: no Examples block with a command line"
    while read -r line; do
        set -- $line
        [ "$1" = stance ] || { bad "$c example '$line' does not start with stance"; continue; }
        sub=$2
        echo "$cmds" | grep -qx "$sub" || { bad "$c example '$line': unknown command $sub"; continue; }
        "$S" help "$sub" > "$T/hs" 2>&1
        shift 2
        for w in "$@"; do
            case $w in
                --*) o=${w%%=*}; grep -q -- "$o\b" "$T/hs" && ok || bad "$c example '$line': $sub has no option $o" ;;
            esac
        done
    done < "$T/ex"
done

# --force: a folder that holds results is refused (naming it and --force) before any run
mkdir -p "$T/held_e" "$T/held_u"
: > "$T/held_e/responses.csv"; : > "$T/held_u/candidates.tsv"
expect 1 "held_e: the folder already holds results (responses.csv); give --force" \
    "$S" evaluate params/study/knee_limit/paper_40 --out "$T/held_e" --quiet
expect 1 "held_u: the folder already holds candidates (candidates.tsv); give --force" \
    "$S" uff-candidates --out "$T/held_u" --pmin 2 --pmax 2 --duration 0.1 --t1 0.05 --quiet
expect 2 "give one" "$S" optimize --uff params/uff/uff_p2.70_d2.70.txt --direction 270 --resume --force --out "$T/o"

# a long run without --out is not blamed on --output-dt: it runs (stopped here after 1 s,
# or ended by itself before: the study's controller falls after about 7 s)
timeout 1 "$S" simulate --duration 1e9 > /dev/null 2> "$T/long"; rc=$?
{ [ $rc -eq 124 ] || { [ $rc -eq 0 ] && grep -q "fell at t = " "$T/long"; }; } && ! grep -q "output-dt" "$T/long" \
    && ok || bad "--duration 1e9 without --out: exit $rc, $(cat "$T/long")"

# the progress line: on a terminal after 2 s, with the time left; never on a pipe
"$S" simulate --zero-delay --duration 0.3 2> "$T/pipe" > /dev/null
grep -q "left" "$T/pipe" && bad "a progress line on a pipe: $(cat "$T/pipe")" || ok
if command -v script > /dev/null 2>&1; then
    script -qc "$SA simulate --zero-delay --method rk4 --step 5e-5 --duration 1.5" "$T/tty" > /dev/null 2>&1
    grep -q "stance simulate: t = [0-9.]* of 1.5 s, [0-9]* s elapsed, ~[0-9]* s left" "$T/tty" && ok \
        || bad "no progress line on a terminal: $(tr '\r' '\n' < "$T/tty" | tail -n 3)"
else
    echo "cli_conventions: no script(1): the terminal progress line is not checked"
fi

cli_end
