#!/bin/sh
# CLI tests of the data folder (include/stance/base/data.h): bin/stance run from a folder
# outside the tree finds the shipped defaults beside itself (BINDIR/../params), and so
# does a copy in an installed layout (BINDIR/../share/stance); STANCE_DATA and --data
# (before or after the command, --data=DIR too) point elsewhere, --data first; a bad
# one is an error naming it; with no data folder anywhere a failed load says how to give
# one; help names the defaults where they are; a controller file copied elsewhere with
# its includes, and a study's setup.txt read from another folder or naming a file beside
# itself, give the runs of the originals. Prints "cli_anywhere: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_anywhere anywhere
R=$(pwd)
P=$R/params
strip() { sed 's/wall_s [0-9.eE+-]*//; s/ rate [0-9.eE+-]*//' "$1"; }

# the reference: a short run in the tree
"$SA" simulate --duration 0.2 --quiet > "$T/ref" 2>&1 && ok || bad "simulate in the tree: $(cat "$T/ref")"
strip "$T/ref" > "$T/refc"
"$SA" simulate --controller "$P/controller/default.txt" --duration 0.2 --quiet > "$T/refd" 2>&1
strip "$T/refd" > "$T/refdc"

# ---- from a folder outside the tree: the defaults beside the binary
mkdir -p "$T/away" && cd "$T/away" || exit 2
"$SA" simulate --duration 0.2 --out run > out 2> err && ok || bad "simulate away from the tree: $(cat err)"
strip out > outc
cmp -s outc "$T/refc" && ok || bad "away: not the tree's run ($(cat out) / $(cat "$T/ref"))"
[ -f run/summary.txt ] && [ -f run/states.sto ] && ok || bad "away: no run/summary.txt, run/states.sto"
grep -q "^controller $P/" run/summary.txt && grep -q "^posture $P/posture/" run/summary.txt \
    && ok || bad "away: summary.txt names the data's files ($(tail -n 2 run/summary.txt))"
"$SA" simulate --help > help 2>&1
grep -q "(default $P/model/gait2392_70)" help && grep -q "(default $P/contact)" help \
    && ok || bad "away: help names the defaults where they are ($(grep default help | head -n 3))"
"$SA" help > usage 2>&1; grep -q "Here and now: $P\$" usage && ok || bad "away: stance help names the data folder ($(tail -n 3 usage))"

# ---- a controller file copied elsewhere with its includes (groups.txt, ../uff/zero.txt)
mkdir -p ctl/c ctl/uff
cp "$P/controller/default.txt" "$P/controller/groups.txt" ctl/c/ && cp "$P/uff/zero.txt" ctl/uff/
"$SA" simulate --duration 0.2 --quiet --controller ctl/c/default.txt > out 2>&1 && ok || bad "copied controller: $(cat out)"
strip out > outc; cmp -s outc "$T/refdc" && ok || bad "copied controller: not the original's run ($(cat out))"
rm ctl/c/groups.txt
expect 1 "ctl/c/groups.txt" "$SA" simulate --duration 0.2 --quiet --controller ctl/c/default.txt

# ---- a study's setup.txt from another folder; one naming a posture beside itself
S40=$P/study/knee_limit/paper_40
C40=$S40/uff_balanced_n4.97/270/best.txt
(cd "$R" && "$SA" simulate --setup "$S40/setup.txt" --controller "$C40" --duration 0.2 --quiet) > "$T/s40" 2>&1
strip "$T/s40" > "$T/s40c"
"$SA" simulate --setup "$S40/setup.txt" --controller "$C40" --duration 0.2 --quiet > out 2>&1 && ok || bad "setup away: $(cat out)"
strip out > outc; cmp -s outc "$T/s40c" && ok || bad "setup away: not the tree's run ($(cat out) / $(cat "$T/s40"))"
mkdir -p st/w
cp "$P/posture/knee_limit.txt" st/
printf 'model params/model/gait2392_70_rigid22\nlimits params/limits/demers2017.txt\nposture ../knee_limit.txt\n' > st/w/setup.txt
"$SA" simulate --setup st/w/setup.txt --controller "$C40" --duration 0.2 --quiet > out 2>&1 && ok || bad "setup beside: $(cat out)"
strip out > outc; cmp -s outc "$T/s40c" && ok || bad "setup naming ../knee_limit.txt: not the run of the shipped one ($(cat out))"
"$SA" simulate --setup st/w/setup.txt --controller "$C40" --duration 0.2 > out 2> err
grep -q "posture st/w/../knee_limit.txt" err && ok || bad "setup beside: the posture resolved against the setup file ($(cat err))"

# ---- STANCE_DATA and --data: a data folder elsewhere (a link to the shipped one)
ln -s "$P" data1 && ln -s "$P" data2
STANCE_DATA=data1 "$SA" simulate --duration 0.2 --out r1 > out 2> err && ok || bad "STANCE_DATA: $(cat err)"
grep -q "^posture data1/posture/" r1/summary.txt && ok || bad "STANCE_DATA: summary names it ($(tail -n 1 r1/summary.txt))"
strip out > outc; cmp -s outc "$T/refc" && ok || bad "STANCE_DATA: not the same run ($(cat out))"
STANCE_DATA=data1 "$SA" simulate --data data2 --duration 0.2 --out r2 > out 2>&1 && ok || bad "--data: $(cat out)"
grep -q "^posture data2/posture/" r2/summary.txt && ok || bad "--data wins over STANCE_DATA ($(tail -n 1 r2/summary.txt))"
"$SA" --data=data2 simulate --duration 0.2 --out r3 > out 2>&1 && ok || bad "--data= before the command: $(cat out)"
grep -q "^posture data2/posture/" r3/summary.txt && ok || bad "--data=DIR before the command ($(tail -n 1 r3/summary.txt))"
"$SA" simulate --data "$T/away/data1/" --help > help 2>&1
grep -q "(default $T/away/data1/model/gait2392_70)" help && ok || bad "--data: help names its defaults ($(grep 'default.*model' help))"

# ---- bad data folders: an error naming them, nothing run
mkdir -p empty
expect 1 "stance: --data nosuch: no such folder" "$SA" simulate --data nosuch --duration 0.2
expect 1 "stance: --data out: a file, not a data folder" "$SA" simulate --data out --duration 0.2
expect 1 "stance: --data empty: not a data folder (no model/ in it" "$SA" simulate --data empty --duration 0.2
expect 2 "stance: --data needs a value" "$SA" simulate --data
STANCE_DATA=empty expect 1 "stance: STANCE_DATA=empty: not a data folder" "$SA" simulate --duration 0.2
STANCE_DATA= expect 0 "" "$SA" simulate --duration 0.2 --quiet

# ---- an installed layout: BINDIR/../share/stance
mkdir -p inst/bin inst/share && cp "$SA" inst/bin/stance && ln -s "$P" inst/share/stance
(cd empty && "$T/away/inst/bin/stance" simulate --duration 0.2 --out r) > out 2>&1 && ok || bad "installed layout: $(cat out)"
grep -q "^posture $T/away/inst/share/stance/posture/" empty/r/summary.txt \
    && ok || bad "installed layout: the data of ../share/stance ($(tail -n 1 empty/r/summary.txt))"

# ---- no data folder anywhere: the load fails and says how to give one
mkdir -p lone/bin && cp "$SA" lone/bin/stance
(cd empty && "$T/away/lone/bin/stance" simulate --duration 0.2) > out 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "params/" out && grep -q "note: no data folder found" out \
    && grep -q "give the data folder with --data DIR or STANCE_DATA=DIR" out \
    && ok || bad "no data folder: exit 1 with a note ($rc: $(cat out))"
(cd empty && "$T/away/lone/bin/stance" fk "$P/model/gait2392_70" "$P/motion/stand_and_squat.mot") > /dev/null 2>&1 \
    && ok || bad "no data folder: a command given every path still runs"

cd "$R" || exit 2
cli_end
