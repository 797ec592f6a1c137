#!/bin/sh
# CLI tests of `stance export-osim`: --help, exit codes, PATH:LINE errors for a bad model
# folder, refusal to replace an output without --force; the round trip: the export of
# params/model/gait2392_70, imported with `stance import` and the options the folder was
# made with (params/model/gait2392_70/README.md), gives the folder's five files back byte
# for byte, with and without the floor and the meshes; the OBJ files hold the contact
# meshes' vertex and face counts; every coordinate column of a run's states.sto and of
# its platform.sto names a coordinate of the exported model; --run merges the two tables
# into one motion of the exported model, numbers unchanged.
# Prints "cli_export_osim: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_export_osim cli_export
M=params/model/gait2392_70
FILES="model.txt bodies.txt joints.txt functions.txt muscles.txt"

# help and usage
"$S" export-osim --help > "$T/h" 2>&1 && grep -q "^usage: stance export-osim" "$T/h" && grep -q "^Examples:" "$T/h" \
    && ok || bad "export-osim --help: no usage or Examples"
expect 2 "no output file" "$S" export-osim $M
expect 2 "no model folder" "$S" export-osim -o "$T/x.osim"
expect 2 "unknown option '--nosuch'" "$S" export-osim $M -o "$T/x.osim" --nosuch
expect 2 "--floor-height" "$S" export-osim $M -o "$T/x.osim" --floor-height abc
expect 2 "more than one model folder" "$S" export-osim $M $M -o "$T/x.osim"

# bad input: PATH:LINE errors, nothing written
expect 1 "nosuch/model.txt: cannot open" "$S" export-osim "$T/nosuch" -o "$T/x.osim"
mkdir -p "$T/badm"
cp $M/*.txt "$T/badm/"
sed '3s/^body pelvis 11.777/body pelvis -1/' $M/bodies.txt > "$T/badm/bodies.txt"
expect 1 "badm/bodies.txt:3:" "$S" export-osim "$T/badm" -o "$T/x.osim"
[ ! -e "$T/x.osim" ] && ok || bad "a failed export left $T/x.osim"
expect 1 "is a folder, expected a file" "$S" export-osim $M -o "$T"
expect 1 "the folder $T/nodir does not exist" "$S" export-osim $M -o "$T/nodir/x.osim"
expect 1 "nosuchc/contact.txt" "$S" export-osim $M -o "$T/x.osim" --contact "$T/nosuchc"

# the round trip: export, import with the folder's own options, same bytes
keep=$(awk '$1 == "muscle" { printf "%s%s", sep, $2; sep = "," }' $M/muscles.txt)
locks=$(awk '$1 == "coordinate" && $8 == "locked" { printf "%s%s", sep, $2; sep = "," }' $M/joints.txt)
[ "$locks" = "mtp_angle_r,mtp_angle_l" ] && ok || bad "locked coordinates of $M: '$locks'"
mkdir -p "$T/a"
O=$T/a/gait2392_millard2012muscle.osim
expect 0 "" "$S" export-osim $M -o "$O"
grep -q "70 muscles" "$T/out" && grep -q "the floor, 2 contact meshes" "$T/out" && ok || bad "summary line: $(cat "$T/out")"
expect 0 "" "$S" import "$O" -o "$T/rt" --lock "$locks" --keep-muscles "$keep"
for f in $FILES; do
    cmp -s $M/$f "$T/rt/$f" && ok || bad "round trip: $f differs: $(diff $M/$f "$T/rt/$f" | head -5)"
done
[ ! -e "$T/rt/limits.txt" ] && ok || bad "round trip wrote a limits.txt the folder does not have"
[ ! -e "$T/rt/tendons.txt" ] && ok || bad "round trip wrote a tendons.txt the folder does not have"
# the rigid tendons travel as ignore_tendon_compliance: the rigid-tendon model comes back
# from its export imported without --rigid-tendons (the source lines aside)
R22=params/model/gait2392_70_rigid22
mkdir -p "$T/r22"
expect 0 "" "$S" export-osim $R22 -o "$T/r22/r22.osim"
[ "$(grep -c '<ignore_tendon_compliance>true</ignore_tendon_compliance>' "$T/r22/r22.osim")" -eq 22 ] && ok || bad "rigid22 export: 22 ignore_tendon_compliance true"
expect 0 "" "$S" import "$T/r22/r22.osim" -o "$T/rt22" --lock "$locks" --keep-muscles "$keep"
for f in $FILES tendons.txt; do
    sed 1d $R22/$f > "$T/want"; sed 1d "$T/rt22/$f" > "$T/got"
    cmp -s "$T/want" "$T/got" && ok || bad "rigid22 round trip: $f differs: $(diff "$T/want" "$T/got" | head -5)"
done

# an existing output is replaced only with --force (the .osim and each OBJ file)
expect 1 "gait2392_millard2012muscle.osim: the file exists; give --force to replace it" "$S" export-osim $M -o "$O"
rm "$O"
expect 1 "gait2392_millard2012muscle.foot_r.obj: the file exists" "$S" export-osim $M -o "$O"
[ ! -e "$O" ] && ok || bad "a refused export wrote $O"
expect 0 "" "$S" export-osim $M -o "$O" --force
expect 0 "" "$S" export-osim $M -o "$O" --force

# the OBJ files: the meshes' vertices and faces (foot_l mirrors foot_r: same counts)
nv=$(grep -c '^vertex ' params/contact/foot_r.mesh); nf=$(grep -c '^face ' params/contact/foot_r.mesh)
for s in r l; do
    obj=$T/a/gait2392_millard2012muscle.foot_$s.obj
    [ "$(grep -c '^v ' "$obj")" -eq "$nv" ] && [ "$(grep -c '^f ' "$obj")" -eq "$nf" ] && ok \
        || bad "foot_$s.obj: $(grep -c '^v ' "$obj") vertices, $(grep -c '^f ' "$obj") faces; want $nv, $nf"
    grep -q "<filename>gait2392_millard2012muscle.foot_$s.obj</filename>" "$O" && ok || bad "no ContactMesh file foot_$s"
done

# without the floor and the meshes: no platform, no OBJ, the same round trip
mkdir -p "$T/b"
O2=$T/b/gait2392_millard2012muscle.osim
expect 0 "" "$S" export-osim $M -o "$O2" --no-floor --no-contact
! grep -q 'platform' "$O2" && ! grep -q 'ContactGeometrySet' "$O2" && [ -z "$(ls "$T/b" | grep obj)" ] && ok \
    || bad "--no-floor --no-contact still wrote the floor or meshes"
expect 0 "" "$S" import "$O2" -o "$T/rt2" --lock "$locks" --keep-muscles "$keep"
for f in $FILES; do cmp -s $M/$f "$T/rt2/$f" && ok || bad "round trip without floor: $f differs"; done
# the floor height places the floor's frame
expect 0 "" "$S" export-osim $M -o "$T/b/h.osim" --no-contact --floor-height 0.125
grep -q "<translation>0 0.125 0</translation>" "$T/b/h.osim" && ok || bad "--floor-height 0.125 not in the floor's frame"

# a run's tables name the exported model's coordinates: states.sto's
# /jointset/JOINT/COORD/value columns and platform.sto's platform_x/y/z
"$S" simulate --duration 0.05 --quiet --out "$T/run" > /dev/null 2>&1 && ok || bad "simulate --out failed"
labels() { awk 'f { print; exit } /^endheader/ { f = 1 }' "$1" | tr '\t' '\n'; }
# JOINT COORD pairs of the export, in the order of the file
awk '/<CustomJoint name=/ { split($0, a, "\""); j = a[2] }
     /<Coordinate name=/ { split($0, a, "\""); print j "/" a[2] }' "$O" > "$T/coords"
missing=0; n=0
for l in $(labels "$T/run/states.sto" | grep '^/jointset/.*/value$'); do
    jc=${l#/jointset/}; jc=${jc%/value}
    n=$((n + 1))
    grep -qx "$jc" "$T/coords" || { missing=$((missing + 1)); echo "not in the export: $l" >&2; }
done
[ "$n" -eq 21 ] && [ "$missing" -eq 0 ] && ok || bad "states.sto: $n value columns, $missing not in the model"
for l in $(labels "$T/run/platform.sto" | grep -v '^time$' | grep -v '_v[xyz]$'); do
    grep -qx "ground_platform/$l" "$T/coords" && ok || bad "platform.sto column $l is not a floor coordinate"
done

# --run: the run's states.sto and the floor's coordinates of platform.sto as one motion
expect 0 "" "$S" export-osim $M -o "$T/run/model.osim" --run "$T/run"
W=$T/run/model.states.sto
ns=$(labels "$T/run/states.sto" | wc -l); nw=$(labels "$W" | wc -l)
[ "$nw" -eq $((ns + 6)) ] && ok || bad "model.states.sto: $nw columns, want $ns + 6"
for a in x y z; do
    labels "$W" | grep -qx "/jointset/ground_platform/platform_$a/value" \
        && labels "$W" | grep -qx "/jointset/ground_platform/platform_$a/speed" && ok \
        || bad "model.states.sto: no floor coordinate platform_$a"
done
# the numbers: states.sto's columns as they were, then platform.sto's x y z vx vy vz
rows() { awk 'f { print } /^endheader/ { f = 1 }' "$1" | tail -n +2; }
rows "$W" | cut -f 1-"$ns" > "$T/w1"; rows "$T/run/states.sto" > "$T/s1"
cmp -s "$T/w1" "$T/s1" && ok || bad "model.states.sto: the states columns differ from states.sto"
rows "$W" | cut -f $((ns + 1))- > "$T/w2"; rows "$T/run/platform.sto" | cut -f 2- > "$T/p2"
cmp -s "$T/w2" "$T/p2" && ok || bad "model.states.sto: the floor columns differ from platform.sto"
[ "$(rows "$W" | wc -l)" -ge 5 ] && ok || bad "model.states.sto: too few rows"
expect 1 "model.osim: the file exists" "$S" export-osim $M -o "$T/run/model.osim" --run "$T/run"
rm "$T/run/model.osim" "$T/run"/model.foot_*.obj
expect 1 "model.states.sto: the file exists" "$S" export-osim $M -o "$T/run/model.osim" --run "$T/run"
expect 0 "" "$S" export-osim $M -o "$T/run/model.osim" --run "$T/run" --force
# a run of another model, a missing table, tables of other lengths
mkdir -p "$T/run2"
sed 's|/jointset/hip_r/hip_flexion_r/value|/jointset/hip_r/nosuch/value|' "$T/run/states.sto" > "$T/run2/states.sto"
cp "$T/run/platform.sto" "$T/run2/"
expect 1 "column '/jointset/hip_r/nosuch/value' is not a coordinate of" "$S" export-osim $M -o "$T/run2/m.osim" --run "$T/run2"
expect 1 "run/nosuch/states.sto" "$S" export-osim $M -o "$T/run2/m.osim" --run "$T/run/nosuch"
cp "$T/run/states.sto" "$T/run2/"
sed '$d' "$T/run/platform.sto" | sed 's/^nRows=.*/nRows=X/' > "$T/run2/platform.sto"
expect 1 "platform.sto" "$S" export-osim $M -o "$T/run2/m.osim" --run "$T/run2"
[ ! -e "$T/run2/m.osim" ] && ok || bad "a refused --run wrote m.osim"

cli_end
