#!/bin/sh
# What params/study/knee_limit/README.md states, re-simulated:
#  - the diagnosis: without a knee stop, at the straight-knee posture, 40 + 40 ms delays
#    and u_ff uff_p2.70_d2.70 with the zero-delay gains x 0.03 (feedback nearly off), the
#    knee hyperextends past 0.5 rad (about 30 deg) and the model falls within 1 s;
#  - the same controller with the DeMers 2017 stops (params/limits/demers2017.txt) and the
#    knee at the stop (params/posture/knee_limit.txt): the knee stays within its stop's
#    transition zone (below -5 + 10 deg) however the run ends;
#  - the uniform start gains stand at 270 deg without delay (J as the README says);
#  - direct_270/best.txt (40 + 40 ms) stands at 270 deg with its recorded J and falls at
#    271 deg: a fluke, as the README says;
#  - robust_270/best.txt (40 + 40 ms, --robust) stands at 270 deg, 271 deg and with the
#    tolerances halved, its recorded J the worst of the three; and, as the README says,
#    falls without the perturbation and with the onset moved to 0.51 s;
#  - ladder_n2.01_270's 20 + 20 ms rung (u_ff balanced by stance uff-static, --robust
#    --quiet-stance) stands in its four runs with the worst J recorded, and is still:
#    J_pos < 0.01 unperturbed, < 1 at 270 deg; it stands with the onset at 0.51 s too;
#  - the growth rates of the stability searches and the first 40 + 40 ms stance
#    (stab_40/perturb_40_n6.39), checked in its four runs and its rate.
# Prints "cli_knee_limit: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
K=params/study/knee_limit
# the world of the knee-limit study: its model (the 22 short tendons rigid), the stops,
# the knee at the stop
R22=params/model/gait2392_70_rigid22
LIM="--model $R22 --limits params/limits/demers2017.txt --posture params/posture/knee_limit.txt"
cli_begin cli_knee_limit cli_knee
field() { awk -v k="$1" '{ for (i = 1; i < NF; i++) if ($i == k) { print $(i + 1); exit } }' "$2"; }
# maxcol STO LABEL: the largest value of that column
maxcol() {
    awk -F '\t' -v L="$2" 's == 1 { for (i = 1; i <= NF; i++) if ($i == L) c = i; s = 2; next }
        s == 2 && c { if (n++ == 0 || $c + 0 > m) m = $c + 0 } $0 == "endheader" { s = 1 }
        END { if (!n) exit 1; printf "%.6f\n", m }' "$1"
}
# scaled SCALE UFF OUT: params/controller/default.txt with its gains x SCALE, the given
# u_ff file and 40 + 40 ms delays
scaled() {
    awk -v s="$1" -v uff="$2" -v dir="$PWD/params/controller" '
        $1 == "gain" { printf "gain %s %.9g %.9g\n", $2, $3 * s, $4 * s; next }
        $1 == "delay_feedback" { print "delay_feedback 0.04"; next }
        $1 == "delay_transmission" { print "delay_transmission 0.04"; next }
        $1 == "groups" { print "groups " dir "/" $2; next }
        $1 == "uff_file" { print "uff_file " uff; next }
        { print }' params/controller/default.txt >"$3"
}
KNEE=/jointset/knee_r/knee_angle_r/value

# ---- diagnosis: no stop, straight knee
scaled 0.03 "$PWD/params/uff/uff_p2.70_d2.70.txt" "$T/c003.txt"
"$S" simulate --quiet --model $R22 --controller "$T/c003.txt" --out "$T/free" >"$T/r" 2>"$T/e" && ok || bad "no stop: $(cat "$T/e")"
tf=$(field t_fall "$T/r"); kmax=$(maxcol "$T/free/states.sto" $KNEE)
awk -v t="$tf" -v k="$kmax" 'BEGIN { exit !(t < 1 && k > 0.5) }' && ok \
    || bad "without a stop the knee was expected to hyperextend past 0.5 rad and the model to fall within 1 s: t_fall $tf, max knee $kmax"

# ---- the same controller with the stops: the knee stays in the stop's zone
scaled 0.03 "$PWD/$K/uff/uff_p3.00_d3.00.txt" "$T/c003k.txt"
"$S" simulate --quiet --controller "$T/c003k.txt" $LIM --out "$T/stop" >"$T/r" 2>"$T/e" && ok || bad "stop: $(cat "$T/e")"
kmax=$(maxcol "$T/stop/states.sto" $KNEE)
awk -v k="$kmax" 'BEGIN { exit !(k < 5 * 3.14159265358979 / 180) }' && ok \
    || bad "with the -5 deg stop (10 deg transition) the knee went to $kmax rad"

# ---- the uniform start gains stand without delay: J 0.806
"$S" simulate --quiet --controller $K/template_uniform.txt $LIM >"$T/r" 2>"$T/e" && ok || bad "template: $(cat "$T/e")"
j=$(field j "$T/r")
[ "$(field stood "$T/r")" = 1 ] && awk -v j="$j" 'BEGIN { exit !(j > 0.805 && j < 0.807) }' && ok \
    || bad "the uniform template was expected to stand at zero delay with J 0.806: $(cat "$T/r")"

# ---- direct_270: stands at 270 deg with the recorded J, falls at 271 deg
B=$K/direct_270/best.txt
jrec=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' $B)
"$S" simulate --quiet --controller $B $LIM >"$T/r" 2>"$T/e" && ok || bad "direct_270: $(cat "$T/e")"
j=$(field j "$T/r")
[ "$(field stood "$T/r")" = 1 ] && awk -v a="$j" -v b="$jrec" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-6 * b) }' && ok \
    || bad "direct_270 at 270 deg: expected stood 1 and J $jrec: $(cat "$T/r")"
"$S" simulate --quiet --controller $B $LIM --direction 271 >"$T/r" 2>"$T/e"
[ "$(field stood "$T/r")" = 0 ] && ok || bad "direct_270 was expected to fall at 271 deg (a fluke): $(cat "$T/r")"

# ---- robust_270: the three runs of --robust stand, J = the worst of them; it falls
# unperturbed and with the onset 10 ms later
R=$K/robust_270/best.txt
jrec=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' $R)
"$S" simulate --quiet --controller $R $LIM >"$T/r1" 2>"$T/e" && ok || bad "robust_270: $(cat "$T/e")"
"$S" simulate --quiet --controller $R $LIM --direction 271 >"$T/r2" 2>&1
"$S" simulate --quiet --controller $R $LIM --rtol 5e-05 --atol 5e-06 >"$T/r3" 2>&1
st="$(field stood "$T/r1")$(field stood "$T/r2")$(field stood "$T/r3")"
jmax=$(for f in r1 r2 r3; do field j "$T/$f"; done | awk 'NR == 1 || $1 > m { m = $1 } END { print m }')
[ "$st" = 111 ] && awk -v a="$jmax" -v b="$jrec" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-6 * b) }' && ok \
    || bad "robust_270: expected to stand in all three runs with the worst J $jrec: stood $st, worst J $jmax"
"$S" simulate --quiet --controller $R $LIM --no-perturbation >"$T/r" 2>&1
"$S" simulate --quiet --controller $R $LIM --onset 0.51 >"$T/r4" 2>&1
[ "$(field stood "$T/r")$(field stood "$T/r4")" = 00 ] && ok \
    || bad "robust_270 was expected to fall unperturbed and with the onset at 0.51 s: $(cat "$T/r") | $(cat "$T/r4")"

# ---- ladder_n2.01_270, the 20 + 20 ms rung (balanced u_ff, --robust --quiet-stance):
# all four runs stand, J = the worst of them; a stance, not a swing: unperturbed the
# joints stay put (J_pos < 0.01 rad s over 5 s) and the translation costs J_pos < 1
# (robust_270's limit cycle: 8.4); and it stands with the onset 10 ms later
G=$K/ladder_n2.01_270/stage_3_tau0.02/best.txt
jrec=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' $G)
"$S" simulate --quiet --controller $G $LIM >"$T/g1" 2>"$T/e" && ok || bad "ladder 20 ms: $(cat "$T/e")"
"$S" simulate --quiet --controller $G $LIM --direction 271 >"$T/g2" 2>&1
"$S" simulate --quiet --controller $G $LIM --rtol 5e-05 --atol 5e-06 >"$T/g3" 2>&1
"$S" simulate --quiet --controller $G $LIM --no-perturbation >"$T/g4" 2>&1
"$S" simulate --quiet --controller $G $LIM --onset 0.51 >"$T/g5" 2>&1
st="$(field stood "$T/g1")$(field stood "$T/g2")$(field stood "$T/g3")$(field stood "$T/g4")$(field stood "$T/g5")"
jmax=$(for f in g1 g2 g3 g4; do field j "$T/$f"; done | awk 'NR == 1 || $1 > m { m = $1 } END { print m }')
[ "$st" = 11111 ] && awk -v a="$jmax" -v b="$jrec" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b != "" && d <= 1e-6 * b) }' && ok \
    || bad "ladder 20 ms: expected to stand in all five runs with the worst J of four $jrec: stood $st, worst J $jmax"
awk -v u="$(field j_pos "$T/g4")" -v p="$(field j_pos "$T/g1")" 'BEGIN { exit !(u != "" && u + 0 < 0.01 && p + 0 < 1) }' && ok \
    || bad "ladder 20 ms: J_pos unperturbed $(field j_pos "$T/g4") (< 0.01 expected), at 270 deg $(field j_pos "$T/g1") (< 1)"

# ---- growth rates (stance stability, 8 s): the 20 ms rung above is slowly
# unstable (0.5 < sigma < 1.5); the stability ladder's best (stab_ladder/m10s) is, at
# 20 ms, no worse (sigma < 1.2) and stands unperturbed still; the 30 ms controller of
# stab_ladder/perturb_30 stands at 270 deg (J = its record's J minus the stability
# penalty 100 sigma) and at 271 deg, but sigma > 2 (a limit cycle)
rate() { "$S" stability --quiet $LIM "$@" | awk '{ print $2 }'; }
rg=$(rate --controller $G)
awk -v r="$rg" 'BEGIN { exit !(r != "" && r > 0.5 && r < 1.5) }' && ok || bad "ladder 20 ms: growth rate $rg, expected 0.5 .. 1.5"
M=$K/stab_ladder/m10s/stage_1_tau0.02/best.txt
rm20=$(rate --controller $M --delay 0.02)
sed "s/^delay_feedback .*/delay_feedback 0.02/; s/^delay_transmission .*/delay_transmission 0.02/;
     s#^groups .*#groups $PWD/$(dirname $M)/groups.txt#" $M > "$T/m20.txt"
"$S" simulate --quiet $LIM --no-perturbation --controller "$T/m20.txt" >"$T/m1" 2>&1
awk -v r="$rm20" -v s="$(field stood "$T/m1")" -v p="$(field j_pos "$T/m1")" 'BEGIN { exit !(r != "" && r < 1.2 && s == 1 && p + 0 < 0.01) }' && ok \
    || bad "stab_ladder m10s at 20 ms: rate $rm20 (< 1.2), unperturbed $(cat "$T/m1")"
P=$K/stab_ladder/perturb_30/best.txt
rp=$(rate --controller $P)
jp=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' $P)
"$S" simulate --quiet --controller $P $LIM >"$T/p1" 2>&1
"$S" simulate --quiet --controller $P $LIM --direction 271 >"$T/p2" 2>&1
awk -v r="$rp" -v j="$jp" -v n="$(field j "$T/p1")" -v s="$(field stood "$T/p1")$(field stood "$T/p2")" \
    'BEGIN { d = j - (n + 100 * r); if (d < 0) d = -d; exit !(r != "" && r > 2 && s == "11" && d <= 1e-5 * j) }' && ok \
    || bad "perturb_30: rate $rp (> 2), J $jp = J $(field j "$T/p1") + 100 rate, stood at 270/271: $(field stood "$T/p1")$(field stood "$T/p2")"

# ---- the first 40 + 40 ms stance (stab_40/perturb_40_n6.39, found by
# optimize --stability 100 from stab_40/n6.39): it stands at 270 and 271 deg, with the
# tolerances halved and unperturbed (J_pos < 0.01 there); its recorded J is the 270 deg
# run's J plus 100 sigma, with sigma (a slow 2 Hz knee mode) in 0.5 .. 1.5
F=$K/stab_40/perturb_40_n6.39/best.txt
rf=$(rate --controller $F)
jf=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' $F)
"$S" simulate --quiet --controller $F $LIM >"$T/f1" 2>&1
"$S" simulate --quiet --controller $F $LIM --direction 271 >"$T/f2" 2>&1
"$S" simulate --quiet --controller $F $LIM --rtol 5e-5 --atol 5e-6 >"$T/f3" 2>&1
"$S" simulate --quiet --controller $F $LIM --no-perturbation >"$T/f4" 2>&1
awk -v r="$rf" -v j="$jf" -v n="$(field j "$T/f1")" -v s="$(field stood "$T/f1")$(field stood "$T/f2")$(field stood "$T/f3")$(field stood "$T/f4")" \
    -v q="$(field j_pos "$T/f4")" \
    'BEGIN { d = j - (n + 100 * r); if (d < 0) d = -d; exit !(r != "" && r > 0.5 && r < 1.5 && s == "1111" && q + 0 < 0.01 && d <= 1e-5 * j) }' && ok \
    || bad "40 ms stance: rate $rf (0.5 .. 1.5), J $jf = J $(field j "$T/f1") + 100 rate, stood 270/271/tol/unperturbed: $(field stood "$T/f1")$(field stood "$T/f2")$(field stood "$T/f3")$(field stood "$T/f4"), J_pos unperturbed $(field j_pos "$T/f4")"

cli_end
