#!/bin/sh
# Continuation for one (u_ff, direction): optimise the 22 PD gains along a ladder of
# problems that ends at the paper's, each stage starting from the best gains of the one
# before. Two ladders:
#  - in the delays (--delays, the default): tau_fb = tau_trans = d_1 < d_2 < ... < d_n,
#    the last one the paper's 0.04 s;
#  - in the translation's size (--amplitudes "a_1 ... a_n"): the floor moves a_k m in
#    0.2 s at the delays EXTRA gives (default the paper's), the last one its 0.03 m.
#
# Why: started from gains that stand without delay, CMA-ES at the full 40 + 40 ms sees
# only candidates that fall within a second; J is then a function of the fall time
# alone, which tells it little about where the standing gains are (straight at 40 + 40 ms:
# 437 generations, 7866 simulations, no candidate stood). A small delay step keeps the
# previous stage's best standing or nearly so, and the search only has to follow it.
# The same holds for a direction where every candidate falls under the paper's 3 cm:
# under a smaller translation the fall comes later or not at all, and J again ranks
# candidates by more than how soon they fall.
#
# Every stage is a `stance optimize --resume` into OUT/stage_K_tauD/ (OUT/stage_K_ampA/
# for amplitudes), so the whole ladder
# is resumable: re-running the same command continues the interrupted stage (finished
# stages return at once). An intermediate stage stops once at least half its candidates
# stood in each of STOP_STOOD generations (or at STAGE_MAX_ITER; EXTRA options cannot
# change these two, and its convergence test is off); the last stage uses the paper's
# criterion (stands, and best J improved < 0.1 % over --stop-window generations, 100
# unless EXTRA says otherwise) up to FINAL_MAX_ITER. The final controller is OUT/best.txt (a copy of the last stage's).
# Re-running with a larger --stage-max-iter continues the stage where the ladder ended
# (max-iter is not part of a run's settings hash); a stage whose successor has started
# is left as it is (going on would change the start the successor was hashed with).
#
# usage: sh scripts/continuation.sh --uff FILE --direction DEG --out DIR
#            [--template FILE] [--delays "0.005 0.01 ... 0.04" | --amplitudes "A ..."] [--jobs N]
#            [--sigma 0.2] [--lambda 18] [--stage-max-iter 100] [--stop-stood 5]
#            [--final-max-iter 1500] [--bin bin/stance] [-- EXTRA OPTIMIZE OPTIONS]
#   --template FILE   gains of stage 1 (default params/controller/default.txt, which
#                     stands without delay)
# exit status: 0 the last stage finished and its best candidate stands; 1 a stage
# ended without a standing candidate (the ladder stops there: say so) or bad input;
# 128+N interrupted.
set -e
uff=""; dir=""; out=""
template=params/controller/default.txt
delays="0.005 0.01 0.015 0.02 0.025 0.03 0.035 0.04"
amplitudes=""; given_delays=""
jobs=0; sigma=0.2; lambda=18; stage_max=100; stop_stood=5; final_max=1500
bin=bin/stance; extra=""
while [ $# -gt 0 ]; do
    case $1 in
    --uff) uff=$2; shift 2 ;;
    --direction) dir=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --template) template=$2; shift 2 ;;
    --delays) delays=$2; given_delays=1; shift 2 ;;
    --amplitudes) amplitudes=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --sigma) sigma=$2; shift 2 ;;
    --lambda) lambda=$2; shift 2 ;;
    --stage-max-iter) stage_max=$2; shift 2 ;;
    --stop-stood) stop_stood=$2; shift 2 ;;
    --final-max-iter) final_max=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --) shift; extra="$*"; break ;;
    -h|--help) sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'; exit 0 ;;
    *) echo "continuation.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
[ -n "$uff" ] && [ -n "$dir" ] && [ -n "$out" ] || {
    echo "continuation.sh: --uff FILE, --direction DEG and --out DIR are required" >&2; exit 2; }
[ -z "$amplitudes" ] || [ -z "$given_delays" ] || {
    echo "continuation.sh: give --delays or --amplitudes, not both" >&2; exit 2; }
[ -f "$uff" ] || { echo "continuation.sh: $uff: no such file" >&2; exit 1; }
[ -f "$template" ] || { echo "continuation.sh: $template: no such file" >&2; exit 1; }
if [ -n "$amplitudes" ]; then ladder=$amplitudes; what=amplitude; unit=m; tag=amp
else ladder=$delays; what=tau; unit=s; tag=tau; fi
mkdir -p "$out"
n=$(echo $ladder | wc -w)
k=0
prev=$template
for d in $ladder; do
    k=$((k + 1))
    stage=$out/stage_${k}_$tag$d
    if [ -n "$amplitudes" ]; then knob="--amplitude $d"
    else knob="--delay-feedback $d --delay-transmission $d"; fi
    # the last rung: EXTRA may override its limits; an intermediate rung: only the
    # stand criterion ends it early (no convergence test: a rung that has converged
    # onto one lucky standing candidate is no start for the next)
    if [ $k -eq $n ]; then
        first_opts="--max-iter $final_max"; last_opts=""
    else
        first_opts=""; last_opts="--max-iter $stage_max --stop-stood $stop_stood --stop-window 0"
    fi
    # a stage whose successor has started is done: going on with it would change the
    # best that the successor's checkpoint was started from (and hashed with)
    next=$(ls -d "$out/stage_$((k + 1))_"* 2>/dev/null | head -n 1)
    if [ -n "$next" ] && [ -f "$next/checkpoint.bin" ] && [ -f "$stage/record.txt" ]; then
        rc=0
    else
        # a resumed stage starts from the gains it started from (start.txt) if the
        # previous stage's best has changed since (else its record keeps naming that best)
        tmpl=$prev
        if [ -f "$stage/checkpoint.bin" ] && [ -f "$stage/start.txt" ] \
           && [ "$(grep '^gain ' "$prev")" != "$(grep '^gain ' "$stage/start.txt")" ]; then
            tmpl=$stage/start.txt
        fi
        set +e
        # shellcheck disable=SC2086
        "$bin" optimize --uff "$uff" --direction "$dir" --controller-template "$tmpl" \
            $knob --space log --sigma "$sigma" \
            --lambda "$lambda" --jobs "$jobs" --out "$stage" --resume --quiet $first_opts $extra \
            $last_opts
        rc=$?
        set -e
    fi
    [ $rc -eq 0 ] || exit $rc
    stood=$(awk '$1 == "best_stood" { print $2 }' "$stage/record.txt")
    j=$(awk '$1 == "best_j" { print $2 }' "$stage/record.txt")
    g=$(awk '$1 == "generations" { print $2 }' "$stage/record.txt")
    echo "stage $k $what $d: $g generations, best J $j, stood $stood"
    if [ "$stood" != 1 ]; then
        echo "continuation.sh: stage $k ($what $d $unit) found no standing candidate" >&2
        exit 1
    fi
    prev=$stage/best.txt
done
cp "$prev" "$out/best.txt.tmp"
cp "$(dirname "$prev")/groups.txt" "$out/groups.txt"
mv "$out/best.txt.tmp" "$out/best.txt"
echo "done: $out/best.txt"
