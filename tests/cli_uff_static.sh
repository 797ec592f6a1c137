#!/bin/sh
# CLI tests of `stance uff-static`: usage and exit codes, error messages, determinism,
# and the written u_ff checked end to end by the simulator: a zero-gain, zero-delay run
# from the posture with the balancing u_ff stays at rest (its joints move < 1e-6 rad in
# 50 ms), where the same run with the paper's Eq 7 u_ff moves at once (> 1e-4 rad).
# Prints "cli_uff_static: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_uff_static cli_ufs

expect 0 "" $S uff-static --help
grep -q "^usage: stance uff-static" "$T/out" && ok || bad "--help prints no usage"
expect 2 "-o FILE is required" $S uff-static
expect 2 "unknown option" $S uff-static -o "$T/u.txt" --bogus
expect 2 "expected a number in \[0, 1\]" $S uff-static -o "$T/u.txt" --min 2
expect 2 "is above --max" $S uff-static -o "$T/u.txt" --min 0.5 --max 0.2
expect 2 "needs a value" $S uff-static -o
expect 2 "expected a positive number" $S uff-static -o "$T/u.txt" --norm -1
expect 1 "below the least" $S uff-static -o "$T/u.txt" --norm 0.001
expect 0 "reference scale c" $S uff-static -o "$T/n.txt" --norm 2
grep -q "^# ||u_ff||^2 = 2.000000 " "$T/n.txt" && ok || bad "--norm 2 wrote $(grep '||u_ff||' "$T/n.txt")"
expect 1 "$T/nomodel" $S uff-static -o "$T/u.txt" --model "$T/nomodel"
expect 1 "$T/none.txt" $S uff-static -o "$T/u.txt" --near "$T/none.txt"
expect 1 "fall short by" $S uff-static -o "$T/u.txt" --max 0.011
expect 1 "minimum activation" $S uff-static -o "$T/u.txt" --max 0.005
[ ! -e "$T/u.txt" ] && ok || bad "a failed run wrote its output"
expect 1 "" $S uff-static -o "$T/nodir/u.txt"

# a solution, twice: the same bytes; 35 types; the report
expect 0 "joint residual" $S uff-static -o "$T/u.txt"
cp "$T/err" "$T/report"
$S uff-static -o "$T/u2.txt" 2>/dev/null
cmp -s "$T/u.txt" "$T/u2.txt" && ok || bad "two runs wrote different files"
n=$(grep -c "^uff " "$T/u.txt")
[ "$n" -eq 35 ] && ok || bad "$n uff lines, expected 35 (one per type)"
awk '/joint residual/ { for (i = 1; i < NF; i++) if ($i == "residual") v = $(i + 1) }
     END { exit !(v + 0 <= 1e-6) }' "$T/report" && ok || bad "joint residual above 1e-6: $(grep residual "$T/report")"
grep -q "^hip_flexion_r" "$T/report" && grep -q "^ankle_angle_l" "$T/report" && ok || bad "report lacks the joint rows"

# nearest to a balanced pattern: itself
$S uff-static -o "$T/u3.txt" --near "$T/u.txt" 2>/dev/null
awk 'FNR == 1 { f++ } /^uff / { v[f, $2] = $3; if (f == 1) n[$2] = 1 }
     END { for (k in n) { d = v[1, k] - v[2, k]; if (d < 0) d = -d; if (d > 1e-8) { print k, d; bad = 1 } } exit bad }' \
    "$T/u.txt" "$T/u3.txt" && ok || bad "--near a balanced u_ff moved it"

# end to end: zero gains, zero delay, 50 ms at rest
ctl() {  # ctl FILE UFF
    {
        echo "groups $(pwd)/params/controller/groups.txt"
        echo "uff_file $2"
        for g in lumbar_extensor lumbar_flexor hip_extensor hip_flexor knee_extensor knee_flexor \
                 ankle_extensor ankle_flexor subtalar_evertor subtalar_invertor biarticular; do
            echo "gain $g 0 0"
        done
        echo "delay_feedback 0"
        echo "delay_transmission 0"
    } > "$1"
}
# drift DIR: max over the joint angles of |q(end) - q(0)| in DIR/states.sto
drift() {
    awk -F '\t' 's == 0 { if ($0 == "endheader") s = 1; next }
        s == 1 { for (i = 2; i <= NF; i++) if ($i ~ /^\/jointset\/(hip|knee|ankle|subtalar|back)/ && $i ~ /value$/) c[i] = 1; s = 2; next }
        { for (i in c) { if (!(i in q0)) q0[i] = $i; d = $i - q0[i]; if (d < 0) d = -d; last[i] = d } }
        END { m = 0; for (i in last) if (last[i] > m) m = last[i]; printf "%.3g\n", m }' "$1/states.sto"
}
ctl "$T/c_bal.txt" "$T/u.txt"
ctl "$T/c_eq7.txt" "$(pwd)/params/uff/uff_p2.70_d2.70.txt"
$S simulate --controller "$T/c_bal.txt" --no-perturbation --duration 0.05 --output-dt 0.01 --out "$T/bal" --quiet >/dev/null 2>&1
$S simulate --controller "$T/c_eq7.txt" --no-perturbation --duration 0.05 --output-dt 0.01 --out "$T/eq7" --quiet >/dev/null 2>&1
db=$(drift "$T/bal"); de=$(drift "$T/eq7")
awk -v d="$db" 'BEGIN { exit !(d != "" && d + 0 < 1e-6) }' && ok || bad "balanced u_ff: joints drift $db rad in 50 ms"
awk -v d="$de" 'BEGIN { exit !(d != "" && d + 0 > 1e-4) }' && ok || bad "Eq 7 u_ff: joints drift only $de rad in 50 ms"

# the shipped balanced candidates are what the command makes of the Eq 7 ones, on the
# model they were made for (the study's: the 22 short tendons rigid)
R22=params/model/gait2392_70_rigid22
for f in params/uff/balanced/uff_p*.txt; do
    $S uff-static --model $R22 --near "params/uff/$(basename "$f")" -o "$T/b.txt" 2>/dev/null
    cmp -s "$T/b.txt" "$f" && ok || bad "$f is not reproduced"
done

# the knee-limit study's balanced u_ff is what the command makes of its Eq 7 candidate
K=params/study/knee_limit
if [ -f "$K/uff/uff_p3.00_d3.00_balanced.txt" ]; then
    $S uff-static --model $R22 --limits params/limits/demers2017.txt --posture params/posture/knee_limit.txt \
        --near "$K/uff/uff_p3.00_d3.00.txt" -o "$T/kb.txt" 2>/dev/null
    cmp -s "$T/kb.txt" "$K/uff/uff_p3.00_d3.00_balanced.txt" && ok || bad "$K/uff/uff_p3.00_d3.00_balanced.txt is not reproduced"
fi

cli_end
