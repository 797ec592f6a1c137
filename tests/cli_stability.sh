#!/bin/sh
# CLI tests of `stance stability` and of `stance optimize --stability / --stability-only`:
# usage and exit codes, the clear error for a posture that is no equilibrium,
# determinism, and the optimizer's J checked against the commands run on its best.txt
# (the growth rate from `stance stability`, the perturbed J from `stance simulate`).
# Prints "cli_stability: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_stability cli_stab
K=params/study/knee_limit
# the world of the knee-limit study, its model (the 22 short tendons rigid) included
W="--model params/model/gait2392_70_rigid22 --limits params/limits/demers2017.txt --posture params/posture/knee_limit.txt"
C=$K/template_uniform_k3.txt
field() { awk -v k="$1" '{ for (i = 1; i < NF; i++) if ($i == k) { print $(i + 1); exit } }' "$2"; }

expect 0 "" $S stability --help
grep -q "^usage: stance stability" "$T/out" && ok || bad "--help prints no usage"
expect 2 "unknown option" $S stability --bogus
expect 2 "needs a value" $S stability --eps
expect 2 "expected a number" $S stability --eps x
expect 2 "--eps must be" $S stability --eps 1
expect 2 "--transient must be" $S stability --transient 9
expect 2 "at most 4096" $S stability --segment 0.0001
expect 2 "--seed must be" $S stability --seed 1.5
expect 1 "$T/none.txt" $S stability --controller "$T/none.txt" $W
# an Eq 7 u_ff does not hold the posture: a clear error naming a coordinate
sed "s#^uff_file .*#uff_file uff/uff_p3.00_d3.00.txt#" $C > $K/.cli_stability_eq7.txt
expect 1 "not an equilibrium: |qdd| = .* at .*_" $S stability --controller $K/.cli_stability_eq7.txt $W
rm -f $K/.cli_stability_eq7.txt

# kp 3, kd 0.3 at 40 + 40 ms: unstable (a knee mode, about 3.3/s); twice the same
# numbers; 20 segment lines; zero delay less unstable
expect 0 "coordinate .* mode" $S stability --controller $C $W --duration 2 --transient 0.5 --segment 0.1 --segments
r1=$(field rate "$T/out")
n=$(grep -c "^segment " "$T/out")
[ "$n" -eq 20 ] && ok || bad "--segments printed $n lines, expected 20"
$S stability --controller $C $W --duration 2 --transient 0.5 --quiet > "$T/o2"
r2=$(field rate "$T/o2")
[ -n "$r1" ] && [ "$r1" = "$r2" ] && ok || bad "two runs gave rates '$r1' and '$r2'"
awk -v r="$r1" 'BEGIN { exit !(r > 1 && r < 6) }' && ok || bad "rate $r1 at 40 ms, expected 1..6"
# kp 10, kd 1: an oscillation at 40 + 40 ms (about 8/s), far less unstable at zero delay
sed 's/ 3 0\.3$/ 10 1/' $C > $K/.cli_stability_k10.txt
r0=$($S stability --controller $K/.cli_stability_k10.txt $W --duration 2 --transient 0.5 --delay 0 --quiet | awk '{ print $2 }')
r4=$($S stability --controller $K/.cli_stability_k10.txt $W --duration 2 --transient 0.5 --quiet | awk '{ print $2 }')
rm -f $K/.cli_stability_k10.txt
awk -v a="$r0" -v b="$r4" 'BEGIN { exit !(a != "" && b != "" && a + 3 < b) }' && ok || bad "kp 10: zero delay rate $r0 not well below the 40 ms rate $r4"
# a moving floor is not an option of this command: the floor stands still
expect 2 "unknown option" $S stability --controller $C $W --direction 270

# --method ros2: the deviation at fixed steps; the rate of the kp 3 controller within 5 %
# of DOPRI5's, and --step only with it
r5=$($S stability --controller $C $W --duration 2 --transient 0.5 --quiet --method ros2 | awk '{ print $2 }')
awk -v a="$r1" -v b="$r5" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b != "" && d <= 0.05 * a) }' && ok || bad "ros2 rate $r5 vs dopri5 $r1"
expect 2 "goes with --method ros2" $S stability --controller $C $W --step 0.001
expect 2 "expected dopri5 or ros2" $S stability --controller $C $W --method rk4

# optimize --stability-only: J is the growth rate of best.txt (stance stability)
U=$K/uff/uff_balanced_n2.01.txt
Q="--uff $U --direction 270 --lambda 4 --seed 3 --space log --sigma 0.3 --controller-template $C $W"
"$S" optimize $Q --max-iter 2 --stability-only --stability-duration 2 --quiet --out "$T/so" >"$T/o" 2>&1 && ok || bad "optimize --stability-only: $(cat "$T/o")"
grep -q "^evaluations 8$" "$T/so/record.txt" && grep -q "settings .*--stability-only" "$T/so/record.txt" && ok || bad "--stability-only: 8 runs for lambda 4 x 2 generations, recorded in the settings"
jb=$(awk '$1 == "best_j" { print $2 }' "$T/so/record.txt")
rb=$($S stability --controller "$T/so/best.txt" $W --duration 2 --quiet | awk '{ print $2 }')
awk -v a="$jb" -v b="$rb" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && b != "" && d <= 1e-5 * (b < 0 ? -b : b) + 1e-6) }' \
    && ok || bad "--stability-only: best J $jb is not the growth rate $rb of best.txt"
# --stability W: J = J of the perturbed run + W max(0, rate)
"$S" optimize $Q --max-iter 1 --duration 0.3 --onset 0.1 --stability 100 --stability-duration 2 --quiet --out "$T/sw" >"$T/o" 2>&1 && ok || bad "optimize --stability: $(cat "$T/o")"
grep -q "^evaluations 8$" "$T/sw/record.txt" && ok || bad "--stability: 8 runs for lambda 4"
jb=$(awk '$1 == "best_j" { print $2 }' "$T/sw/record.txt")
rb=$($S stability --controller "$T/sw/best.txt" $W --duration 2 --quiet | awk '{ print $2 }')
jn=$($S simulate --controller "$T/sw/best.txt" $W --direction 270 --duration 0.3 --onset 0.1 --quiet | awk '{ print $10 }')
awk -v j="$jb" -v r="$rb" -v n="$jn" 'BEGIN { p = r > 0 ? 100 * r : 0; d = j - (n + p); if (d < 0) d = -d; exit !(j != "" && r != "" && n != "" && d <= 1e-5 * (n + p)) }' \
    && ok || bad "--stability 100: best J $jb is not J $jn + 100 max(0, $rb)"
grep -q "^best_stood 0$" "$T/sw/record.txt" && ok || bad "--stability: an unstable best candidate (rate $rb > target 0) counted as standing"
# --stability-margin D: J is the larger rate of the delays and of the delays + D
"$S" optimize $Q --max-iter 1 --stability-only --stability-duration 2 --stability-margin 0.1 --quiet --out "$T/sm" >"$T/o" 2>&1 && ok || bad "optimize --stability-margin: $(cat "$T/o")"
grep -q "^evaluations 8$" "$T/sm/record.txt" && grep -q "settings .*--stability-margin 0.1" "$T/sm/record.txt" && ok || bad "--stability-margin: 2 rates per candidate, recorded in the settings"
jb=$(awk '$1 == "best_j" { print $2 }' "$T/sm/record.txt")
ra=$($S stability --controller "$T/sm/best.txt" $W --duration 2 --quiet | awk '{ print $2 }')
rm=$($S stability --controller "$T/sm/best.txt" $W --duration 2 --delay 0.14 --quiet | awk '{ print $2 }')
# 140 ms is the worse (so J is not just the 40 ms rate), and J is that one
awk -v j="$jb" -v a="$ra" -v b="$rm" 'BEGIN { d = j - b; if (d < 0) d = -d; exit !(j != "" && b > a + 0.5 && d <= 1e-5 * (b < 0 ? -b : b) + 1e-6) }' \
    && ok || bad "--stability-margin: best J $jb is not the larger of $ra (40 ms) and $rm (140 ms)"
expect 2 "stability-margin D" $S optimize $Q --stability-margin 0.01 --out "$T/x"
# settings are hashed: the checkpoint of one refuses the other
"$S" optimize $Q --max-iter 3 --stability-only --stability-duration 3 --resume --quiet --out "$T/so" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "another --stability-duration resumed the checkpoint: $(cat "$T/o")"
# errors
expect 2 "excludes" $S optimize $Q --stability-only --robust --out "$T/x"
expect 2 "excludes" $S optimize $Q --stability-only --stability 1 --out "$T/x"
expect 2 "needs W >= 0" $S optimize $Q --stability -1 --out "$T/x"
expect 1 "not an equilibrium" $S optimize --uff $K/uff/uff_p3.00_d3.00.txt --direction 270 --controller-template $C $W --stability-only --out "$T/x"
[ ! -e "$T/x/checkpoint.bin" ] && ok || bad "a refused optimisation wrote a checkpoint"
cli_end
