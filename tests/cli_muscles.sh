#!/bin/sh
# CLI tests of `stance muscles` and `stance moment-arms` on the committed 70-muscle
# model: usage and exit codes, and values checked against independent computations —
# the moment arms about both knees and ankles add up to minus the central difference of
# the lengths `stance muscles` reports at q ± h; norm_fiber_length = fiber_length /
# optimal_fiber_length of muscles.txt; the tendon balances the fiber along it;
# l_MT = l_T + l_M cos(alpha); pennation reported in degrees; on the rigid-tendon model
# too, whose rigid tendons stay at their slack length and whose compliant muscles give
# the default model's numbers.
# Prints "cli_muscles: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
M=params/model/gait2392_70
cli_begin cli_muscles cli_mus
# the label line and data rows of a Storage file
body() { awk 's { print; next } $0 == "endheader" { s = 1 }' "$1"; }

"$S" muscles --help >"$T/o" 2>&1 && grep -q "usage: stance muscles" "$T/o" && ok || bad "muscles --help"
"$S" moment-arms --help >"$T/o" 2>&1 && grep -q "usage: stance moment-arms" "$T/o" && ok || bad "moment-arms --help"
"$S" muscles >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "muscles without MODEL_DIR: exit 2"
"$S" muscles $M --quantity bogus >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "unknown quantity: exit 2"
"$S" muscles $M --activation 2 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "activation 2: exit 2"
"$S" muscles /nonexistent >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "missing model: exit 1"
"$S" moment-arms $M no_such_coord >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "no_such_coord" "$T/o" && ok || bad "unknown coordinate: exit 1 naming it"
printf 'bad\nendheader\ntime knee_angle_r\n0 x\n' >"$T/bad.mot"
"$S" muscles $M "$T/bad.mot" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "bad.mot:4" "$T/o" && ok || bad "bad motion: exit 1 naming file:line"

# a three-row motion: both knees and ankles at q - h, q, q + h (radians), hip flexed
h=0.0001
printf 'central differences\ninDegrees=no\nendheader\ntime\tknee_angle_r\tankle_angle_r\thip_flexion_r\tknee_angle_l\tankle_angle_l\n0\t-0.3001\t0.0999\t0.2\t-0.3001\t0.0999\n1\t-0.3\t0.1\t0.2\t-0.3\t0.1\n2\t-0.2999\t0.1001\t0.2\t-0.2999\t0.1001\n' >"$T/fd.mot"
printf 'the middle row\ninDegrees=no\nendheader\ntime\tknee_angle_r\tankle_angle_r\thip_flexion_r\tknee_angle_l\tankle_angle_l\n1\t-0.3\t0.1\t0.2\t-0.3\t0.1\n' >"$T/mid.mot"
"$S" muscles $M "$T/fd.mot" >"$T/len.sto" 2>"$T/e" && ok || bad "muscles lengths: $(cat "$T/e")"
for c in knee_angle_r ankle_angle_r knee_angle_l ankle_angle_l; do
    "$S" moment-arms $M $c "$T/mid.mot" >"$T/r_$c.sto" 2>"$T/e" && ok || bad "moment-arms $c: $(cat "$T/e")"
done
# moving the four coordinates together by h, the length changes by -(sum of moment arms) h
n=$( { body "$T/len.sto"; echo; for c in knee_angle_r ankle_angle_r knee_angle_l ankle_angle_l; do body "$T/r_$c.sto"; echo; done; } | awk -v h=$h 'BEGIN { blk = 0 }
    /^$/ { blk++; row = 0; next }
    /^time/ { next }
    { row++; for (i = 2; i <= NF; i++) v[blk, row, i] = $i; nf = NF }
    END {
        worst = 0; n = 0
        for (i = 2; i <= nf; i++) {
            fd = -(v[0, 3, i] - v[0, 1, i]) / (2 * h)
            r = v[1, 1, i] + v[2, 1, i] + v[3, 1, i] + v[4, 1, i]
            d = fd - r; if (d < 0) d = -d
            if (d > worst) worst = d
            n++
        }
        printf "%d %.3g\n", n, worst
    }')
set -- $n
[ "$1" = 70 ] && ok || bad "expected 70 muscles, got $1"
awk -v w="$2" 'BEGIN { exit !(w < 1e-7) }' && ok || bad "moment arms vs -dL/dq central difference: worst $2 m"

# fiber quantities at equilibrium, activation 0.3, on the default model (all tendons
# compliant) and on the rigid-tendon one (22 rigid)
R22=params/model/gait2392_70_rigid22
for MM in $M $R22; do
tag=$(basename $MM)
Q="fiber_length norm_fiber_length tendon_length pennation tendon_force passive_fiber_force active_fiber_force length"
for q in $Q; do
    "$S" muscles $MM "$T/mid.mot" --quantity $q --activation 0.3 >"$T/$tag.$q.sto" 2>"$T/e" && ok || bad "$tag quantity $q: $(cat "$T/e")"
done
grep -q "inDegrees=yes" "$T/$tag.pennation.sto" && ok || bad "pennation table says inDegrees=yes"
r=$( { awk '$1 == "optimal_fiber_length" { print $2 }' $MM/muscles.txt; echo "--";
       for q in $Q; do body "$T/$tag.$q.sto" | tail -n 1; done; } | awk '
    $0 == "--" { part = 1; next }
    !part { lopt[++k] = $1; next }
    { row++; for (i = 2; i <= NF; i++) v[row, i - 1] = $i; nf = NF - 1 }
    END {
        pi = 3.14159265358979; wn = 0; wb = 0; wg = 0
        for (i = 1; i <= nf; i++) {
            lm = v[1, i]; ln = v[2, i]; lt = v[3, i]; pen = v[4, i] * pi / 180
            ft = v[5, i]; fp = v[6, i]; fa = v[7, i]; lmt = v[8, i]
            d = ln - lm / lopt[i]; if (d < 0) d = -d; if (d > wn) wn = d
            d = (fa + fp) * cos(pen) - ft; if (d < 0) d = -d; d /= (ft > 1 ? ft : 1); if (d > wb) wb = d
            d = lt + lm * cos(pen) - lmt; if (d < 0) d = -d; if (d > wg) wg = d
        }
        printf "%d %.3g %.3g %.3g\n", nf, wn, wb, wg
    }')
set -- $r
[ "$1" = 70 ] && ok || bad "$tag: 70 muscles in the fiber tables, got $1"
awk -v w="$2" 'BEGIN { exit !(w < 1e-12) }' && ok || bad "$tag: norm_fiber_length vs fiber_length/lopt: $2"
awk -v w="$3" 'BEGIN { exit !(w < 1e-7) }' && ok || bad "$tag: tendon force vs fiber force along the tendon: relative $3"
awk -v w="$4" 'BEGIN { exit !(w < 1e-9) }' && ok || bad "$tag: l_MT = l_T + l_M cos(alpha): $4 m"

done
# the rigid tendons are at their slack length; the compliant ones stretch. A compliant
# muscle has the same parameters in both folders, so the same numbers; a rigid one
# differs (its tendon does not stretch)
r=$( { awk 'NR == FNR { if ($1 == "muscle") n++; if ($1 == "tendon_slack_length") l[n] = $2; next }
            $1 == "tendon" { print l[++k], $3 }' $R22/muscles.txt $R22/tendons.txt; echo "--";
       body "$T/gait2392_70_rigid22.tendon_length.sto" | tail -n 1; echo "--";
       body "$T/gait2392_70.tendon_force.sto" | tail -n 1; body "$T/gait2392_70_rigid22.tendon_force.sto" | tail -n 1; } | awk '
    $0 == "--" { part++; next }
    part == 0 { lts[++k] = $1; kind[k] = $2; next }
    part == 1 { for (i = 2; i <= NF; i++) lt[i - 1] = $i; next }
    { row++; for (i = 2; i <= NF; i++) f[row, i - 1] = $i }
    END {
        nr = 0; bad = 0
        for (i = 1; i <= k; i++) {
            if (kind[i] == "rigid") { nr++; d = lt[i] - lts[i]; if (d < 0) d = -d; if (d > 1e-12 || f[1, i] == f[2, i]) bad++ }
            else if (f[1, i] != f[2, i] || lt[i] <= lts[i]) bad++
        }
        printf "%d %d\n", nr, bad
    }')
set -- $r
[ "$1" = 22 ] && [ "$2" = 0 ] && ok || bad "rigid22: $1 rigid tendons at their slack length, compliant ones as in gait2392_70 ($2 wrong)"
"$S" moment-arms $R22 knee_angle_r "$T/mid.mot" >"$T/r22_knee.sto" 2>"$T/e" && ok || bad "moment-arms on $R22: $(cat "$T/e")"
body "$T/r22_knee.sto" >"$T/r22b"; body "$T/r_knee_angle_r.sto" >"$T/r70b"
cmp -s "$T/r22b" "$T/r70b" && ok || bad "moment arms depend on the tendons"

# a locked coordinate gets the moment arm of the freed model (mtp: toe muscles only)
"$S" moment-arms $M mtp_angle_r >"$T/mtp.sto" 2>"$T/e" && ok || bad "moment-arms about locked mtp_angle_r"
nz=$(body "$T/mtp.sto" | tail -n 1 | awk '{ for (i = 2; i <= NF; i++) if ($i != 0) n++; print n + 0 }')
[ "$nz" -ge 2 ] && ok || bad "toe flexors/extensors have mtp moment arms (nonzero: $nz)"
"$S" muscles $M > /dev/full 2>"$T/e"; [ $? -eq 1 ] && ok || bad "write error detected"

cli_end
