#!/bin/sh
# CLI tests of a model folder with muscles over wrap ellipsoids (hybrid, midpoint and
# axial planes, a quadrant): `stance muscles` and `stance moment-arms` run on it, the
# moment arms about the shoulder coordinates equal minus the central difference of the
# lengths `stance muscles` reports at q +- h, and `export-osim` then `import` give back
# the same wraps.txt and muscles.txt.
# Prints "cli_ellipsoid: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_ellipsoid cli_ell
body() { awk 's { print; next } $0 == "endheader" { s = 1 }' "$1"; }

M=$T/m
mkdir "$M" || exit 2
printf 'name elltest\ngravity 0 -9.80665 0\n' >"$M/model.txt"
printf 'body thorax 20 0 0.2 0 0.5 0.3 0.5 0 0 0\nbody arm 2 0 -0.15 0 0.02 0.004 0.02 0 0 0\n' >"$M/bodies.txt"
cat >"$M/joints.txt" <<'EOF'
joint chest ground thorax
parent_frame 0 1 0 0 0 0
child_frame 0 0 0 0 0 0
coordinate lean rotational 0 0 -1 1 free
axis rotation1 1 0 0 lean linear 1 0
axis rotation2 0 1 0 - constant 0
axis rotation3 0 0 1 - constant 0
axis translation1 1 0 0 - constant 0
axis translation2 0 1 0 - constant 0
axis translation3 0 0 1 - constant 0

joint shoulder thorax arm
parent_frame 0.05 0.35 0.18 0 0 0
child_frame 0 0 0 0 0 0
coordinate sh_flex rotational 0 0 -2 2 free
coordinate sh_abd rotational 0 0 -2 2 free
coordinate sh_rot rotational 0 0 -2 2 free
axis rotation1 0 0 1 sh_flex linear 1 0
axis rotation2 1 0 0 sh_abd linear 1 0
axis rotation3 0 1 0 sh_rot linear 1 0
axis translation1 1 0 0 - constant 0
axis translation2 0 1 0 - constant 0
axis translation3 0 0 1 - constant 0
EOF
printf 'ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all 0.09 0.2 0.12\nellipsoid headell arm 0 0 0 0.2 0 0 +x 0.03 0.05 0.035\n' >"$M/wraps.txt"
core='max_isometric_force 1000
optimal_fiber_length 0.1
tendon_slack_length 0.2
pennation_angle_at_optimal 0
max_contraction_velocity 10'
{
    printf 'muscle pec millard2012\n%s\npoint thorax 0.02 -0.05 -0.2\npoint arm 0.015 -0.08 0.005\nwrap chestell -1 -1\n\n' "$core"
    printf 'muscle lat millard2012\n%s\npoint thorax -0.03 0.0 -0.22\npoint arm -0.01 -0.06 0.0\nwrap chestell -1 -1 midpoint\n\n' "$core"
    printf 'muscle delt millard2012\n%s\npoint thorax 0.06 0.42 0.23\npoint arm 0.045 -0.1 0.01\nwrap headell -1 -1 axial\n' "$core"
} >"$M/muscles.txt"

# three rows: the shoulder's three coordinates at q - h, q, q + h together
h=0.0001
# (a pose where all three muscles wrap)
printf 'central differences\ninDegrees=no\nendheader\ntime\tsh_flex\tsh_abd\tsh_rot\n0\t-0.6001\t0.3999\t-0.1001\n1\t-0.6\t0.4\t-0.1\n2\t-0.5999\t0.4001\t-0.0999\n' >"$T/fd.mot"
printf 'the middle row\ninDegrees=no\nendheader\ntime\tsh_flex\tsh_abd\tsh_rot\n1\t-0.6\t0.4\t-0.1\n' >"$T/mid.mot"
"$S" muscles "$M" "$T/fd.mot" >"$T/len.sto" 2>"$T/e" && ok || bad "muscles: $(cat "$T/e")"
for c in sh_flex sh_abd sh_rot; do
    "$S" moment-arms "$M" $c "$T/mid.mot" >"$T/r_$c.sto" 2>"$T/e" && ok || bad "moment-arms $c: $(cat "$T/e")"
done
# moving the three coordinates together by h, each length changes by -(sum of moment arms) h
n=$( { body "$T/len.sto"; echo; for c in sh_flex sh_abd sh_rot; do body "$T/r_$c.sto"; echo; done; } | awk -v h=$h 'BEGIN { blk = 0 }
    /^$/ { blk++; row = 0; next }
    /^time/ { next }
    { row++; for (i = 2; i <= NF; i++) v[blk, row, i] = $i; nf = NF }
    END {
        good = 0
        for (i = 2; i <= nf; i++) {
            fd = -(v[0, 3, i] - v[0, 1, i]) / (2 * h)
            r = v[1, 1, i] + v[2, 1, i] + v[3, 1, i]
            d = fd - r; if (d < 0) d = -d
            if (d < 1e-7 && r != 0) good++
            else printf "muscle %d: moment arms %.12g vs difference %.12g\n", i - 1, r, fd > "/dev/stderr"
        }
        print good
    }')
[ "$n" = 3 ] && ok || bad "moment arms vs central differences of the lengths: $n of 3"

# the folder out as an .osim and back: the same wrap surfaces and path wraps
"$S" export-osim "$M" -o "$T/m.osim" --no-floor --no-contact >"$T/o" 2>&1 && ok || bad "export-osim: $(cat "$T/o")"
grep -q '<WrapEllipsoid name="headell">' "$T/m.osim" && grep -q '<method>axial</method>' "$T/m.osim" && ok \
    || bad "export-osim: no WrapEllipsoid or method"
"$S" import "$T/m.osim" -o "$T/back" >"$T/o" 2>&1 && ok || bad "import: $(cat "$T/o")"
for c in sh_flex sh_abd sh_rot; do
    "$S" moment-arms "$T/back" $c "$T/mid.mot" >"$T/b_$c.sto" 2>"$T/e" && cmp -s "$T/r_$c.sto" "$T/b_$c.sto" && ok \
        || bad "moment arms about $c differ after export-osim and import"
done
grep -q '^ellipsoid headell arm 0 0 0 0.2 0 0 +x 0.03 0.05 0.035$' "$T/back/wraps.txt" && ok || bad "wraps.txt after import"
grep -q '^wrap chestell -1 -1 midpoint$' "$T/back/muscles.txt" && grep -q '^wrap headell -1 -1 axial$' "$T/back/muscles.txt" \
    && grep -q '^wrap chestell -1 -1$' "$T/back/muscles.txt" && ok || bad "muscles.txt methods after import"

cli_end
