#!/bin/sh
# CLI tests of `stance fk` and `stance fd`: usage and exit codes, error messages, write
# errors, and values checked against hand computations — on small models written here
# (a pendulum on a slider, a three-rotation joint) and on the committed
# params/model/gait2392_70. Run from anywhere; prints "cli_fk: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_fk cli_fk
G=-9.80665

# check DESCRIPTION COMMAND...: the command succeeds
check() { d=$1; shift; if "$@"; then ok; else bad "$d"; fi; }
# run STDOUT STDERR COMMAND...: runs it, status in $rc
run() { o=$1; e=$2; shift 2; "$@" >"$o" 2>"$e"; rc=$?; }
# near A B TOL: |A - B| <= TOL, both numbers
near() {
    awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN {
        n = "^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$"
        if (a !~ n || b !~ n) exit 1
        d = a - b; if (d < 0) d = -d; exit !(d <= t) }'
}
# val FILE LABEL ROW: the value of column LABEL in data row ROW (1-based) of a Storage file
val() {
    awk -F '\t' -v L="$2" -v R="$3" '
        s == 2 { if (++r == R) { print $c; exit } next }
        s == 1 { for (i = 1; i <= NF; i++) if ($i == L) c = i
                 if (!c) exit; s = 2; next }
        $0 == "endheader" { s = 1 }' "$1"
}
# nrows FILE: number of data rows of a Storage file
nrows() { awk 's == 2 && NF { n++ } s == 1 { s = 2 } $0 == "endheader" { s = 1 } END { print n + 0 }' "$1"; }
# checknear DESCRIPTION FILE LABEL ROW EXPECTED TOL
checknear() {
    v=$(val "$2" "$3" "$4")
    if near "$v" "$5" "$6"; then ok; else bad "$1: $3 row $4 = '$v', expected $5 (tol $6)"; fi
}
has() { grep -q -- "$2" "$1"; }
empty() { [ ! -s "$1" ]; }

if [ ! -x "$S" ]; then
    bad "$S not built (make bin/stance)"
    echo "cli_fk: $pass passed, $fail failed"
    exit 1
fi

# ---------------------------------------------------------------- small models
# pendulum: link1 (2 kg, com 0.5 m below its origin) on joint j1 = rotation theta about Z
# and a slide along X (default 0.1 m), pivot 1 m above the ground origin; link2 (1 kg, com
# 0.25 m below its origin) hangs 1 m below the pivot on joint j2 (phi about Z, locked at 0).
P=$T/pend
mkdir -p "$P"
cat >"$P/model.txt" <<'EOF'
# test model written by tests/cli_fk.sh
name pendulum
gravity 0 -9.80665 0
EOF
cat >"$P/bodies.txt" <<'EOF'
# test model written by tests/cli_fk.sh
body link1 2 0 -0.5 0 0.1 0.1 0.1 0 0 0
body link2 1 0 -0.25 0 0.1 0.1 0.1 0 0 0
EOF
cat >"$P/joints.txt" <<'EOF'
# test model written by tests/cli_fk.sh
joint j1 ground link1
parent_frame 0 1 0 0 0 0
child_frame 0 0 0 0 0 0
coordinate theta rotational 0 0 -3.2 3.2 free
coordinate slide translational 0.1 0 -5 5 free
axis rotation1 0 0 1 theta linear 1 0
axis rotation2 1 0 0 - constant 0
axis rotation3 0 1 0 - constant 0
axis translation1 1 0 0 slide linear 1 0
axis translation2 0 1 0 - constant 0
axis translation3 0 0 1 - constant 0
joint j2 link1 link2
parent_frame 0 -1 0 0 0 0
child_frame 0 0 0 0 0 0
coordinate phi rotational 0 0 -3.2 3.2 locked 0
axis rotation1 0 0 1 phi linear 1 0
axis rotation2 1 0 0 - constant 0
axis rotation3 0 1 0 - constant 0
axis translation1 1 0 0 - constant 0
axis translation2 0 1 0 - constant 0
axis translation3 0 0 1 - constant 0
EOF
printf '# test model written by tests/cli_fk.sh\n' >"$P/functions.txt"
printf '# test model written by tests/cli_fk.sh\n' >"$P/muscles.txt"
# the same with phi free
P2=$T/pend2
mkdir -p "$P2"
cp "$P"/*.txt "$P2"/
sed 's/locked 0$/free/' "$P/joints.txt" >"$P2/joints.txt"
# gimbal: one body on three successive rotations Z (a), X (b), Y (c): singular at b = 90 deg
P3=$T/gimbal
mkdir -p "$P3"
cp "$P/model.txt" "$P/functions.txt" "$P/muscles.txt" "$P3"/
cat >"$P3/bodies.txt" <<'EOF'
# test model written by tests/cli_fk.sh
body link1 2 0 -0.5 0 0.1 0.1 0.1 0 0 0
EOF
cat >"$P3/joints.txt" <<'EOF'
# test model written by tests/cli_fk.sh
joint j1 ground link1
parent_frame 0 1 0 0 0 0
child_frame 0 0 0 0 0 0
coordinate a rotational 0 0 -3.2 3.2 free
coordinate b rotational 0 0 -3.2 3.2 free
coordinate c rotational 0 0 -3.2 3.2 free
axis rotation1 0 0 1 a linear 1 0
axis rotation2 1 0 0 b linear 1 0
axis rotation3 0 1 0 c linear 1 0
axis translation1 1 0 0 - constant 0
axis translation2 0 1 0 - constant 0
axis translation3 0 0 1 - constant 0
EOF

printf 'm\ninDegrees=yes\nendheader\ntime\ttheta\tslide\tphi\tfoo\n0\t90\t0.25\t30\t7\n1\t90\t0.25\t30\t7\n' >"$T/p1.mot"

# ---------------------------------------------------------------- usage, exit codes
for cmd in fk fd; do
    run "$T/out" "$T/err" $S $cmd --help
    check "$cmd --help exits 0" [ "$rc" -eq 0 ]
    check "$cmd --help prints its usage on stdout" has "$T/out" "usage: stance $cmd"
    check "$cmd --help writes nothing on stderr" empty "$T/err"
    run "$T/out" "$T/err" $S $cmd "$P" --help
    check "$cmd ARG --help exits 0" [ "$rc" -eq 0 ]
    run "$T/out" "$T/err" $S $cmd
    check "$cmd without arguments exits 2" [ "$rc" -eq 2 ]
    check "$cmd without arguments: usage on stderr" has "$T/err" "usage: stance $cmd"
    check "$cmd without arguments: nothing on stdout" empty "$T/out"
    run "$T/out" "$T/err" $S $cmd "$P"
    check "$cmd with one argument exits 2" [ "$rc" -eq 2 ]
    run "$T/out" "$T/err" $S $cmd "$P" "$T/p1.mot" extra
    check "$cmd with three arguments exits 2" [ "$rc" -eq 2 ]
    run "$T/out" "$T/err" $S $cmd --frobnicate "$P" "$T/p1.mot"
    check "$cmd with an unknown option exits 2" [ "$rc" -eq 2 ]
    check "$cmd unknown option is named" has "$T/err" "frobnicate"
    run "$T/out" "$T/err" $S $cmd "$T/no_such_model" "$T/p1.mot"
    check "$cmd with a missing model exits 1" [ "$rc" -eq 1 ]
    check "$cmd missing model: message 'stance $cmd: '" has "$T/err" "^stance $cmd: "
    run "$T/out" "$T/err" $S $cmd "$P" "$T/no_such.mot"
    check "$cmd with a missing motion exits 1" [ "$rc" -eq 1 ]
    check "$cmd missing motion: the file is named" has "$T/err" "no_such.mot"
    printf 'm\nendheader\ntime theta\n0 1\n0.1 1 2\n' >"$T/bad.mot"
    run "$T/out" "$T/err" $S $cmd "$P" "$T/bad.mot"
    check "$cmd with a bad motion exits 1" [ "$rc" -eq 1 ]
    check "$cmd bad motion: FILE:LINE: in the message" has "$T/err" "bad.mot:5: "
    check "$cmd bad motion: nothing on stdout" empty "$T/out"
    if [ -w /dev/full ]; then
        $S $cmd "$P" "$T/p1.mot" >/dev/full 2>"$T/err"; rc=$?
        check "$cmd > /dev/full exits 1" [ "$rc" -eq 1 ]
        check "$cmd > /dev/full says so" has "$T/err" "stance $cmd: .*stdout"
        $S $cmd --help >/dev/full 2>"$T/err"; rc=$?
        check "$cmd --help > /dev/full exits 1" [ "$rc" -eq 1 ]
    fi
done

# ---------------------------------------------------------------- fk on the pendulum
# theta = 90 deg, slide = 0.25: pivot at (0.25, 1, 0); Rz(90) maps (x, y) to (-y, x), so
# link1 com = (0.25, 1) + (0.5, 0) = (0.75, 1); link2 origin = (0.25, 1) + (1, 0), its com
# (1.5, 1); whole body (2 * 0.75 + 1.5) / 3 = 1. phi is locked: its column is ignored.
run "$T/out" "$T/err" $S fk "$P" "$T/p1.mot"
check "fk pendulum exits 0" [ "$rc" -eq 0 ]
check "fk pendulum: 2 rows" [ "$(nrows "$T/out")" -eq 2 ]
check "fk: inDegrees=yes in the output header" has "$T/out" "^inDegrees=yes"
check "fk: the locked coordinate is mentioned on stderr" has "$T/err" "phi"
check "fk: ... once" [ "$(grep -c phi "$T/err")" -eq 1 ]
check "fk: labels" has "$T/out" "^time	ground_X	ground_Y	ground_Z	ground_Ox	ground_Oy	ground_Oz	link1_X	"
check "fk: last labels" has "$T/out" "link2_Oz	center_of_mass_X	center_of_mass_Y	center_of_mass_Z$"
for r in 1 2; do
    checknear "fk pendulum" "$T/out" link1_X $r 0.75 1e-12
    checknear "fk pendulum" "$T/out" link1_Y $r 1 1e-12
    checknear "fk pendulum" "$T/out" link1_Z $r 0 1e-12
    checknear "fk pendulum" "$T/out" link1_Ox $r 0 1e-9
    checknear "fk pendulum" "$T/out" link1_Oy $r 0 1e-9
    checknear "fk pendulum" "$T/out" link1_Oz $r 90 1e-9
    checknear "fk pendulum" "$T/out" link2_X $r 1.5 1e-12
    checknear "fk pendulum" "$T/out" link2_Y $r 1 1e-12
    checknear "fk pendulum" "$T/out" link2_Oz $r 90 1e-9
    checknear "fk pendulum" "$T/out" center_of_mass_X $r 1 1e-12
    checknear "fk pendulum" "$T/out" center_of_mass_Y $r 1 1e-12
    checknear "fk pendulum" "$T/out" ground_X $r 0 0
    checknear "fk pendulum" "$T/out" ground_Oz $r 0 0
done
checknear "fk pendulum: time copied" "$T/out" time 2 1 0

# radians, an OpenSim 4 state-path label, slide missing (default 0.1); phi free in pend2:
# row 1: theta = pi/2, phi = -pi/2: link2 is upright again, its com at (1.1, 1) + (0, -0.25)
# row 2: theta = 0: hanging straight, link1 com (0.1, 0.5)
printf 'm\ninDegrees=no\nendheader\ntime\t/jointset/j1/theta/value\t/jointset/j2/phi/value\tother\n0\t1.5707963267948966\t-1.5707963267948966\t1\n0.5\t0\t0\t1\n' >"$T/p2.mot"
run "$T/out" "$T/err" $S fk "$P2" "$T/p2.mot"
check "fk pend2 exits 0" [ "$rc" -eq 0 ]
check "fk pend2: no locked-coordinate message" empty "$T/err"
checknear "fk state path" "$T/out" link1_X 1 0.6 1e-12
checknear "fk state path" "$T/out" link1_Oz 1 90 1e-9
checknear "fk state path" "$T/out" link2_X 1 1.1 1e-12
checknear "fk state path" "$T/out" link2_Y 1 0.75 1e-12
checknear "fk state path" "$T/out" link2_Oz 1 0 1e-9
checknear "fk state path" "$T/out" link1_X 2 0.1 1e-12
checknear "fk state path" "$T/out" link1_Y 2 0.5 1e-12
checknear "fk state path" "$T/out" link2_Y 2 -0.25 1e-12
checknear "fk state path" "$T/out" center_of_mass_Y 2 0.25 1e-12

# ---------------------------------------------------------------- fd on the pendulum
# Lagrangian of (slide x, theta), link2 rigid: M = 3 kg, m l = 2 * 0.5 + 1 * 1.25 = 2.25,
# I about the pivot = 0.1 + 2 * 0.25 + 0.1 + 1 * 1.5625 = 2.2625:
#   3 x'' + 2.25 cos(th) th'' - 2.25 sin(th) th'^2 = F_x
#   2.25 cos(th) x'' + 2.2625 th'' = -2.25 g sin(th) + F_th
# th = 90 deg: th'' = (F_th - 2.25 g) / 2.2625, x'' = (F_x + 2.25 th'^2) / 3.
cat >"$T/s1.sto" <<'EOF'
pendulum states
inDegrees=yes
endheader
time	theta	theta_u	theta_force	slide	slide_u	phi	phi_u
0	0	0	0	0	0	10	10
0.1	90	0	0	0.3	0	10	10
0.2	90	0	22.06496250	0.3	0	10	10
0.3	90	114.59155902616465	0	0.3	0.7	10	10
EOF
run "$T/out" "$T/err" $S fd "$P" "$T/s1.sto"
check "fd pendulum exits 0" [ "$rc" -eq 0 ]
check "fd: labels" has "$T/out" "^time	theta_dudt	slide_dudt$"
check "fd: the locked coordinate is mentioned on stderr, once" [ "$(grep -c phi "$T/err")" -eq 1 ]
check "fd: 4 rows" [ "$(nrows "$T/out")" -eq 4 ]
th=$(awk 'BEGIN { printf "%.17g", -2.25 * 9.80665 / 2.2625 }')
checknear "fd hanging" "$T/out" theta_dudt 1 0 1e-12
checknear "fd hanging" "$T/out" slide_dudt 1 0 1e-12
checknear "fd horizontal" "$T/out" theta_dudt 2 "$th" 1e-10
checknear "fd horizontal" "$T/out" slide_dudt 2 0 1e-10
checknear "fd horizontal, force = weight moment" "$T/out" theta_dudt 3 0 1e-8
checknear "fd horizontal, force = weight moment" "$T/out" slide_dudt 3 0 1e-8
checknear "fd horizontal, spinning 2 rad/s" "$T/out" theta_dudt 4 "$th" 1e-10
checknear "fd horizontal, spinning 2 rad/s" "$T/out" slide_dudt 4 3 1e-10
checknear "fd: time copied" "$T/out" time 4 0.3 0

# radians, state paths for value and speed, a slide force: th = 90 deg, F_x = 6 -> x'' = 2
printf 's\nendheader\ntime\t/jointset/j1/theta/value\t/jointset/j1/theta/speed\tslide_force\n0\t1.5707963267948966\t0\t6\n' >"$T/s2.sto"
run "$T/out" "$T/err" $S fd "$P" "$T/s2.sto"
check "fd state paths exits 0" [ "$rc" -eq 0 ]
checknear "fd radians, state paths" "$T/out" theta_dudt 1 "$th" 1e-10
checknear "fd slide force" "$T/out" slide_dudt 1 2 1e-10

# a model folder's limits.txt acts in fd: a stop at +-30 deg (3 N m/deg above, 10 deg
# transition, 0.5 N m/(deg/s)) at theta = 90 deg is 60 deg deep, past the ramp, so its
# torque is -3 * 60 - 0.5 * theta_u(deg/s): fd with the stop equals fd without it given
# that torque as theta_force
mkdir -p "$T/pendlim" && cp "$P"/*.txt "$T/pendlim/"
printf 'limit stop theta -30 30 2 3 0.5 10\n' >"$T/pendlim/limits.txt"
printf 's\ninDegrees=yes\nendheader\ntime\ttheta\ttheta_u\tslide\tslide_u\n0\t90\t0\t0.3\t0\n1\t90\t114.59155902616465\t0.3\t0.7\n' >"$T/sl.sto"
printf 's\ninDegrees=yes\nendheader\ntime\ttheta\ttheta_u\ttheta_force\tslide\tslide_u\n0\t90\t0\t-180\t0.3\t0\n1\t90\t114.59155902616465\t-237.29577951308232\t0.3\t0.7\n' >"$T/sf.sto"
run "$T/out" "$T/err" $S fd "$T/pendlim" "$T/sl.sto"
check "fd with limits.txt exits 0" [ "$rc" -eq 0 ]
run "$T/out2" "$T/err" $S fd "$P" "$T/sf.sto"
for r in 1 2; do
    for c in theta_dudt slide_dudt; do
        v=$(awk -F '\t' -v r=$r -v L=$c 's == 1 { for (i = 1; i <= NF; i++) if ($i == L) k = i; s = 2; next } s == 2 && ++n == r { print $k } $0 == "endheader" { s = 1 }' "$T/out2")
        checknear "fd: the stop's torque, row $r" "$T/out" $c $r "$v" 1e-9
    done
done

# singular joint: b = 90 deg lines rotation3 up with rotation1
printf 's\ninDegrees=yes\nendheader\ntime\ta\tb\tc\n0\t0\t10\t0\n0.25\t0\t90\t0\n' >"$T/s3.sto"
run "$T/out" "$T/err" $S fd "$P3" "$T/s3.sto"
check "fd at a singular joint exits 1" [ "$rc" -eq 1 ]
check "fd singular joint: the time is named" has "$T/err" "time 0.25"
check "fd singular joint: nothing on stdout" empty "$T/out"

# ---------------------------------------------------------------- gait2392_70
M=params/model/gait2392_70
if [ ! -f "$M/joints.txt" ] || [ ! -f "$M/bodies.txt" ]; then
    bad "$M is missing: the gait2392_70 checks were not run"
else
    # defaults of the free coordinates (name value), masses (name mass), pelvis com
    awk '$1 == "coordinate" && $8 == "free" { print $2, $4 }' "$M/joints.txt" >"$T/free"
    awk '$1 == "body" { print $2, $3 }' "$M/bodies.txt" >"$T/mass"
    def() { awk -v n="$1" '$1 == n { print $2 }' "$T/free"; }
    pcom=$(awk '$1 == "body" && $2 == "pelvis" { print $4, $5, $6 }' "$M/bodies.txt")
    set -- $pcom; pcx=$1; pcy=$2; pcz=$3

    # the example motion
    run "$T/squat" "$T/err" $S fk "$M" params/motion/stand_and_squat.mot
    check "fk stand_and_squat exits 0" [ "$rc" -eq 0 ]
    check "fk stand_and_squat: 101 rows" [ "$(nrows "$T/squat")" -eq 101 ]
    check "fk stand_and_squat: nRows=101" has "$T/squat" "^nRows=101$"
    nb=$(wc -l <"$T/mass")
    check "fk stand_and_squat: 1 + 6 (bodies + ground) + 3 columns" \
        has "$T/squat" "^nColumns=$((1 + 6 * (nb + 1) + 3))$"
    # whole-body mass center = mass-weighted mean of the body columns, every row
    check "fk stand_and_squat: center_of_mass = sum m_b com_b / sum m_b (every row)" \
        awk -F '\t' -v mf="$T/mass" '
            BEGIN { while ((getline l < mf) > 0) { split(l, a, " "); m[a[1]] = a[2]; mt += a[2] } }
            s == 2 && NF { n++
                for (k = 0; k < 3; k++) {
                    x = 0
                    for (b in m) { if (!col[b "_" ax[k]]) bad++; x += m[b] * $(col[b "_" ax[k]]) }
                    x /= mt; d = x - $(col["center_of_mass_" ax[k]]); if (d < 0) d = -d
                    if (d > 1e-9) bad++
                } next }
            s == 1 { for (i = 1; i <= NF; i++) col[$i] = i; s = 2; next }
            $0 == "endheader" { s = 1; ax[0] = "X"; ax[1] = "Y"; ax[2] = "Z" }
            END { exit !(n == 101 && !bad) }' "$T/squat"

    # default pose; pure pelvis translation; pelvis_tilt 90 deg
    tx=$(def pelvis_tx); ty=$(def pelvis_ty); tz=$(def pelvis_tz)
    printf 'default and shifted\ninDegrees=yes\nendheader\ntime\n0\n' >"$T/g0.mot"
    printf 'shift\ninDegrees=yes\nendheader\ntime\tpelvis_tx\tpelvis_ty\tpelvis_tz\tpelvis_tilt\tpelvis_list\tpelvis_rotation\n0\t0.3\t1.2\t-0.4\t0\t0\t0\n' >"$T/g1.mot"
    printf 'tilt\ninDegrees=yes\nendheader\ntime\tpelvis_tilt\tpelvis_list\tpelvis_rotation\n0\t90\t0\t0\n' >"$T/g2.mot"
    run "$T/o0" "$T/err" $S fk "$M" "$T/g0.mot"
    check "fk gait2392 default pose exits 0" [ "$rc" -eq 0 ]
    checknear "gait2392 default pose" "$T/o0" pelvis_X 1 -0.0707 1e-12
    checknear "gait2392 default pose" "$T/o0" pelvis_Y 1 0.95 1e-12
    checknear "gait2392 default pose" "$T/o0" pelvis_Z 1 0 1e-12
    checknear "gait2392 default pose" "$T/o0" pelvis_Ox 1 0 1e-9
    checknear "gait2392 default pose" "$T/o0" pelvis_Oy 1 0 1e-9
    checknear "gait2392 default pose" "$T/o0" pelvis_Oz 1 0 1e-9
    run "$T/o1" "$T/err" $S fk "$M" "$T/g1.mot"
    check "fk gait2392 shifted exits 0" [ "$rc" -eq 0 ]
    dx=$(awk -v a="$tx" 'BEGIN { printf "%.17g", 0.3 - a }')
    dy=$(awk -v a="$ty" 'BEGIN { printf "%.17g", 1.2 - a }')
    dz=$(awk -v a="$tz" 'BEGIN { printf "%.17g", -0.4 - a }')
    # (assumes the default pelvis angles are 0, as in gait2392)
    check "pure pelvis translation shifts every body and the COM by exactly that, angles unchanged" \
        awk -F '\t' -v dx="$dx" -v dy="$dy" -v dz="$dz" '
            FNR == 1 { f++; s = 0 }
            s == 2 && NF { for (i = 2; i <= NF; i++) v[f, i] = $i; next }
            s == 1 { for (i = 1; i <= NF; i++) lab[i] = $i; nc = NF; s = 2; next }
            $0 == "endheader" { s = 1 }
            END {
                if (nc < 10) exit 1
                for (i = 2; i <= nc; i++) {
                    d = v[2, i] - v[1, i]; w = 0
                    if (lab[i] ~ /_X$/) w = dx; else if (lab[i] ~ /_Y$/) w = dy; else if (lab[i] ~ /_Z$/) w = dz
                    if (lab[i] ~ /^ground_/) w = 0
                    e = d - w; if (e < 0) e = -e
                    if (e > 1e-12) { print "shift: " lab[i] " moved " d " not " w > "/dev/stderr"; bad++ }
                }
                exit bad != 0 }' "$T/o0" "$T/o1"
    run "$T/o2" "$T/err" $S fk "$M" "$T/g2.mot"
    check "fk gait2392 tilt exits 0" [ "$rc" -eq 0 ]
    # Rz(90) (cx, cy, cz) = (-cy, cx, cz), about the pelvis origin (tx, ty, tz)
    checknear "pelvis_tilt 90" "$T/o2" pelvis_X 1 "$(awk -v a="$tx" -v c="$pcy" 'BEGIN { printf "%.17g", a - c }')" 1e-12
    checknear "pelvis_tilt 90" "$T/o2" pelvis_Y 1 "$(awk -v a="$ty" -v c="$pcx" 'BEGIN { printf "%.17g", a + c }')" 1e-12
    checknear "pelvis_tilt 90" "$T/o2" pelvis_Z 1 "$(awk -v a="$tz" -v c="$pcz" 'BEGIN { printf "%.17g", a + c }')" 1e-12
    checknear "pelvis_tilt 90 (0.95 - 0.0707)" "$T/o2" pelvis_Y 1 0.8793 1e-12
    checknear "pelvis_tilt 90" "$T/o2" pelvis_Oz 1 90 1e-9
    checknear "pelvis_tilt 90" "$T/o2" pelvis_Ox 1 0 1e-9
    checknear "pelvis_tilt 90" "$T/o2" pelvis_Oy 1 0 1e-9

    # fd: default pose, zero speeds, no force: the whole body falls freely, every joint
    # acceleration 0 and pelvis_ty_dudt = g
    run "$T/f0" "$T/err" $S fd "$M" "$T/g0.mot"
    check "fd gait2392 default pose exits 0" [ "$rc" -eq 0 ]
    checknear "fd free fall" "$T/f0" pelvis_ty_dudt 1 "$G" 1e-9
    check "fd free fall: every other acceleration 0" \
        awk -F '\t' '
            s == 2 && NF { for (i = 2; i <= NF; i++) if (lab[i] != "pelvis_ty_dudt") {
                               x = $i < 0 ? -$i : $i; if (x > 1e-9) { print lab[i] " = " $i > "/dev/stderr"; bad++ } }
                           n++; next }
            s == 1 { for (i = 1; i <= NF; i++) lab[i] = $i; nc = NF; s = 2; next }
            $0 == "endheader" { s = 1 }
            END { exit !(n == 1 && nc > 10 && !bad) }' "$T/f0"

    # fd + fk: the mass-center acceleration at zero speed is J_com qdd, measured as
    # (com(q0 + e qdd) - com(q0 - e qdd)) / 2e. No force: (0, g, 0). With pelvis_ty_force
    # = M |g| the net external force is 0, so it is (0, 0, 0) whatever the joints do.
    mt=$(awk '{ s += $2 } END { printf "%.17g", s }' "$T/mass")
    fy=$(awk -v m="$mt" 'BEGIN { printf "%.17g", m * 9.80665 }')
    printf 'lift\nendheader\ntime\tpelvis_ty_force\n0\t%s\n' "$fy" >"$T/g3.sto"
    run "$T/f3" "$T/err" $S fd "$M" "$T/g3.sto"
    check "fd gait2392 with pelvis_ty_force exits 0" [ "$rc" -eq 0 ]
    for case in f0:"$G" f3:0; do
        f=${case%%:*}; ay=${case#*:}
        # build the two-row motion (radians) from the defaults and the accelerations
        awk -F '\t' -v ff="$T/free" -v e=1e-6 '
            BEGIN { while ((getline l < ff) > 0) { split(l, a, " "); nq++; nm[nq] = a[1]; q0[nq] = a[2] } }
            s == 2 && NF { for (i = 2; i <= NF; i++) { n = lab[i]; sub(/_dudt$/, "", n); acc[n] = $i } next }
            s == 1 { for (i = 1; i <= NF; i++) lab[i] = $i; s = 2; next }
            $0 == "endheader" { s = 1 }
            END {
                printf "fd check\ninDegrees=no\nendheader\ntime"
                for (k = 1; k <= nq; k++) printf "\t%s", nm[k]
                for (r = -1; r <= 1; r += 2) {
                    printf "\n%d", (r + 1) / 2
                    for (k = 1; k <= nq; k++) printf "\t%.17g", q0[k] + r * e * acc[nm[k]]
                }
                printf "\n" }' "$T/$f" >"$T/$f.mot"
        run "$T/$f.fk" "$T/err" $S fk "$M" "$T/$f.mot"
        check "fk of the $f perturbation exits 0" [ "$rc" -eq 0 ]
        for ax in X Y Z; do
            a=$(awk -v p="$(val "$T/$f.fk" center_of_mass_$ax 1)" -v q="$(val "$T/$f.fk" center_of_mass_$ax 2)" \
                'BEGIN { printf "%.17g", (q - p) / 2e-6 }')
            w=0; [ $ax = Y ] && w=$ay
            if near "$a" "$w" 1e-5; then ok; else bad "COM acceleration $ax ($f) = $a, expected $w"; fi
        done
    done

    # singular pelvis: pelvis_list = 90 deg
    printf 's\ninDegrees=yes\nendheader\ntime\tpelvis_list\n0\t0\n0.5\t90\n' >"$T/g4.sto"
    run "$T/out" "$T/err" $S fd "$M" "$T/g4.sto"
    check "fd gait2392 pelvis_list 90 (singular) exits 1" [ "$rc" -eq 1 ]
    check "fd gait2392 singular: the time is named" has "$T/err" "time 0.5"
fi

cli_end
