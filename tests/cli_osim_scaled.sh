#!/bin/sh
# CLI tests on a model written by OpenSim's Scale tool (gait2392_subject01_scaled.osim,
# its joint translations MultiplierFunctions of the parent segment's scale factor):
# `stance import` reads it, and fk, fd, muscles and moment-arms work on the folder,
# checked against values computed here: at the all-zero pose the tibia sits below the
# femur by 1.14724 times the unscaled knee translation (the unscaled model imported
# beside it), fd of a hanging pose gives the free fall of the pelvis, and the moment
# arm of vas_med_r about the knee is -dL/dq by central differences of `muscles`
# lengths. Skipped when ../shared/ref is absent. Prints "cli_osim_scaled: N passed, N
# failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
REFD=../shared/ref/opensim-models
cli_begin cli_osim_scaled
if [ ! -f "$REFD/gait2392_subject01_scaled.osim" ]; then
    echo "cli_osim_scaled: $REFD absent, skipped"; cli_end; exit
fi

# check DESCRIPTION COMMAND...: the command succeeds
check() { d=$1; shift; if "$@"; then ok; else bad "$d"; fi; }
# col FILE NAME ROW: the value of column NAME in data row ROW (1-based) of a Storage file
col() {
    awk -F'\t' -v name="$2" -v row="$3" '
        s == 2 && NF { n++; if (n == row) { print $c; exit } }
        s == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i; s = 2 }
        $0 == "endheader" { s = 1 }' "$1"
}
# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

expect 0 "" "$S" import "$REFD/gait2392_subject01_scaled.osim" -o "$T/scaled"
check "import names what it read" grep -q "12 bodies, 23 coordinates (23 free), 92 muscles" "$T/out" "$T/err"
expect 0 "" "$S" import "$REFD/gait2392_millard2012muscle.osim" -o "$T/unscaled"

# a motion with every coordinate at 0
names=$(awk '$1 == "coordinate" { printf "\t%s", $2 }' "$T/scaled/joints.txt")
zeros=$(awk '$1 == "coordinate" { printf "\t0" }' "$T/scaled/joints.txt")
printf 'zero\ninDegrees=no\nendheader\ntime%s\n0%s\n' "$names" "$zeros" >"$T/zero.mot"
expect 0 "" "$S" fk "$T/scaled" "$T/zero.mot"
cp "$T/out" "$T/fk_scaled"
expect 0 "" "$S" fk "$T/unscaled" "$T/zero.mot"
cp "$T/out" "$T/fk_unscaled"
# fk reports mass centres (OpenSim's BodyKinematics): at the zero pose every rotation is
# the identity, so a body's origin is its row less its mass centre (bodies.txt)
# origin_y DIR FKFILE BODY
origin_y() {
    awk -v b="$3" -v y="$(col "$2" "$3_Y" 1)" '$1 == "body" && $2 == b { printf "%.17g", y - $5 }' "$1/bodies.txt"
}
ds=$(awk -v a="$(origin_y "$T/scaled" "$T/fk_scaled" tibia_r)" -v b="$(origin_y "$T/scaled" "$T/fk_scaled" femur_r)" \
    'BEGIN { printf "%.17g", a - b }')
du=$(awk -v a="$(origin_y "$T/unscaled" "$T/fk_unscaled" tibia_r)" -v b="$(origin_y "$T/unscaled" "$T/fk_unscaled" femur_r)" \
    'BEGIN { printf "%.17g", 1.14724 * (a - b) }')
check "fk: tibia below femur = 1.14724 x unscaled ($ds vs $du)" near "$ds" "$du" 1e-12
check "fk: the knee translation is there (about -0.454 m)" near "$ds" -0.4542 1e-3

# fd at the zero pose at rest: the pelvis falls freely (no muscles, no contact)
printf 'rest\ninDegrees=no\nendheader\ntime%s\n0%s\n' "$names" "$zeros" >"$T/rest.sto"
expect 0 "" "$S" fd "$T/scaled" "$T/rest.sto"
check "fd: pelvis_ty'' = -g" near "$(col "$T/out" pelvis_ty_dudt 1)" -9.80665 1e-9
check "fd: knee at rest stays (|knee''| small)" near "$(col "$T/out" knee_angle_r_dudt 1)" 0 1e-6

# moment arm of vas_med_r about knee_angle_r at -0.5 rad against -dL/dq
h=1e-5
printf 'p\ninDegrees=no\nendheader\ntime\tknee_angle_r\n0\t-0.5\n1\t%s\n2\t%s\n' \
    "$(awk -v h=$h 'BEGIN { printf "%.17g", -0.5 + h }')" "$(awk -v h=$h 'BEGIN { printf "%.17g", -0.5 - h }')" >"$T/knee.mot"
expect 0 "" "$S" muscles "$T/scaled" "$T/knee.mot"
cp "$T/out" "$T/len"
check "muscles: 92 muscles" [ "$(awk '$0 == "endheader" { getline; print NF - 1; exit }' "$T/len")" -eq 92 ]
fdma=$(awk -v p="$(col "$T/len" vas_med_r 2)" -v m="$(col "$T/len" vas_med_r 3)" -v h=$h 'BEGIN { printf "%.17g", -(p - m) / (2 * h) }')
expect 0 "" "$S" moment-arms "$T/scaled" knee_angle_r "$T/knee.mot"
ma=$(col "$T/out" vas_med_r 1)
check "moment-arms: vas_med_r $ma vs -dL/dq $fdma" near "$ma" "$fdma" 1e-8
check "moment-arms: a knee extensor's arm is 2 to 7 cm" awk -v a="$ma" 'BEGIN { exit !(a > 0.02 && a < 0.07) }'
cli_end
