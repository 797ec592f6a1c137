#!/bin/sh
# CLI tests of `stance import`: --help, exit codes 0 (success), 1 (bad input), 2 (usage),
# error messages, the written folder, and the import of the reference gait2392 model when
# ../shared/ref/opensim-models is present. Run from anywhere; prints
# "cli_import: N passed, N failed" and exits non-zero on failure.
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
REF=../shared/ref/opensim-models/gait2392_millard2012muscle.osim
cli_begin cli_import cli_import

# expect STATUS DESCRIPTION ARGS...: `stance import ARGS` exits with STATUS
expect() {
    want=$1; d=$2; shift 2
    "$S" import "$@" >"$T/out" 2>"$T/err"; rc=$?
    if [ "$rc" -eq "$want" ]; then ok; else bad "$d: exit $rc, expected $want ($(head -c 300 "$T/err"))"; fi
}
# grepf DESCRIPTION PATTERN FILE
grepf() { if grep -q -- "$2" "$3"; then ok; else bad "$1: '$2' not in $3: $(head -c 300 "$3")"; fi; }

cat >"$T/m.osim" <<'EOF'
<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="pendulum">
  <gravity>0 -9.80665 0</gravity>
  <BodySet><objects>
    <Body name="rod"><mass>2</mass><mass_center>0 -0.5 0</mass_center><inertia>0.2 0.01 0.2 0 0 0</inertia></Body>
  </objects></BodySet>
  <JointSet><objects>
    <CustomJoint name="pin">
      <socket_parent_frame>/ground</socket_parent_frame>
      <socket_child_frame>/bodyset/rod</socket_child_frame>
      <coordinates>
        <Coordinate name="swing"><default_value>0.1</default_value><range>-3 3</range></Coordinate>
        <Coordinate name="slide"><range>-1 1</range></Coordinate>
      </coordinates>
      <SpatialTransform>
        <TransformAxis name="rotation1"><coordinates>swing</coordinates><axis>0 0 1</axis></TransformAxis>
        <TransformAxis name="rotation2"><axis>1 0 0</axis></TransformAxis>
        <TransformAxis name="rotation3"><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation1"><coordinates>slide</coordinates><axis>1 0 0</axis></TransformAxis>
        <TransformAxis name="translation2"><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation3"><axis>0 0 1</axis></TransformAxis>
      </SpatialTransform>
    </CustomJoint>
  </objects></JointSet>
  <ForceSet><objects>
    <Thelen2003Muscle name="mus_a">
      <GeometryPath><PathPointSet><objects>
        <PathPoint><socket_parent_frame>/ground</socket_parent_frame><location>0.1 0 0</location></PathPoint>
        <PathPoint><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 -0.3 0</location></PathPoint>
      </objects></PathPointSet></GeometryPath>
      <max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
      <tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>
      <max_contraction_velocity>10</max_contraction_velocity>
    </Thelen2003Muscle>
    <Thelen2003Muscle name="mus_b">
      <GeometryPath><PathPointSet><objects>
        <PathPoint><socket_parent_frame>/ground</socket_parent_frame><location>-0.1 0 0</location></PathPoint>
        <PathPoint><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 -0.3 0</location></PathPoint>
      </objects></PathPointSet></GeometryPath>
      <max_isometric_force>200</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
      <tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>
      <max_contraction_velocity>10</max_contraction_velocity>
    </Thelen2003Muscle>
  </objects></ForceSet>
</Model>
</OpenSimDocument>
EOF

# --help
expect 0 "--help" --help
grepf "--help prints the usage on stdout" "usage: stance import MODEL.osim -o DIR" "$T/out"
if [ ! -s "$T/err" ]; then ok; else bad "--help wrote to stderr"; fi
expect 0 "-h" -h
"$S" --help >"$T/out" 2>&1
grepf "stance --help lists import" "import" "$T/out"

# usage errors: 2
expect 2 "no arguments"
expect 2 "no -o" "$T/m.osim"
grepf "no -o: message" "stance import: no output folder" "$T/err"
expect 2 "no model" -o "$T/x"
expect 2 "-o without value" "$T/m.osim" -o
expect 2 "unknown option" "$T/m.osim" -o "$T/x" --frobnicate
grepf "unknown option: message" "unknown option '--frobnicate'" "$T/err"
expect 2 "two model files" "$T/m.osim" "$T/m.osim" -o "$T/x"
expect 2 "empty name in --lock" "$T/m.osim" -o "$T/x" --lock swing,,slide
expect 2 "--keep-muscles without value" "$T/m.osim" -o "$T/x" --keep-muscles
expect 2 "--rigid-tendons without value" "$T/m.osim" -o "$T/x" --rigid-tendons
expect 2 "--rigid-tendons -1" "$T/m.osim" -o "$T/x" --rigid-tendons -1
grepf "--rigid-tendons -1: message" "rigid-tendons: expected a number >= 0, got '-1'" "$T/err"
expect 2 "--rigid-tendons=abc" "$T/m.osim" -o "$T/x" --rigid-tendons=abc

# bad input: 1
expect 1 "missing file" "$T/nope.osim" -o "$T/x"
grepf "missing file: message" "^stance import: .*nope.osim: cannot open" "$T/err"
expect 1 "unknown lock coordinate" "$T/m.osim" -o "$T/x" --lock knee
grepf "unknown lock: message" "no coordinate named 'knee'" "$T/err"
expect 1 "unknown muscle" "$T/m.osim" -o "$T/x" --keep-muscles mus_c
grepf "unknown muscle: message" "no muscle named 'mus_c'" "$T/err"
sed 's/<\/Body>/<\/Bodyy>/' "$T/m.osim" >"$T/broken.osim"
expect 1 "malformed XML" "$T/broken.osim" -o "$T/x"
grepf "malformed XML: file and line" "broken.osim:6: expected </Body>" "$T/err"
sed 's/<CustomJoint name="pin">/<BallJoint name="pin">/; s/<\/CustomJoint>/<\/BallJoint>/' "$T/m.osim" >"$T/pin.osim"
expect 1 "unsupported joint" "$T/pin.osim" -o "$T/x"
grepf "unsupported joint: element and line" "pin.osim:9: unsupported element <BallJoint name=\"pin\">" "$T/err"
if [ ! -e "$T/x" ]; then ok; else bad "a failed import created its output folder"; fi
: >"$T/file"
expect 1 "output is a file" "$T/m.osim" -o "$T/file"

# success: 0, the folder, options
expect 0 "import" "$T/m.osim" -o "$T/out1" --lock slide --keep-muscles mus_b
for f in model.txt bodies.txt joints.txt functions.txt muscles.txt; do
    if [ -f "$T/out1/$f" ]; then ok; else bad "import did not write $f"; fi
done
grepf "source line names the basename" "^# source: m.osim (OpenSim) via stance import --lock slide --keep-muscles <1 muscles>" "$T/out1/joints.txt"
if grep -q "$T" "$T/out1/joints.txt"; then bad "the output names the input's folder"; else ok; fi
grepf "locked coordinate" "^coordinate slide translational 0 0 -1 1 locked 0" "$T/out1/joints.txt"
grepf "free coordinate" "^coordinate swing rotational 0.1 0 -3 3 free" "$T/out1/joints.txt"
grepf "missing function = linear 1 0" "^axis rotation1 0 0 1 swing linear 1 0" "$T/out1/joints.txt"
grepf "kept muscle" "^muscle mus_b thelen2003" "$T/out1/muscles.txt"
if grep -q "mus_a" "$T/out1/muscles.txt"; then bad "dropped muscle written"; else ok; fi
expect 0 "--opt=value forms and repeated lists" "$T/m.osim" -o "$T/out2" --lock=slide --lock swing --keep-muscles=mus_b,mus_a
grepf "repeated --lock adds up" "^coordinate swing rotational 0.1 0 -3 3 locked 0.1" "$T/out2/joints.txt"
if [ "$(grep '^muscle' "$T/out2/muscles.txt" | tr '\n' ' ')" = "muscle mus_b thelen2003 muscle mus_a thelen2003 " ]; then ok
else bad "--keep-muscles order"; fi
expect 1 "re-import into a folder that holds a model, without --force" "$T/m.osim" -o "$T/out2"
grep -q "$T/out2: the folder already holds a model (model.txt); give --force" "$T/err" && ok || bad "the refusal names the folder and --force: $(cat "$T/err")"
expect 0 "re-import into an existing folder with --force" "$T/m.osim" -o "$T/out2" --force
grepf "re-import replaced the files" "^muscle mus_a thelen2003" "$T/out2/muscles.txt"
# --name: OpenSim lets a model's name be any text, a stance name may not; spaces become _
sed 's/<Model name="pendulum">/<Model name="a pendulum">/' "$T/m.osim" >"$T/spaced.osim"
expect 0 "a model name with a space" "$T/spaced.osim" -o "$T/xs"
grepf "model name with a space: _" "^name a_pendulum$" "$T/xs/model.txt"
grepf "model name with a space: the note" "^stance import: note: .*spaced.osim:3: model name 'a pendulum' imported as 'a_pendulum' (spaces become _; --name NAME gives another)$" "$T/err"
sed 's/<Model name="pendulum">/<Model name="a pendulum\/2">/' "$T/m.osim" >"$T/slash.osim"
expect 1 "a model name with a slash" "$T/slash.osim" -o "$T/x2"
grepf "model name: line and the way out" "slash.osim:3: model name 'a pendulum/2'.*--name NAME" "$T/err"
expect 0 "--name" "$T/spaced.osim" -o "$T/out3" --name pendulum2
grepf "--name: the model's name" "^name pendulum2" "$T/out3/model.txt"
grepf "--name: in the source line" "^# source: spaced.osim (OpenSim) via stance import --name pendulum2" "$T/out3/model.txt"
expect 1 "--name that is no stance name" "$T/m.osim" -o "$T/x" --name "a b"
grepf "--name: message" "model (--name) name 'a b'" "$T/err"
expect 2 "--name twice" "$T/m.osim" -o "$T/x" --name=a --name b

# tendons: as the file says (no ignore_tendon_compliance: compliant, no tendons.txt);
# true makes that muscle's tendon rigid; --rigid-tendons R those with l_ts < R l_opt
# (both here have l_ts 0.2, l_opt 0.1)
if [ ! -e "$T/out2/tendons.txt" ]; then ok; else bad "all-compliant import wrote tendons.txt"; fi
sed 's|<max_isometric_force>200</max_isometric_force>|<ignore_tendon_compliance>true</ignore_tendon_compliance><max_isometric_force>200</max_isometric_force>|' "$T/m.osim" >"$T/itc.osim"
expect 0 "ignore_tendon_compliance true" "$T/itc.osim" -o "$T/t1"
if [ "$(grep -v '^#' "$T/t1/tendons.txt" | tr '\n' ' ')" = "tendon mus_a compliant tendon mus_b rigid " ]; then ok
else bad "ignore_tendon_compliance true: tendons.txt $(cat "$T/t1/tendons.txt" 2>&1)"; fi
expect 0 "--rigid-tendons 2" "$T/m.osim" -o "$T/t2" --rigid-tendons 2
if [ ! -e "$T/t2/tendons.txt" ]; then ok; else bad "--rigid-tendons 2: 0.2 is not shorter than 2 x 0.1, yet tendons.txt"; fi
expect 0 "--rigid-tendons=2.5" "$T/m.osim" -o "$T/t2" --force --rigid-tendons=2.5
grepf "--rigid-tendons 2.5: both rigid" "^tendon mus_b rigid" "$T/t2/tendons.txt"
grepf "--rigid-tendons 2.5: both rigid" "^tendon mus_a rigid" "$T/t2/tendons.txt"
grepf "--rigid-tendons in the source line" "^# source: m.osim (OpenSim) via stance import --rigid-tendons 2.5$" "$T/t2/muscles.txt"
expect 0 "re-import without --rigid-tendons" "$T/m.osim" -o "$T/t2" --force
if [ ! -e "$T/t2/tendons.txt" ]; then ok; else bad "a re-import with every tendon compliant kept the older tendons.txt"; fi

# the reference model, as make models does it
if [ -f "$REF" ]; then
    expect 0 "import gait2392" "$REF" -o "$T/g" --lock mtp_angle_r,mtp_angle_l
    n=$(grep -c '^muscle' "$T/g/muscles.txt")
    if [ "$n" -eq 92 ]; then ok; else bad "gait2392: $n muscles, expected 92"; fi
    n=$(grep -c ' locked ' "$T/g/joints.txt")
    if [ "$n" -eq 2 ]; then ok; else bad "gait2392: $n locked coordinates, expected 2"; fi
    if [ ! -e "$T/g/tendons.txt" ]; then ok; else bad "gait2392: every tendon compliant, yet tendons.txt"; fi
    expect 0 "import gait2392 --rigid-tendons 1" "$REF" -o "$T/g1" --lock mtp_angle_r,mtp_angle_l --rigid-tendons 1
    # rigid: exactly the muscles whose tendon_slack_length < optimal_fiber_length
    want=$(awk '$1 == "muscle" { m = $2 } $1 == "optimal_fiber_length" { lo = $2 }
        $1 == "tendon_slack_length" && $2 + 0 < lo + 0 { print m }' "$T/g1/muscles.txt" | tr '\n' ' ')
    got=$(awk '$3 == "rigid" { print $2 }' "$T/g1/tendons.txt" | tr '\n' ' ')
    n=$(echo "$got" | wc -w)
    if [ "$got" = "$want" ] && [ "$n" -eq 32 ]; then ok; else bad "gait2392 --rigid-tendons 1: rigid $got, expected $want (32)"; fi
else
    echo "cli_import: NOTICE: $REF not found, reference import skipped"
fi

cli_end
