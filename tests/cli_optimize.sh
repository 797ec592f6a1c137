#!/bin/sh
# CLI tests of `stance optimize` and `stance uff-candidates`: usage and exit codes; the
# output files (best.txt accepted by `stance simulate --controller` and reproducing the
# recorded best J); a run killed with SIGTERM exits 143 with a message, leaves a valid
# checkpoint, and --resume ends with the same bytes as an uninterrupted run; an existing
# checkpoint is not overwritten without --resume; corrupted, truncated and mismatched
# checkpoints are refused (exit 1, message); uff-candidates writes candidate u_ff files
# that optimize accepts, and reports an empty selection (exit 0) when nothing stands.
# Short runs (0.1–0.3 s) keep it fast; nothing depends on the model standing for long.
# Prints "cli_optimize: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_optimize cli_opt
U=params/uff/zero.txt
# the quick problem used below
Q="--uff $U --direction 300 --duration 0.3 --onset 0.1 --lambda 4 --seed 3"

# usage and exit codes
"$S" optimize --help >"$T/o" 2>&1 && grep -q "usage: stance optimize" "$T/o" && ok || bad "optimize --help"
"$S" uff-candidates --help >"$T/o" 2>&1 && grep -q "usage: stance uff-candidates" "$T/o" && ok || bad "uff-candidates --help"
"$S" optimize --direction 0 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "optimize without --uff: exit 2"
"$S" optimize --uff $U >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "optimize without --direction: exit 2"
"$S" optimize $Q --bogus >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "unknown option: exit 2"
"$S" optimize $Q --lambda x >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "bad number: exit 2"
"$S" optimize $Q --lambda 1 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "lambda 1: exit 2"
"$S" uff-candidates --step 0 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "uff-candidates --step 0: exit 2"
"$S" optimize $Q --delay-feedback -0.01 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "delays" "$T/o" && ok || bad "negative delay: exit 2 + message"
"$S" optimize $Q --delay-transmission x >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "bad delay number: exit 2"
"$S" optimize $Q --stop-stood 1.5 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "fractional stop-stood: exit 2"
"$S" optimize --uff "$T/missing.txt" --direction 0 --out "$T/m" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "missing.txt" "$T/o" && ok || bad "missing u_ff file: exit 1 naming it"

# three generations: the files, progress lines
"$S" optimize $Q --max-iter 3 --jobs 2 --out "$T/a" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && ok || bad "optimize 3 generations: exit $rc: $(cat "$T/e")"
[ "$(grep -c '^gen [0-9]*/3 ' "$T/e")" = 3 ] && ok || bad "one progress line per generation"
grep -q "^gen 1/3 .*evals 4 .*best J .*median J .*sigma .*stood [0-9]*/4 .*elapsed .*left" "$T/e" && ok || bad "progress line fields: $(head -n 2 "$T/e")"
for f in checkpoint.bin history.tsv best.txt groups.txt record.txt; do
    [ -s "$T/a/$f" ] && ok || bad "file $f written"
done
[ "$(wc -l <"$T/a/history.tsv")" -eq 4 ] && ok || bad "history.tsv: header + 3 rows"
head -n 1 "$T/a/history.tsv" | grep -q "^generation	evaluations	best_j	best_stood	median_j	sigma	stood	best_ever_j	best_ever_stood$" && ok || bad "history.tsv header"
for k in generations evaluations best_j best_stood wall_time_s machine stop_reason settings_hash; do
    grep -q "^$k " "$T/a/record.txt" && ok || bad "record.txt has $k"
done
grep -q "^generations 3$" "$T/a/record.txt" && grep -q "^evaluations 12$" "$T/a/record.txt" && grep -q "^stop_reason max-iter" "$T/a/record.txt" && ok || bad "record.txt values: $(cat "$T/a/record.txt")"
[ -z "$(find "$T/a" -name '*.tmp')" ] && ok || bad "no temporary files left"
# best.txt is a controller file that reproduces the recorded J
"$S" simulate --controller "$T/a/best.txt" --direction 300 --duration 0.3 --onset 0.1 >"$T/sim" 2>"$T/e" && ok || bad "simulate --controller best.txt: $(cat "$T/e")"
jr=$(awk '$1 == "best_j" { printf "%.6g", $2 }' "$T/a/record.txt")
js=$(awk '{ for (i = 1; i < NF; i++) if ($i == "j") printf "%.6g", $(i + 1) }' "$T/sim")
[ -n "$jr" ] && [ "$jr" = "$js" ] && ok || bad "best.txt J: simulate $js, record $jr"
# the default delays are the paper's; --delay-* reach the controller and the settings hash
grep -q "^delay_feedback  *0.04" "$T/a/best.txt" && grep -q "tau_fb 0.04 tau_trans 0.04" "$T/a/record.txt" && ok || bad "default delays 0.04 in best.txt and record.txt"
"$S" optimize $Q --max-iter 1 --delay-feedback 0.01 --delay-transmission 0.02 --quiet --out "$T/dl" >"$T/o" 2>&1 && ok || bad "optimize with delays: $(cat "$T/o")"
grep -q "^delay_feedback  *0.01" "$T/dl/best.txt" && grep -q "^delay_transmission  *0.02" "$T/dl/best.txt" && grep -q "tau_fb 0.01 tau_trans 0.02" "$T/dl/record.txt" && ok || bad "delays in best.txt and record.txt"
"$S" optimize $Q --max-iter 2 --delay-feedback 0.02 --delay-transmission 0.02 --resume --quiet --out "$T/dl" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "other delays refuse the checkpoint: $(cat "$T/o")"
"$S" optimize $Q --max-iter 3 --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "exists" "$T/o" && ok || bad "existing checkpoint without --resume: exit 1: $(cat "$T/o")"
"$S" optimize $Q --max-iter 3 --quiet --resume --out "$T/a" >"$T/o" 2>&1 && [ ! -s "$T/o" ] && ok || bad "--quiet resume of a finished run: silent exit 0: $(cat "$T/o")"

# SIGTERM: exit 143, a message, a valid checkpoint; --resume ends where a straight run ends
N=12
"$S" optimize $Q --max-iter $N --jobs 1 --out "$T/b" 2>"$T/eb" &
pid=$!
i=0
while [ ! -f "$T/b/checkpoint.bin" ] && [ $i -lt 400 ]; do sleep 0.05; i=$((i + 1)); done
kill -TERM $pid 2>/dev/null
wait $pid; rc=$?
[ $rc -eq 143 ] && ok || bad "SIGTERM: exit $rc, expected 143"
grep -q "interrupted by signal 15 (SIGTERM).*--resume" "$T/eb" && ok || bad "SIGTERM message: $(tail -n 1 "$T/eb")"
grep -q "^stop_reason interrupted" "$T/b/record.txt" && ok || bad "record.txt says interrupted"
g=$(awk '$1 == "generations" { print $2 }' "$T/b/record.txt")
w1=$(awk '$1 == "wall_time_total_s" { print $2 }' "$T/b/record.txt")
c1=$(awk '$1 == "core_time_total_s" { print $2 }' "$T/b/record.txt")
[ -n "$g" ] && [ "$g" -ge 1 ] && [ "$g" -lt $N ] && ok || bad "killed after 1..$((N - 1)) generations (got $g)"
"$S" optimize $Q --max-iter $N --jobs 2 --resume --quiet --out "$T/b" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && ok || bad "--resume after SIGTERM: exit $rc: $(cat "$T/e")"
grep -q "^resumed_from $g$" "$T/b/record.txt" && ok || bad "record.txt resumed_from $g"
# compute totals add up over invocations: total = first invocation's + this one's (wall);
# cores: first x 1 thread + this x 2 threads
awk -v w1="$w1" -v c1="$c1" '$1 == "wall_time_s" { w = $2 } $1 == "wall_time_total_s" { t = $2 }
    $1 == "core_time_total_s" { c = $2 }
    END { d = t - (w1 + w); e = c - (c1 + 2 * w); if (d < 0) d = -d; if (e < 0) e = -e
          exit !(w1 > 0 && w > 0 && c1 == w1 && d < 0.002 && e < 0.003) }' "$T/b/record.txt" \
    && ok || bad "wall/core totals over two invocations: $(grep time "$T/b/record.txt" | tr '\n' ' ') (first $w1 $c1)"
"$S" optimize $Q --max-iter $N --jobs 2 --quiet --out "$T/c" 2>"$T/e" && ok || bad "straight run: $(cat "$T/e")"
for f in checkpoint.bin history.tsv best.txt groups.txt; do
    cmp -s "$T/b/$f" "$T/c/$f" && ok || bad "$f: killed + resumed differs from straight"
done

# refused checkpoints: corrupted, truncated, other settings
mkdir -p "$T/d" "$T/t"
cp "$T/a/checkpoint.bin" "$T/d/checkpoint.bin"
printf 'X' | dd of="$T/d/checkpoint.bin" bs=1 seek=100 conv=notrunc 2>/dev/null
cmp -s "$T/a/checkpoint.bin" "$T/d/checkpoint.bin" && printf 'Y' | dd of="$T/d/checkpoint.bin" bs=1 seek=100 conv=notrunc 2>/dev/null
"$S" optimize $Q --max-iter 4 --resume --quiet --out "$T/d" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "checksum mismatch" "$T/o" && ok || bad "corrupted checkpoint: exit 1 + message: $(cat "$T/o")"
head -c 200 "$T/a/checkpoint.bin" >"$T/t/checkpoint.bin"
"$S" optimize $Q --max-iter 4 --resume --quiet --out "$T/t" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "checkpoint.bin" "$T/o" && ok || bad "truncated checkpoint: exit 1 + message: $(cat "$T/o")"
"$S" optimize $Q --seed 4 --max-iter 4 --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "other seed: exit 1 + message: $(cat "$T/o")"
"$S" optimize --uff $U --direction 330 --duration 0.3 --onset 0.1 --lambda 4 --seed 3 --max-iter 4 --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "other direction: exit 1 + message"
"$S" optimize $Q --max-iter 4 --resume --quiet --out "$T/a" 2>"$T/e" && grep -q "^generations 4$" "$T/a/record.txt" && ok || bad "resume with a larger --max-iter: $(cat "$T/e")"

# uff-candidates: a 3 x 3 grid of 0.2 s runs (the model stands that long), then 1 s runs
# with the paper's printed ratios (the model falls at 0.27 s with them)
"$S" uff-candidates --pmin 2 --pmax 2.2 --step 0.1 --duration 0.2 --t1 0.1 --count 2 --jobs 2 --quiet --out "$T/u" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && ok || bad "uff-candidates: exit $rc: $(cat "$T/e")"
[ "$(wc -l <"$T/u/candidates.tsv")" -eq 10 ] && ok || bad "candidates.tsv: header + 9 rows"
ns=$(awk 'NR > 1 && $3 == 1' "$T/u/candidates.tsv" | wc -l)
[ "$ns" -eq "$(ls "$T/u" | grep -c '^uff_p.*\.txt$')" ] && ok || bad "one u_ff file per run that stood"
if [ "$ns" -ge 2 ]; then
    [ "$(wc -l <"$T/u/selected.tsv")" -eq 3 ] && ok || bad "selected.tsv: header + 2 rows"
    f=$(awk 'NR == 2 { print $5 }' "$T/u/selected.tsv")
    grep -q "^uff glut_med1 " "$T/u/$f" && ok || bad "u_ff file by muscle type"
    "$S" optimize --uff "$T/u/$f" --direction 0 --duration 0.1 --lambda 4 --max-iter 1 --quiet --out "$T/uo" 2>"$T/e" && ok || bad "optimize --uff of a candidate: $(cat "$T/e")"
else
    bad "expected the 0.2 s zero-delay runs to stand (got $ns of 9)"
fi
"$S" uff-candidates --ratios params/controller/zero-delay-p2d2-paper.txt --pmin 2 --pmax 2 --step 0.1 --duration 1 --t1 0.5 --jobs 1 --out "$T/n" >"$T/o" 2>&1; rc=$?
if [ "$(awk 'NR > 1 && $3 == 1' "$T/n/candidates.tsv" | wc -l)" -eq 0 ]; then
    [ $rc -eq 0 ] && grep -q "no run stood" "$T/o" && ok || bad "nothing stands: exit 0 and a message: $(cat "$T/o")"
    [ "$(wc -l <"$T/n/selected.tsv")" -eq 1 ] && ok || bad "nothing stands: empty selected.tsv"
else
    [ $rc -eq 0 ] && ok || bad "uff-candidates 1 s: exit $rc"   # the model learnt to stand
fi

# scripts/delay_continuation.sh: two rungs on a short problem; stage 1 stops once its best
# stood for 1 generation, stage 2 (the last) at its max-iter; the final best.txt has the
# last rung's delays; re-running returns the same result at once (finished stages)
C="--uff $U --direction 300 --template params/controller/default.txt --lambda 4 --jobs 2"
sh scripts/delay_continuation.sh $C --out "$T/cont" --delays "0 0.005" --stage-max-iter 3 \
    --stop-stood 1 --final-max-iter 2 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && ok || bad "delay_continuation: exit $rc: $(cat "$T/o")"
grep -q "^stop_reason stood" "$T/cont/stage_1_tau0/record.txt" && ok || bad "stage 1 stops on --stop-stood"
grep -q "^stop_reason max-iter (2 generations)" "$T/cont/stage_2_tau0.005/record.txt" && ok || bad "last stage runs to its max-iter"
grep -q "^delay_feedback  *0.005" "$T/cont/best.txt" && [ -s "$T/cont/groups.txt" ] && ok || bad "final best.txt with the last delays"
grep -q "controller-template $T/cont/stage_1_tau0/best.txt" "$T/cont/stage_2_tau0.005/record.txt" && ok || bad "stage 2 starts from stage 1's best"
cp "$T/cont/best.txt" "$T/best1.txt"
sh scripts/delay_continuation.sh $C --out "$T/cont" --delays "0 0.005" --stage-max-iter 3 \
    --stop-stood 1 --final-max-iter 2 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o2" 2>&1 \
    && cmp -s "$T/cont/best.txt" "$T/best1.txt" && cmp -s "$T/o" "$T/o2" && ok || bad "re-running a finished ladder changes nothing"
# a rung where nothing stands ends the ladder: exit 1 and a message naming the stage
sh scripts/delay_continuation.sh $C --out "$T/cont2" --delays "0.2" --final-max-iter 1 \
    -- --duration 1.5 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "stage 1 (tau 0.2 s) found no standing candidate" "$T/o" && ok || bad "no standing rung: exit 1 + message: rc $rc $(cat "$T/o")"
sh scripts/delay_continuation.sh --uff $U --out "$T/x" >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "delay_continuation without --direction: exit 2"
# scripts/continuation.sh --amplitudes: the ladder in the translation's size; stage 1 at
# 1 cm (named in its settings), the last at the paper's 3 cm from stage 1's best: the
# settings hash of a direct `optimize` from that best without --amplitude
sh scripts/continuation.sh $C --out "$T/ampc" --amplitudes "0.01 0.03" --stage-max-iter 2 \
    --stop-stood 1 --final-max-iter 1 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "^stage 2 amplitude 0.03: " "$T/o" && ok || bad "continuation --amplitudes: exit $rc: $(cat "$T/o")"
grep -q "settings .*--amplitude 0.01 --rise 0.2 " "$T/ampc/stage_1_amp0.01/record.txt" \
    && ! grep -q -- "--amplitude" "$T/ampc/stage_2_amp0.03/record.txt" && ok || bad "amplitude stages: 0.01 named, 0.03 the paper's"
"$S" optimize --uff $U --direction 300 --controller-template "$T/ampc/stage_1_amp0.01/best.txt" --space log \
    --sigma 0.2 --lambda 4 --jobs 1 --max-iter 1 --duration 0.3 --onset 0.1 --seed 3 --quiet --out "$T/ampd" >"$T/o" 2>&1 \
    && [ "$(grep '^settings_hash' "$T/ampd/record.txt")" = "$(grep '^settings_hash' "$T/ampc/stage_2_amp0.03/record.txt")" ] \
    && ok || bad "stage 2 = optimize from stage 1's best at the paper's size: $(cat "$T/o")"
sh scripts/continuation.sh $C --out "$T/x" --delays 0.01 --amplitudes 0.01 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "not both" "$T/o" && ok || bad "--delays and --amplitudes together: exit 2"
# re-run with larger limits: stage 1, stopped at its max-iter, is left as it is (its
# successor started from its best), the last stage goes on from its checkpoint
sh scripts/continuation.sh $C --out "$T/ampr" --amplitudes "0.01 0.03" --stage-max-iter 1 \
    --stop-stood 5 --final-max-iter 1 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1
cp "$T/ampr/stage_1_amp0.01/best.txt" "$T/ampr_best1"
sh scripts/continuation.sh $C --out "$T/ampr" --amplitudes "0.01 0.03" --stage-max-iter 3 \
    --stop-stood 5 --final-max-iter 2 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "^generations 1$" "$T/ampr/stage_1_amp0.01/record.txt" \
    && cmp -s "$T/ampr/stage_1_amp0.01/best.txt" "$T/ampr_best1" \
    && grep -q "^generations 2$" "$T/ampr/stage_2_amp0.03/record.txt" && ok || bad "continuation re-run: stage 1 kept, last stage resumed: exit $rc: $(cat "$T/o")"
# a stage resumes from the start it was hashed with (its start.txt) even when the best of
# the stage before has changed since (here: edited by hand)
sed 's/^gain knee_extensor .*/gain knee_extensor 1.5 0.5/' "$T/ampr_best1" >"$T/ampr/stage_1_amp0.01/best.txt"
sh scripts/continuation.sh $C --out "$T/ampr" --amplitudes "0.01 0.03" --stage-max-iter 3 \
    --stop-stood 5 --final-max-iter 3 -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "^generations 3$" "$T/ampr/stage_2_amp0.03/record.txt" && ok || bad "continuation: resume from start.txt after the previous best changed: exit $rc: $(cat "$T/o")"
# scripts/study_delayed.sh: the first direction by the ladder, the next one rung at 40 ms
# from its gains; records copied beside best.txt; scripts/study_records.sh sums the rungs
sh scripts/study_delayed.sh --uff $U --root "$T/study" --directions "300 60" --jobs 2 \
    --ladder-args "--lambda 4 --stage-max-iter 2 --stop-stood 1 --final-max-iter 1" \
    -- --duration 0.3 --onset 0.1 --seed 3 >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && ok || bad "study_delayed: exit $rc: $(tail -3 "$T/o")"
[ -d "$T/study/zero/300/stage_8_tau0.04" ] && grep -q "^delay_feedback  *0.04" "$T/study/zero/300/best.txt" && ok || bad "300: 8 rungs, final at 40 ms"
grep -q "controller-template $T/study/zero/300/best.txt" "$T/study/zero/60/record.txt" && grep -q "^delay_transmission  *0.04" "$T/study/zero/60/best.txt" && ok || bad "60 starts from 300's gains at 40 ms"
cmp -s "$T/study/zero/300/record.txt" "$T/study/zero/300/stage_8_tau0.04/record.txt" && ok || bad "300/record.txt is the last rung's"
sh scripts/study_records.sh "$T/study" >"$T/rec" 2>&1 && ok || bad "study_records: $(cat "$T/rec")"
sims=$(find "$T/study" -mindepth 4 -name record.txt | xargs awk '$1 == "evaluations" { s += $2 } END { print s }')
awk -F '\t' -v s="$sims" '$1 == "zero" && $2 == 300 && $3 == 8 { a = 1 } $1 == "zero" && $2 == 60 && $3 == 1 { b = 1 }
    $1 == "total" && $5 == s { c = 1 } END { exit !(a && b && c && s > 0) }' "$T/rec" && ok || bad "study_records rows and total ($sims): $(cat "$T/rec")"
# study_records.sh: a first run left in place with a restart below it counts both; a
# top-level record that is a copy of the restart's counts once (hand-written records)
mkrec() {  # FILE GENERATIONS EVALUATIONS CORE_S BEST_J
    mkdir -p "$(dirname "$1")"
    printf 'generations %s\nevaluations %s\nbest_j %s\nbest_stood 0\nstop_reason max-iter\nwall_time_total_s %s\ncore_time_total_s %s\njobs 1\nmachine m\n' \
        "$2" "$3" "$5" "$4" "$4" >"$1"
    touch "$(dirname "$1")/best.txt"
}
mkrec "$T/rs/u/60/record.txt" 40 720 300 9
mkrec "$T/rs/u/60/restart/record.txt" 20 360 100 7
mkrec "$T/rs/u/90/restart/record.txt" 30 540 200 5
cp "$T/rs/u/90/restart/record.txt" "$T/rs/u/90/record.txt"; touch "$T/rs/u/90/best.txt"
sh scripts/study_records.sh "$T/rs" >"$T/rec2" 2>&1 && ok || bad "study_records on hand-written records: $(cat "$T/rec2")"
awk -F '\t' '$2 == 60 && $3 == 2 && $4 == 60 && $5 == 1080 && $7 == 400 && $8 == 9 { a = 1 }
    $2 == 90 && $3 == 1 && $4 == 30 && $5 == 540 && $7 == 200 { b = 1 }
    $1 == "total" && $4 == 90 && $5 == 1620 && $7 == 600 { c = 1 } END { exit !(a && b && c) }' "$T/rec2" \
    && ok || bad "study_records: own run + restart summed, a copied record counted once: $(cat "$T/rec2")"
# --robust: three runs per candidate (nominal, direction + 1 deg, tolerances / 2); a
# checkpoint made without it is refused
"$S" optimize $Q --max-iter 1 --robust --quiet --out "$T/rb" >"$T/o" 2>&1 && ok || bad "optimize --robust: $(cat "$T/o")"
grep -q "^evaluations 12$" "$T/rb/record.txt" && grep -q "settings .*--robust" "$T/rb/record.txt" && ok || bad "--robust: 12 simulations for lambda 4, recorded in the settings"
"$S" optimize $Q --max-iter 4 --robust --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "--robust refuses a plain checkpoint: $(cat "$T/o")"
# --quiet-stance: each candidate also runs unperturbed; J is the worst of the runs, as
# `stance simulate` finds them with and without the translation
"$S" optimize $Q --max-iter 1 --quiet-stance --quiet --out "$T/qs" >"$T/o" 2>&1 && ok || bad "optimize --quiet-stance: $(cat "$T/o")"
grep -q "^evaluations 8$" "$T/qs/record.txt" && grep -q "settings .*--quiet-stance" "$T/qs/record.txt" && ok || bad "--quiet-stance: 8 simulations for lambda 4, recorded in the settings"
jn=$("$S" simulate --controller "$T/qs/best.txt" --direction 300 --duration 0.3 --onset 0.1 --quiet | awk '{ print $10 }')
ju=$("$S" simulate --controller "$T/qs/best.txt" --direction 300 --duration 0.3 --onset 0.1 --no-perturbation --quiet | awk '{ print $10 }')
jb=$(awk '$1 == "best_j" { print $2 }' "$T/qs/record.txt")
awk -v a="$jn" -v b="$ju" -v j="$jb" 'BEGIN { m = a > b ? a : b; d = j - m; if (d < 0) d = -d; exit !(a != "" && b != "" && a != b && d <= 1e-6 * m) }' \
    && ok || bad "--quiet-stance: best J $jb is not the worst of nominal $jn and unperturbed $ju"
"$S" optimize $Q --max-iter 1 --robust --quiet-stance --quiet --out "$T/rqs" >"$T/o" 2>&1 && grep -q "^evaluations 16$" "$T/rqs/record.txt" && ok || bad "--robust --quiet-stance: 16 simulations for lambda 4: $(cat "$T/o")"
"$S" optimize $Q --max-iter 4 --quiet-stance --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "--quiet-stance refuses a plain checkpoint: $(cat "$T/o")"
# --amplitude / --rise: the translation's size reaches the runs (best.txt's J is that of
# `stance simulate` with the same size, not the paper's), the record and the hash; the
# paper's size given explicitly is the default run (same settings hash)
"$S" optimize $Q --max-iter 1 --amplitude 0.01 --rise 0.3 --quiet --out "$T/amp" >"$T/o" 2>&1 && grep -q "settings .*--onset 0.1 --amplitude 0.01 --rise 0.3 " "$T/amp/record.txt" && ok || bad "optimize --amplitude: $(cat "$T/o")"
ja=$("$S" simulate --controller "$T/amp/best.txt" --direction 300 --duration 0.3 --onset 0.1 --amplitude 0.01 --rise 0.3 --quiet | awk '{ print $10 }')
jp=$("$S" simulate --controller "$T/amp/best.txt" --direction 300 --duration 0.3 --onset 0.1 --quiet | awk '{ print $10 }')
jb=$(awk '$1 == "best_j" { print $2 }' "$T/amp/record.txt")
awk -v a="$ja" -v p="$jp" -v j="$jb" 'BEGIN { d = j - a; if (d < 0) d = -d; exit !(a != "" && a != p && d <= 1e-6 * a) }' \
    && ok || bad "--amplitude 0.01 --rise 0.3: best J $jb, simulate with that size $ja, with the paper's $jp"
"$S" optimize $Q --max-iter 4 --amplitude 0.01 --rise 0.3 --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "--amplitude refuses a checkpoint of the paper's size: $(cat "$T/o")"
"$S" optimize $Q --max-iter 1 --amplitude 0.03 --rise 0.2 --quiet --out "$T/amp3" >"$T/o" 2>&1 \
    && [ "$(grep '^settings_hash' "$T/amp3/record.txt")" = "$(grep '^settings_hash' "$T/a/record.txt")" ] \
    && ! grep -q -- "--amplitude" "$T/amp3/record.txt" && ok || bad "--amplitude 0.03 --rise 0.2: the default settings hash, not named"
"$S" optimize $Q --rise -1 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "rise in" "$T/o" && ok || bad "negative rise: exit 2"
# --limits: recorded in the settings and hashed (a checkpoint made without the stops is
# refused with them); a bad limits file is a clear error before any simulation
"$S" optimize $Q --max-iter 4 --limits params/limits/demers2017.txt --resume --quiet --out "$T/a" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "different settings" "$T/o" && ok || bad "--limits refuses a checkpoint made without: $(cat "$T/o")"
"$S" optimize $Q --max-iter 1 --limits params/limits/demers2017.txt --quiet --out "$T/lim" >"$T/o" 2>&1 && grep -q "settings .*--limits params/limits/demers2017.txt" "$T/lim/record.txt" && ok || bad "optimize --limits: $(cat "$T/o")"
printf 'limit k knee_angle_r -120 -5 10 20 0.25 -1\n' >"$T/lim_bad.txt"
"$S" uff-candidates --pmin 2 --pmax 2 --duration 0.1 --t1 0.05 --limits "$T/lim_bad.txt" --quiet --out "$T/ulim" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "lim_bad.txt:1: limit: TRANSITION must be > 0" "$T/o" && ok || bad "uff-candidates --limits bad file: $(cat "$T/o")"
"$S" optimize $Q --max-iter 1 --limits "$T/lim_bad.txt" --quiet --out "$T/limbad" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "lim_bad.txt:1: limit: TRANSITION must be > 0" "$T/o" && ok || bad "optimize --limits bad file: $(cat "$T/o")"
# --method ros2: fixed steps, named in the settings; best.txt's J reproduced by simulate
"$S" optimize $Q --step 0.001 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "goes with --method ros2" "$T/o" && ok || bad "--step without ros2: exit 2 ($(cat "$T/o"))"
"$S" optimize $Q --method rk4 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "expected dopri5, ros34pw2 or ros2" "$T/o" && ok || bad "--method rk4: exit 2"
"$S" optimize $Q --method ros2 --step 0.02 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "--step 0.02: exit 2"
"$S" optimize $Q --max-iter 2 --jobs 2 --method ros2 --step 0.002 --quiet --out "$T/ros2" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && grep -q -- "--method ros2 --step 0.002" "$T/ros2/best.txt" && ok || bad "optimize --method ros2: exit $rc, settings ($(cat "$T/e"))"
# ros34pw2: error-controlled like dopri5; the settings name it with its tolerances, and
# the run's J reproduces with simulate --method ros34pw2 at the same tolerances
"$S" optimize $Q --max-iter 2 --jobs 2 --method ros34pw2 --rtol 1e-3 --atol 1e-4 --quiet --out "$T/ros3" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && grep -q -- "--method ros34pw2 --rtol 0.001 --atol 0.0001" "$T/ros3/best.txt" && ok || bad "optimize --method ros34pw2: exit $rc, settings ($(cat "$T/e"))"
"$S" simulate --controller "$T/ros3/best.txt" --direction 300 --duration 0.3 --onset 0.1 --method ros34pw2 --rtol 1e-3 --atol 1e-4 >"$T/sim" 2>"$T/e"
jr=$(awk '$1 == "best_j" { printf "%.9g", $2 }' "$T/ros3/record.txt")
js=$(awk '{ for (i = 1; i < NF; i++) if ($i == "j") printf "%.9g", $(i + 1) }' "$T/sim")
[ -n "$jr" ] && [ "$jr" = "$js" ] && ok || bad "ros34pw2 best.txt J: simulate $js, record $jr"
"$S" simulate --controller "$T/ros2/best.txt" --direction 300 --duration 0.3 --onset 0.1 --method ros2 --step 0.002 >"$T/sim" 2>"$T/e"
jr=$(awk '$1 == "best_j" { printf "%.6g", $2 }' "$T/ros2/record.txt")
js=$(awk '{ for (i = 1; i < NF; i++) if ($i == "j") printf "%.6g", $(i + 1) }' "$T/sim")
st=$(awk '{ for (i = 1; i < NF; i++) if ($i == "steps") print $(i + 1) }' "$T/sim")
[ -n "$jr" ] && [ "$jr" = "$js" ] && [ "$st" = 150 ] && ok || bad "ros2 best.txt J: simulate $js ($st steps), record $jr"
cmp -s "$T/ros2/checkpoint.bin" "$T/a/checkpoint.bin" && bad "ros2 and dopri5 searches have the same checkpoint" || ok
"$S" optimize $Q --max-iter 3 --jobs 2 --method ros2 --step 0.002 --quiet --out "$T/ros2" --resume >"$T/o" 2>&1; [ $? -eq 0 ] && grep -q "^generations 3$" "$T/ros2/record.txt" && ok || bad "ros2 search resumes ($(cat "$T/o"))"
"$S" optimize $Q --max-iter 4 --jobs 2 --quiet --out "$T/ros2" --resume >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "resuming a ros2 search with dopri5 is refused (settings hash): $(cat "$T/o")"

# start.txt: the start gains as read when the run began; when the template changes
# afterwards, a resume is refused with a pointer to it, and resuming from start.txt
# ends with the same bytes as a run that was never interrupted
cp "$T/a/best.txt" "$T/tmpl.txt"; cp "$T/a/groups.txt" "$T/groups.txt"
"$S" optimize $Q --max-iter 3 --jobs 2 --quiet --controller-template "$T/tmpl.txt" --out "$T/st_full" >/dev/null 2>&1
"$S" optimize $Q --max-iter 2 --jobs 2 --quiet --controller-template "$T/tmpl.txt" --out "$T/st" >/dev/null 2>&1
[ -s "$T/st/start.txt" ] && grep -q "^# source: stance optimize, the start gains" "$T/st/start.txt" && ok || bad "start.txt written"
awk '$1 == "gain" { print $2, $3 + 0, $4 + 0 }' "$T/tmpl.txt" > "$T/g1"
awk '$1 == "gain" { print $2, $3 + 0, $4 + 0 }' "$T/st/start.txt" > "$T/g2"
cmp -s "$T/g1" "$T/g2" && ok || bad "start.txt has the template's gains: $(diff "$T/g1" "$T/g2" | head -3)"
sed 's/^\(gain [a-z_]* *\)\([0-9.e+-]*\)/\1 7/' "$T/tmpl.txt" > "$T/tmpl2.txt" && mv "$T/tmpl2.txt" "$T/tmpl.txt"
"$S" optimize $Q --max-iter 3 --jobs 2 --quiet --controller-template "$T/tmpl.txt" --out "$T/st" --resume >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "start.txt beside the checkpoint" "$T/o" && ok || bad "changed template: resume refused with a pointer to start.txt ($(cat "$T/o"))"
"$S" optimize $Q --max-iter 3 --jobs 2 --quiet --controller-template "$T/st/start.txt" --out "$T/st" --resume >"$T/o" 2>&1; [ $? -eq 0 ] && ok || bad "resume from start.txt: $(cat "$T/o")"
grep -v '^# settings' "$T/st/best.txt" > "$T/b1"; grep -v '^# settings' "$T/st_full/best.txt" > "$T/b2"
cmp -s "$T/st/checkpoint.bin" "$T/st_full/checkpoint.bin" && cmp -s "$T/b1" "$T/b2" && ok || bad "resumed from start.txt: the same checkpoint and best.txt (but for the settings line naming the template) as the uninterrupted run"

# --setup FILE: the same run (settings hash, checkpoint, best) as its paths given as options
printf 'limits params/limits/demers2017.txt\nposture params/posture/knee_limit.txt\n' >"$T/setup.txt"
"$S" optimize $Q --max-iter 1 --quiet --setup "$T/setup.txt" --out "$T/su1" >"$T/o" 2>&1 && ok || bad "optimize --setup: $(cat "$T/o")"
"$S" optimize $Q --max-iter 1 --quiet --limits params/limits/demers2017.txt --posture params/posture/knee_limit.txt --out "$T/su2" >"$T/o" 2>&1 && ok || bad "optimize --limits --posture: $(cat "$T/o")"
h1=$(awk '$1 == "settings_hash" { print $2 }' "$T/su1/record.txt"); h2=$(awk '$1 == "settings_hash" { print $2 }' "$T/su2/record.txt")
[ -n "$h1" ] && [ "$h1" = "$h2" ] && cmp -s "$T/su1/checkpoint.bin" "$T/su2/checkpoint.bin" && ok || bad "--setup = its paths as options: hash $h1 / $h2, same checkpoint"
h0=$(awk '$1 == "settings_hash" { print $2 }' "$T/a/record.txt")
[ "$h1" != "$h0" ] && ok || bad "--setup changed the settings hash against the defaults ($h1)"
"$S" optimize $Q --max-iter 1 --quiet --setup "$T/nosetup.txt" --out "$T/su3" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "nosetup.txt: no such file" "$T/o" && ok || bad "--setup of a missing file: exit 1 ($(cat "$T/o"))"

cli_end
