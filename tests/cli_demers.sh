#!/bin/sh
# CLI tests of `stance import` on what an OpenSim model may hold that stance skips or
# keeps with a note: a body whose inertia violates the triangle inequality (kept;
# forward dynamics against the closed form of a pendulum), and DeMers, Hicks & Delp
# 2017, a real OpenSim 3 file (../shared/ref, skipped when absent, as cli_import.sh
# does): imported with its three bushings (their lines in bushings.txt, the numbers of
# the file), the same folder with --skip-forces (nothing left to drop), one note per
# skipped controller, contact force and contact geometry, the counts of bodies,
# coordinates (free ones too) and muscles those of the file (counted here from its
# XML), fk, fd (the bushings aside a free fall; with them finite, and not one) and
# muscles on the folder. Prints "cli_demers: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
REF=../shared/ref/DeMers2017_optimized_level_landing_model_with_stretch_controllers.osim
cli_begin cli_demers

# grepf DESCRIPTION PATTERN FILE (fixed string)
grepf() { if grep -qF -- "$2" "$3"; then ok; else bad "$1: '$2' not in $3: $(head -c 300 "$3")"; fi; }
# near DESCRIPTION GOT WANT TOL
near() {
    if awk -v g="$2" -v w="$3" -v t="$4" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(d <= t) }'; then ok
    else bad "$1: $2, expected $3 (within $4)"; fi
}

# ---- a pendulum whose rod has Ixx + Iyy < Izz: kept, and qdd = (tau - m g d sin q) / (Izz + m d^2)
cat >"$T/p.osim" <<'EOF'
<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="flat rod">
  <gravity>0 -9.80665 0</gravity>
  <BodySet><objects>
    <Body name="rod"><mass>2</mass><mass_center>0 -0.5 0</mass_center><inertia>0.01 0.02 0.1 0 0 0</inertia></Body>
  </objects></BodySet>
  <JointSet><objects>
    <CustomJoint name="pin">
      <socket_parent_frame>/ground</socket_parent_frame>
      <socket_child_frame>/bodyset/rod</socket_child_frame>
      <coordinates><Coordinate name="swing"><range>-3 3</range></Coordinate></coordinates>
      <SpatialTransform>
        <TransformAxis name="rotation1"><coordinates>swing</coordinates><axis>0 0 1</axis></TransformAxis>
        <TransformAxis name="rotation2"><axis>1 0 0</axis></TransformAxis>
        <TransformAxis name="rotation3"><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation1"><axis>1 0 0</axis></TransformAxis>
        <TransformAxis name="translation2"><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation3"><axis>0 0 1</axis></TransformAxis>
      </SpatialTransform>
    </CustomJoint>
  </objects></JointSet>
</Model>
</OpenSimDocument>
EOF
expect 0 "" "$S" import "$T/p.osim" -o "$T/p"
grepf "inertia note" "stance import: note: $T/p.osim:6: body 'rod': inertia 0.01 0.02 0.1 0 0 0 (xx yy zz xy xz yz): its principal moments violate the triangle inequality; kept as OpenSim keeps it" "$T/err"
grepf "name note" "stance import: note: $T/p.osim:3: model name 'flat rod' imported as 'flat_rod'" "$T/err"
grepf "inertia kept" "body rod 2 0 -0.5 0 0.01 0.02 0.1 0 0 0" "$T/p/bodies.txt"
printf 'pendulum\nversion=1\nnRows=3\nnColumns=4\ninDegrees=no\nendheader\ntime\tswing\tswing_u\tswing_force\n0\t0\t0\t1.2\n1\t0.3\t2\t0\n2\t-1.1\t-1\t0.5\n' >"$T/p.sto"
expect 0 "" "$S" fd "$T/p" "$T/p.sto"
i=0
for row in "0 1.2" "0.3 0" "-1.1 0.5"; do
    set -- $row
    want=$(awk -v q="$1" -v tau="$2" 'BEGIN { printf "%.17g", (tau - 2 * 9.80665 * 0.5 * sin(q)) / (0.1 + 2 * 0.25) }')
    got=$(awk -v r=$((i + 1)) '/^endheader/ { h = NR } h && NR == h + 1 + r { print $2 }' "$T/out")
    near "fd of the flat rod at swing $1, force $2" "$got" "$want" 1e-12
    i=$((i + 1))
done

# ---- DeMers 2017 as shipped
if [ ! -f "$REF" ]; then
    echo "cli_demers: $REF absent: the DeMers 2017 checks skipped"
    cli_end; exit $?
fi
B=$(basename "$REF")
line() { grep -n -F -- "$1" "$REF" | head -1 | cut -d: -f1; }

# imported as shipped, its bushings read: BushingForce (pelvis-torso) and the two
# ExpressionBasedBushingForces (tibia-calcn), with the numbers and strings of the file
expect 0 "" "$S" import "$REF" -o "$T/d0"
grep -q Bushing "$T/err" && bad "a note names a bushing: $(grep Bushing "$T/err")" || ok
cat >"$T/bush_want" <<'EOF'
bushing BackBushing linear
frame1 pelvis -0.1007 0.0815 0 0 0 0
frame2 torso 0 0 0 0 0 0
stiffness 50 50 10 0 0 0
damping 1 1 0 0 0 0
bushing cubic_ankle_bushing_r expression
frame1 tibia_r 0 -0.43 0 0 0 0
frame2 calcn_r 0.04877 0.04195 -0.00792 0 0 0
damping 0 0 0 0 0 0
expression Mx 9.52095038*theta_x-29.57608094*theta_x^2+169.01588105*theta_x^3
expression My 3.61796125*theta_y-10.1612135*theta_y^2+64.5279144*theta_y^3
expression Mz 5.98187224*theta_z+15.74951827*theta_z^2+33.6780792*theta_z^3
expression Fx 0.0
expression Fy 0.0
expression Fz 0.0
bushing cubic_ankle_bushing_l expression
frame1 tibia_l 0 -0.43 0 0 0 0
frame2 calcn_l 0.04877 0.04195 0.00792 0 0 0
damping 0 0 0 0 0 0
expression Mx 9.52095038*theta_x+29.57608094*theta_x^2+169.01588105*theta_x^3
expression My 3.61796125*theta_y+10.1612135*theta_y^2+64.5279144*theta_y^3
expression Mz 5.98187224*theta_z+15.74951827*theta_z^2+33.6780792*theta_z^3
expression Fx 0.0
expression Fy 0.0
expression Fz 0.0
EOF
grep -v '^#' "$T/d0/bushings.txt" >"$T/bush_got"
cmp -s "$T/bush_got" "$T/bush_want" && ok || bad "bushings.txt: $(diff "$T/bush_want" "$T/bush_got" | head -20)"
# the expressions as the file writes them (white space aside), each on its line
for e in Mx My Mz Fx; do
    fe=$(awk -v t="<${e}_expression>" 'index($0, t) { v = $0; gsub(/<[^>]*>|[ \t]/, "", v); print v; exit }' "$REF")
    grep -qxF "expression $e $fe" "$T/d0/bushings.txt" && ok || bad "expression $e: '$fe' not in bushings.txt"
done

expect 0 "" "$S" import "$REF" -o "$T/d" --skip-forces
cp "$T/err" "$T/notes"
cp "$T/out" "$T/summary"
n=0
for c in rightHipStretchController rightKneeStretchController rightPlantarFlexorStretchController \
         rightDorsiflexorStretchController OtherStretchController; do
    grepf "controller note $c" "stance import: note: $REF:$(line "<MuscleFiberStretchController name=\"$c\">"): <MuscleFiberStretchController name=\"$c\"> skipped: stance's controller drives the muscles" "$T/notes"
    n=$((n + 1))
done
grepf "contact force note" "stance import: note: $REF:$(line '<ElasticFoundationForce name="foot_floor_r">'): <ElasticFoundationForce name=\"foot_floor_r\"> skipped: stance's foot contact comes from a contact folder (params/contact, --contact)" "$T/notes"
n=$((n + 1))
for g in $(awk '/<ContactGeometrySet>/ { on = 1 } /<\/ContactGeometrySet>/ { on = 0 }
                on && /<Contact[A-Za-z]* name=/ { sub(/^[ \t]*</, ""); sub(/>.*/, ""); sub(/ name=/, ":"); print }' "$REF"); do
    ty=${g%%:*}; nm=${g#*:}
    grepf "contact geometry note $nm" "$REF:$(line "<$ty name=$nm>"): <$ty name=$nm> skipped: stance's foot contact comes from a contact folder" "$T/notes"
    n=$((n + 1))
done
for b in toes_r toes_l; do
    vals=$(awk -v b="<Body name=\"$b\">" 'index($0, b) { on = 1 }
        on && /<inertia_(xx|yy|zz|xy|xz|yz)>/ { v = $0; gsub(/<[^>]*>|[ \t]/, "", v); s = s " " v; if (++k == 6) { print s; exit } }' "$REF")
    grepf "inertia note $b" "body '$b': inertia $(echo "$vals" | awk '{ for (i = 1; i <= 6; i++) printf("%s%.15g", (i > 1 ? " " : ""), $i) }') (xx yy zz xy xz yz): its principal moments violate the triangle inequality; kept as OpenSim keeps it" "$T/notes"
    n=$((n + 1))
done
grepf "name note" "$REF:3: model name 'Optimized strech control for level landing' imported as 'Optimized_strech_control_for_level_landing'" "$T/notes"
n=$((n + 1))
got=$(grep -c '^stance import: note: ' "$T/notes")
[ "$got" -eq "$n" ] && ok || bad "$got notes, expected $n: $(cat "$T/notes")"
grepf "the source line names --skip-forces" "# source: $B (OpenSim) via stance import --skip-forces" "$T/d/model.txt"
for f in bodies.txt joints.txt functions.txt muscles.txt limits.txt bushings.txt; do
    [ "$(grep -v '^# source' "$T/d/$f")" = "$(grep -v '^# source' "$T/d0/$f")" ] && ok || bad "--skip-forces changed $f"
done

# the file's own counts: bodies (ground aside), coordinates, free ones (neither locked nor
# a coupler's dependent one), muscles (the <defaults> template aside)
xb=$(grep -c '<Body name=' "$REF"); xb=$((xb - 1))
xc=$(grep -c '<Coordinate name=' "$REF")
xl=$(awk '/<Coordinate name=/ { c = 1 } c && /<locked>true<\/locked>/ { n++ } /<\/Coordinate>/ { c = 0 } END { print n + 0 }' "$REF")
xk=$(awk '/<CoordinateCouplerConstraint name=/ { c = 1 } c && /<isEnforced>false/ { c = 0 } c && /<dependent_coordinate_name>/ { n++ } /<\/CoordinateCouplerConstraint>/ { c = 0 } END { print n + 0 }' "$REF")
xm=$(grep '<[A-Za-z0-9]*Muscle name=' "$REF" | grep -vc 'name="default"')
xf=$((xc - xl - xk))
mb=$(grep -c '^body ' "$T/d/bodies.txt")
mc=$(grep -c '^coordinate ' "$T/d/joints.txt")
mf=$(grep '^coordinate ' "$T/d/joints.txt" | grep -c ' free$')
mm=$(grep -c '^muscle ' "$T/d/muscles.txt")
[ "$mb" -eq "$xb" ] && [ "$xb" -eq 23 ] && ok || bad "bodies: folder $mb, file $xb (23 expected)"
[ "$mc" -eq "$xc" ] && [ "$xc" -eq 43 ] && ok || bad "coordinates: folder $mc, file $xc (43 expected)"
[ "$mf" -eq "$xf" ] && [ "$xf" -eq 15 ] && ok || bad "free coordinates: folder $mf, file $xf = $xc - $xl locked - $xk coupled (15 expected)"
[ "$mm" -eq "$xm" ] && [ "$xm" -eq 49 ] && ok || bad "muscles: folder $mm, file $xm (49 expected)"
grepf "summary line" "$REF: $xb bodies, $xc coordinates ($xf free), $xm muscles" "$T/summary"

# fk, fd and muscles run on it; fd at rest is a free fall (every body accelerates at g:
# the pelvis's ty at -9.80665 m/s^2, every other coordinate at 0), the toes included
printf 'demers\nversion=1\nnRows=2\nnColumns=4\ninDegrees=no\nendheader\ntime\tpelvis_tilt\thip_flexion_r\tknee_angle_r\n0\t-0.24\t0.52\t-0.28\n1\t0.1\t-0.3\t-1.2\n' >"$T/q.sto"
expect 0 "" "$S" fk "$T/d" "$T/q.sto"
rows=$(awk '/^endheader/ { h = NR } h && NR > h + 1 && NF > 1 { n++ } END { print n + 0 }' "$T/out")
cols=$(awk '/^endheader/ { h = NR } h && NR == h + 1 { print NF }' "$T/out")
[ "$rows" -eq 2 ] && [ "$cols" -eq $((1 + 6 * (xb + 1) + 3)) ] && ok || bad "fk: $rows rows of $cols columns, expected 2 of $((1 + 6 * (xb + 1) + 3))"
# the bushings aside (a copy without bushings.txt), fd at rest is a free fall
cp -R "$T/d" "$T/dnb" && rm -f "$T/dnb/bushings.txt"
expect 0 "" "$S" fd "$T/dnb" "$T/q.sto"
awk '/^endheader/ { h = NR; next } h && NR == h + 1 { for (i = 1; i <= NF; i++) name[i] = $i; next }
     h && NF > 1 { for (i = 2; i <= NF; i++) { w = name[i] == "pelvis_ty_dudt" ? -9.80665 : 0; d = $i - w; if (d < 0) d = -d;
                   if (d > 1e-9) { print "fd: " name[i] " = " $i " at row " $1 ", expected " w; bad = 1 } }; n++ }
     END { exit bad || n != 2 || NF != 16 }' "$T/out" >"$T/fdbad" && ok || bad "fd free fall: $(cat "$T/fdbad")"
# with them fd runs, finite, and the bushings move the right ankle and the back (at the
# file's default ankle and lumbar angles they are deflected)
expect 0 "" "$S" fd "$T/d" "$T/q.sto"
cp "$T/out" "$T/fdb"
awk '/^endheader/ { h = NR; next } h && NR == h + 1 { for (i = 1; i <= NF; i++) name[i] = $i; next }
     h && NF > 1 { for (i = 2; i <= NF; i++) { if ($i != $i + 0) bad = 1;
                   if ((name[i] == "ankle_angle_r_dudt" || name[i] == "lumbar_extension_dudt") && ($i > 1 || $i < -1)) moved++ }; n++ }
     END { exit bad || n != 2 || moved != 4 }' "$T/fdb" && ok || bad "fd with the bushings: $(tail -2 "$T/fdb")"
expect 0 "" "$S" muscles "$T/d"
awk '/^endheader/ { h = NR; next } h && NR == h + 1 { nc = NF - 1; next }
     h && NF > 1 { for (i = 2; i <= NF; i++) if (!($i > 0.05 && $i < 1)) bad = 1; n++ }
     END { exit bad || n != 1 || nc != '"$xm"' }' "$T/out" && ok || bad "muscles: not $xm lengths in (0.05, 1) m: $(tail -c 300 "$T/out")"
# export-osim and back: its own body `platform` (a landing platform on rotational and
# translational coordinates) is kept, the floor refused by name, and the folder comes
# back byte for byte (the source line aside), its once-normalised axes included
expect 1 "body named platform" "$S" export-osim "$T/d" -o "$T/x.osim" --no-contact
expect 0 "" "$S" export-osim "$T/d" -o "$T/x.osim" --no-floor --no-contact
expect 0 "" "$S" import "$T/x.osim" -o "$T/dx"
same=1
for f in "$T"/d/*.txt; do
    tail -n +2 "$f" >"$T/a"; tail -n +2 "$T/dx/$(basename "$f")" >"$T/b" 2>/dev/null || same=0
    cmp -s "$T/a" "$T/b" || same=0
done
[ "$same" -eq 1 ] && [ "$(ls "$T/d" | wc -l)" -eq "$(ls "$T/dx" | wc -l)" ] && ok || bad "import(export-osim(DeMers)) differs from the folder"
grep -q "^body platform " "$T/dx/bodies.txt" && ok || bad "the model's own platform body was left out"
cli_end
