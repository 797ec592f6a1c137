#!/bin/sh
# The same-bytes guard: runs a fixed set of command lines with one stance binary and
# prints one "sha256  name" line for every output they write (stdout and every file),
# timings and the machine taken out. Two binaries that print the same lines produce
# the same outputs, byte for byte: the check a refactor must pass.
#
#   scripts/same_bytes.sh [BIN] > new.sha256           (BIN default bin/stance)
#   scripts/same_bytes.sh OLD_BIN NEW_BIN               (both, then diff; exit 1 if any differs)
#
# The lines: simulate in 3 directions (the zero-delay controller
# params/controller/default.txt given explicitly, on the shipped study's model
# params/model/gait2392_70_rigid22, the recorded tables), simulate with --setup of the
# shipped 40 + 40 ms study and one of its controllers, optimize 3 generations (2
# threads), evaluate on a small study (2 u_ff of the shipped one, 1 s runs), import of the reference OpenSim model (when
# ../shared/ref is there), fk, fd, muscles, moment-arms, posture, uff-static,
# stability and cmaes-bench. Every line that loads a model names the study's model
# (R22 below) but posture, whose result does not depend on the muscles (it takes the
# default model). Needs about two minutes on two cores.
cd "$(dirname "$0")/.." || exit 2
# both binaries read this tree's data folder, wherever they were built (a binary finds
# the params/ beside itself first)
STANCE_DATA=params
export STANCE_DATA
REF=${REF:-../shared/ref/opensim-models/gait2392_millard2012muscle.osim}

if [ $# -eq 2 ]; then
    a=$(mktemp) b=$(mktemp)
    trap 'rm -f "$a" "$b"' EXIT INT TERM
    sh "$0" "$1" > "$a" || exit 2
    sh "$0" "$2" > "$b" || exit 2
    if diff "$a" "$b"; then
        echo "same_bytes: $(wc -l < "$a" | tr -d ' ') outputs, all the same"; exit 0
    fi
    echo "same_bytes: outputs differ (< $1, > $2)"; exit 1
fi

S=${1:-bin/stance}
case $S in /*) ;; *) S=$(pwd)/$S ;; esac
[ -x "$S" ] || { echo "same_bytes: $S: not an executable" >&2; exit 2; }
T=$(mktemp -d /tmp/stance_same.XXXXXX) || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

# drop what changes from run to run: wall times, rates, the machine, the binary's path
clean() {
    sed -e 's/wall_s [0-9.eE+-]*//; s/ rate [0-9.eE+-]*//' \
        -e '/^wall_s /d; /^sim_per_wall /d; /^wall_time/d; /^core_time/d; /^machine /d' \
        -e 's/[0-9.]* s wall//; s/[0-9.]*s\/gen//' \
        -e "s|$T|T|g"
}
# run NAME CMD...: stdout, stderr and exit status of CMD as outputs
O=$T/out
mkdir -p "$O"
run() {
    name=$1; shift
    "$@" > "$O/$name.stdout" 2> "$O/$name.stderr"
    echo "exit $?" >> "$O/$name.stdout"
}

R22=params/model/gait2392_70_rigid22
for d in 0 90 270; do
    run sim$d "$S" simulate --model $R22 --controller params/controller/default.txt --direction $d \
        --quiet --out "$O/sim$d"
done
P40=params/study/knee_limit/paper_40
run sim_setup "$S" simulate --setup $P40/setup.txt \
    --controller $P40/uff_balanced_n4.97/270/best.txt --direction 270 --quiet --out "$O/sim_setup"
run optimize "$S" optimize --model $R22 --uff params/uff/uff_p2.70_d2.70.txt --direction 270 --max-iter 3 \
    --duration 1 --jobs 2 --quiet --out "$O/optimize"
# the small study: 2 u_ff of the shipped one, their controllers only (outside $T/out)
mkdir -p "$T/study"
cp $P40/setup.txt "$T/study/"
for u in uff_balanced_n2.01 uff_balanced_n4.97; do
    for f in $P40/$u/*/best.txt; do
        d=$(basename "$(dirname "$f")")
        mkdir -p "$T/study/$u/$d"
        cp "$f" "$P40/$u/$d/groups.txt" "$T/study/$u/$d/"
    done
done
run evaluate "$S" evaluate "$T/study" --out "$O/evaluate" --duration 1 --jobs 2 --quiet
if [ -f "$REF" ]; then
    run import "$S" import "$REF" -o "$O/import"
fi
M=$R22
run fk "$S" fk $M params/motion/stand_and_squat.mot
run fd "$S" fd $M "$O/sim270/states.sto"
run muscles "$S" muscles $M params/motion/stand_and_squat.mot
run moment_arms "$S" moment-arms $M knee_angle_r params/motion/stand_and_squat.mot
run posture "$S" posture -o "$O/posture.txt"
run uff_static "$S" uff-static --model $R22 -o "$O/uff_static.txt"
run stability "$S" stability --model $R22 --duration 2
run cmaes "$S" cmaes-bench rosenbrock --dim 10

cd "$O" || exit 2
find . -type f | LC_ALL=C sort | while read -r f; do
    printf '%s  %s\n' "$(clean < "$f" | sha256sum | cut -d' ' -f1)" "${f#./}"
done
