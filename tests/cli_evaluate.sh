#!/bin/sh
# CLI tests of `stance evaluate` and `stance reproduce` on a tiny synthetic study made
# here (2 u_ff x the 7 optimised directions 270..90, the zero-delay gains of
# params/controller/default.txt with u_ff = 0.02 and 0.05 for every muscle, 0.8 s
# runs): usage and exit codes, the mirrored directions, the files written, the SVGs
# well-formed (xmllint when present; our own reader always checks them inside the
# command) with the expected numbers of charts and polygons, the refusal to compute
# similarities without an experiment file, and with a made-up experiment file (written
# here, never shipped) a similarity of exactly 1 where the experimental vector is the
# simulated one. Also: --jobs 1 and --jobs 2 give the same bytes; reproduce without a
# study says so and exits 1; a study's setup.txt sets the world (the same bytes as the
# options on the command line, which replace its lines with a note; bad lines refused
# with file:line); scripts/merge_study.sh lays out a study, mirrors and copies setup.txt.
# Prints "cli_evaluate: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_evaluate cli_eval
# count PATTERN FILE: occurrences of PATTERN (fixed string) in FILE
count() { grep -o -F "$1" "$2" | wc -l | tr -d ' '; }
# svg_ok FILE: well-formed XML with an <svg> root
svg_ok() {
    if command -v xmllint >/dev/null 2>&1; then xmllint --noout "$1" 2>/dev/null || return 1; fi
    grep -q '<svg xmlns="http://www.w3.org/2000/svg"' "$1" && [ "$(tail -n 1 "$1")" = "</svg>" ]
}

# ---- the synthetic study, in the layout of scripts/merge_study.sh
mk_uff() {  # NAME VALUE
    for d in 270 300 330 0 30 60 90; do
        mkdir -p "$T/study/$1/$d"
        cp params/controller/groups.txt "$T/study/$1/$d/groups.txt"
        { echo "groups groups.txt"
          grep '^gain' params/controller/default.txt | sed 's/#.*//'
          echo "delay_feedback 0"; echo "delay_transmission 0"; echo "uff_all $2"; } > "$T/study/$1/$d/best.txt"
    done
}
mk_uff aa_high 0.05
mk_uff zz_low 0.02
# a direction filled by the merge script from its mirror (60 -> 120), with its marker
mkdir -p "$T/study/aa_high/120"
cp "$T/study/aa_high/60/best.txt" "$T/study/aa_high/60/groups.txt" "$T/study/aa_high/120/"
echo "mirror of 60" > "$T/study/aa_high/120/MIRROR"
mkdir -p "$T/empty/somefolder"
FAST="--duration 0.8 --quiet"

# ---- usage and exit codes
"$S" evaluate --help >"$T/o" 2>&1; [ $? -eq 0 ] && grep -q "usage: stance evaluate" "$T/o" && ok || bad "evaluate --help: exit 0"
"$S" reproduce --help >"$T/o" 2>&1; [ $? -eq 0 ] && grep -q "usage: stance reproduce" "$T/o" && ok || bad "reproduce --help: exit 0"
"$S" --help | grep -q "evaluate" && "$S" --help | grep -q "reproduce" && ok || bad "stance --help lists evaluate and reproduce"
"$S" evaluate >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "no study folder: exit 2"
"$S" evaluate "$T/study" --bogus >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "unknown option" "$T/o" && ok || bad "unknown option: exit 2"
"$S" evaluate "$T/study" --duration 0.6 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "onset + 0.27" "$T/o" && ok || bad "duration shorter than onset + 0.27 s: exit 2"
"$S" evaluate "$T/study" --jobs x >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "non-numeric --jobs: exit 2"
"$S" evaluate "$T/nowhere" $FAST >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "missing study folder: exit 1"
"$S" evaluate "$T/empty" $FAST --out "$T/e_out" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "has no controllers" "$T/o" && [ ! -d "$T/e_out" ] && ok || bad "study without controllers: exit 1, nothing written ($(cat "$T/o"))"
printf 'directions 0 30 60 90 120 150 180 210 240 270 300 330\nESP 1 2 3\n' > "$T/bad_exp.txt"
"$S" evaluate "$T/study" $FAST --experiment "$T/bad_exp.txt" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "bad_exp.txt:2" "$T/o" && ok || bad "bad experiment file: exit 1 naming file:line ($(cat "$T/o"))"
printf 'ESP 1 2 3 4 5 6 7 8 9 10 11 12\n' > "$T/bad_exp2.txt"
"$S" evaluate "$T/study" $FAST --experiment "$T/bad_exp2.txt" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "bad_exp2.txt:1" "$T/o" && ok || bad "experiment values before 'directions': exit 1"
"$S" evaluate "$T/study" $FAST --out /dev/full >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "--out /dev/full: exit 1"
printf 'limit k knee_angle_r -120 -5 10 20 0.25 10\nlimit k knee_angle_l -120 -5 10 20 0.25 10\n' > "$T/lim_dup.txt"
"$S" evaluate "$T/study" $FAST --limits "$T/lim_dup.txt" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q 'lim_dup.txt:2: limit: duplicate name "k"' "$T/o" && ok || bad "evaluate --limits bad file: exit 1 naming file:line ($(cat "$T/o"))"
# reproduce with a data folder that holds no study: says so, exit 1 (from an empty
# folder; the shipped data is found beside the binary, so point --data at one without
# study/)
mkdir -p "$T/nostudy"
for d in params/*/; do
    [ "$(basename "$d")" = study ] || ln -s "$PWD/$d" "$T/nostudy/$(basename "$d")"
done
(cd "$T/empty" && "$SA" --data "$T/nostudy" reproduce >"$T/o" 2>&1); [ $? -eq 1 ] && grep -q "has no controllers yet" "$T/o" && ok || bad "reproduce without a study: exit 1 and says so ($(cat "$T/o"))"

# ---- evaluate without an experiment file
O=$T/out2
"$S" evaluate "$T/study" --duration 0.8 --jobs 2 --out "$O" >"$T/stdout" 2>"$T/stderr"; rc=$?
[ $rc -eq 0 ] && ok || bad "evaluate: exit $rc ($(tail -n 3 "$T/stderr"))"
grep -q "no --experiment file: cosine similarities" "$T/stderr" && ok || bad "refusal to compute similarities is reported"
[ ! -e "$O/table1.txt" ] && [ ! -e "$O/table1.csv" ] && ok || bad "no Table 1 without an experiment file"
for f in runs.csv responses.csv fig6b.txt fig6b.csv table2.txt table2.csv fig5.csv fig3b.svg fig5.svg fig6a.svg; do
    [ -s "$O/$f" ] && ok || bad "$f written"
done
[ "$(wc -l < "$O/runs.csv")" -eq 25 ] && ok || bad "runs.csv: 24 runs"
[ "$(wc -l < "$O/responses.csv")" -eq 145 ] && ok || bad "responses.csv: 24 runs x 6 muscles"
[ "$(grep -c ',file,' "$O/runs.csv")" -eq 14 ] && [ "$(grep -c ',mirror,' "$O/runs.csv")" -eq 9 ] \
    && grep -q '^aa_high,[^,]*,120,merged-mirror,' "$O/runs.csv" && ok || bad "runs.csv: 14 file, 9 mirrored here, 1 merged mirror"
# u_ff sorted by ||u_ff||^2 (35 types: 0.014 before 0.0875), whatever the names
[ "$(sed -n 2p "$O/runs.csv" | cut -d, -f1,2)" = "zz_low,0.014" ] && ok || bad "u_ff sorted by ||u_ff||^2 ($(sed -n 2p "$O/runs.csv"))"
awk -F, 'NR > 1 && ($5 != 1 || $9 < 0.8 - 1e-9) { bad = 1 } END { exit bad }' "$O/runs.csv" && ok || bad "every run ran to 0.8 s"
# Eq 13 values and radar values present for every run and muscle, radar in [0, 1] with a 1 per (u_ff, muscle)
awk -F, 'NR > 1 { if ($6 == "" || $7 == "" || $7 < 0 || $7 > 1) bad = 1; if ($7 == 1) one[$1 "," $3]++ }
         END { n = 0; for (k in one) n++; exit bad || n != 12 }' "$O/responses.csv" && ok || bad "responses.csv: finite values, radar in [0,1], one maximum per u_ff and muscle"
# mirror symmetry of the synthetic study is not assumed; the similarity column is empty
awk -F, 'NR > 1 && $4 != "" { bad = 1 } END { exit bad }' "$O/fig6b.csv" && ok || bad "fig6b.csv: no similarity without an experiment file"
grep -q "human: maximal at 30 deg" "$O/fig6b.txt" && grep -q "maximal at 270-300 deg" "$O/fig6b.txt" && ok || bad "fig6b.txt prints the published statements"
# Table 2: two rows, the mass above the ankles and h as the paper's (72.0 kg, 0.914 m)
awk -F, 'NR > 1 { n++; if ($8 < 71.95 || $8 > 72.1 || $9 < 0.90 || $9 > 0.93 || $10 != 71 || $3 == "" || $7 == "") bad = 1 }
         END { exit bad || n != 2 }' "$O/table2.csv" && ok || bad "table2.csv: 2 rows, m 72.0 kg, h 0.91 m, 71 samples, K and relative stiffness"
# SVGs
for f in fig3b fig5 fig6a; do svg_ok "$O/$f.svg" && ok || bad "$f.svg well-formed"; done
[ "$(count 'class="profile"' "$O/fig3b.svg")" -eq 1 ] && [ "$(count 'class="window"' "$O/fig3b.svg")" -eq 1 ] && ok || bad "fig3b: one profile, one window"
[ "$(count '<polyline class="mean"' "$O/fig5.svg")" -eq 22 ] && [ "$(count 'class="legend"' "$O/fig5.svg")" -eq 22 ] && ok || bad "fig5: 22 lines, 22 legend entries"
[ "$(count 'class="chart"' "$O/fig6a.svg")" -eq 12 ] && [ "$(count 'class="sim"' "$O/fig6a.svg")" -eq 12 ] && [ "$(count 'class="exp"' "$O/fig6a.svg")" -eq 0 ] && ok || bad "fig6a: 2 x 6 charts, 12 simulated polygons, no experimental one"
# fig5: identical gains in every direction and u_ff: s.d. 0, the mean gain of each normalised line is
# gain / mean(22); their mean over the 22 is 1
awk -F, 'NR > 1 && $2 == 270 { s += $4; n++; if ($5 != 0) bad = 1 } END { exit bad || n != 22 || (s / n - 1) > 1e-9 || (1 - s / n) > 1e-9 }' "$O/fig5.csv" && ok || bad "fig5.csv: normalised gains average 1, s.d. 0"

# ---- with a made-up experiment file: ESP's vector is zz_low's simulated one, so its
# similarity is 1; the others are arbitrary positive tuning curves
esp=$(awk -F, '$1 == "zz_low" && $3 == "ESP" { printf " %s", $6 }' "$O/responses.csv")
{ echo "# made up for this test only (not experimental data)"
  echo "source cli_evaluate.sh synthetic vectors"
  echo "directions 0 30 60 90 120 150 180 210 240 270 300 330"
  echo "ESP$esp"
  echo "rect_fem_l 1 0.8 0.5 0.2 0.1 0 0 0.1 0.2 0.5 0.8 0.9"
  echo "TFL 0.9 0.7 0.3 0.1 0.2 0.4 0.6 0.5 0.3 0.2 0.4 1"
  echo "TIB 0 0 0.1 0.4 1 0.6 0.2 0 0 0 0 0"
  echo "SOL 0 0 0 0 0 0 0.1 0.3 0.7 1 0.7 0.3"
  echo "MGS 0.1 0 0 0 0 0 0.1 0.4 0.8 1 0.9 0.4"; } > "$T/exp.txt"
O3=$T/out3
"$S" evaluate "$T/study" --duration 0.8 --jobs 2 --out "$O3" --quiet --experiment "$T/exp.txt" >"$T/stdout3" 2>"$T/stderr3"; rc=$?
[ $rc -eq 0 ] && ok || bad "evaluate --experiment: exit $rc ($(tail -n 3 "$T/stderr3"))"
[ -s "$O3/table1.txt" ] && [ -s "$O3/table1.csv" ] && grep -q "^Table 1" "$T/stdout3" && ok || bad "Table 1 written and printed"
awk -F, '$1 == "ESP" && $2 == "zz_low" { found = 1; if ($4 < 0.999999999) bad = 1 } END { exit bad || !found }' "$O3/fig6b.csv" && ok || bad "ESP similarity 1 where the experimental vector is the simulated one"
awk -F, 'NR > 1 { if ($4 == "" || $4 < -1 || $4 > 1) bad = 1 } END { exit bad }' "$O3/fig6b.csv" && ok || bad "every similarity in [-1, 1]"
# the random row: mean 0 and s.d. 1/sqrt(12) = 0.2887 (closed form, include/stance/evaluate/evaluate.h)
awk -F, '$1 == "random_mean" { for (i = 2; i <= 7; i++) if ($i > 0.005 || $i < -0.005) bad = 1; n++ }
         $1 == "random_sd" { for (i = 2; i <= 7; i++) if ($i > 0.2917 || $i < 0.2857) bad = 1; n++ }
         $1 == "cumulative_distribution" { for (i = 2; i <= 7; i++) if ($i == "" || $i < 0 || $i > 1) bad = 1; n++ }
         END { exit bad || n != 3 }' "$O3/table1.csv" && ok || bad "table1.csv: random mean ~0, s.d. ~0.2887, CDF in [0,1]"
[ "$(count 'class="exp"' "$O3/fig6a.svg")" -eq 12 ] && [ "$(count 'class="similarity"' "$O3/fig6a.svg")" -eq 12 ] && svg_ok "$O3/fig6a.svg" && ok || bad "fig6a with experiment: 12 experimental polygons and 12 similarities"
cmp -s "$O/responses.csv" "$O3/responses.csv" && cmp -s "$O/table2.csv" "$O3/table2.csv" && ok || bad "the experiment file changes no simulated measure"

# ---- determinism: one thread gives the same bytes as two
O4=$T/out4
"$S" evaluate "$T/study" --duration 0.8 --jobs 1 --out "$O4" --quiet --experiment "$T/exp.txt" >/dev/null 2>&1
same=1
for f in runs.csv responses.csv table1.csv fig6b.csv table2.csv fig5.csv fig6a.svg fig5.svg fig3b.svg; do
    cmp -s "$O3/$f" "$O4/$f" || { same=0; echo "  $f differs" >&2; }
done
[ $same -eq 1 ] && ok || bad "--jobs 1 and --jobs 2 write the same files"

# ---- the study's setup.txt: the world its controllers were optimised under
cp -R "$T/study" "$T/study_s"
printf '# the world of this study\nposture params/posture/knee_locked.txt\nlimits params/limits/demers2017.txt\n' > "$T/study_s/setup.txt"
"$S" evaluate "$T/study_s" --duration 0.8 --jobs 2 --out "$T/out_s" >/dev/null 2>"$T/stderr_s"; rc=$?
[ $rc -eq 0 ] && ok || bad "evaluate with setup.txt: exit $rc ($(tail -n 3 "$T/stderr_s"))"
grep -q "^world: model params/model/gait2392_70, limits params/limits/demers2017.txt, contact params/contact, posture params/posture/knee_locked.txt (study setup.txt)" "$T/stderr_s" \
    && ok || bad "evaluate names the world of setup.txt ($(head -n 2 "$T/stderr_s"))"
"$S" evaluate "$T/study" $FAST --jobs 2 --out "$T/out_x" --posture params/posture/knee_locked.txt --limits params/limits/demers2017.txt >/dev/null 2>&1
for f in runs.csv responses.csv table2.csv; do
    cmp -s "$T/out_s/$f" "$T/out_x/$f" && ok || bad "setup.txt gives the same $f as the options on the command line"
done
cmp -s "$T/out_s/runs.csv" "$O/runs.csv" && bad "setup.txt's world is not the default one (runs.csv equal)" || ok
"$S" evaluate "$T/study_s" $FAST --jobs 2 --out "$T/out_o" --posture params/posture/quiet_stance.txt >/dev/null 2>"$T/stderr_o"
grep -q "note: --posture params/posture/quiet_stance.txt replaces params/posture/knee_locked.txt of $T/study_s/setup.txt" "$T/stderr_o" \
    && ok || bad "an option given replaces setup.txt's line, with a note ($(cat "$T/stderr_o"))"
"$S" evaluate "$T/study" $FAST --jobs 2 --out "$T/out_l" --limits params/limits/demers2017.txt >/dev/null 2>&1
cmp -s "$T/out_o/runs.csv" "$T/out_l/runs.csv" && ok || bad "--posture over setup.txt keeps setup.txt's limits"
printf 'limits params/limits/demers2017.txt\nposter params/posture/knee_locked.txt\n' > "$T/study_s/setup.txt"
"$S" evaluate "$T/study_s" $FAST --out "$T/out_b" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "study_s/setup.txt:2: unknown key 'poster'" "$T/o" && [ ! -d "$T/out_b" ] \
    && ok || bad "bad setup.txt: exit 1 naming file:line, nothing written ($(cat "$T/o"))"
"$S" reproduce --study "$T/study_s" --out "$T/out_b" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "setup.txt:2: unknown key" "$T/o" \
    && ok || bad "reproduce: bad setup.txt: exit 1 naming file:line ($(cat "$T/o"))"
printf 'posture %s/none.txt\n' "$T" > "$T/study_s/setup.txt"
"$S" evaluate "$T/study_s" $FAST --out "$T/out_b" >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "$T/none.txt" "$T/o" \
    && ok || bad "setup.txt naming a missing posture: exit 1 naming it ($(cat "$T/o"))"

# ---- scripts/merge_study.sh: the layout above, the mirror, setup.txt carried over
for d in 270 300; do
    mkdir -p "$T/root/u1/$d"
    cp "$T/study/aa_high/$d/best.txt" "$T/study/aa_high/$d/groups.txt" "$T/root/u1/$d/"
    printf 'gen\tbest_j\n1\t5\n' > "$T/root/u1/$d/history.tsv"
    printf 'best_j 5\nbest_stood 1\ngenerations 1\nstop_reason max-iter\n' > "$T/root/u1/$d/record.txt"
done
printf 'posture params/posture/knee_locked.txt\n' > "$T/root/setup.txt"
sh scripts/merge_study.sh "$T/root" "$T/merged" 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && cmp -s "$T/root/u1/270/best.txt" "$T/merged/u1/270/best.txt" && [ ! -e "$T/merged/u1/270/MIRROR" ] \
    && ok || bad "merge_study: exit $rc, best.txt copied, 270 is its own mirror ($(cat "$T/o"))"
cmp -s "$T/root/u1/300/best.txt" "$T/merged/u1/240/best.txt" && grep -q "^mirror of 300" "$T/merged/u1/240/MIRROR" \
    && [ ! -e "$T/merged/u1/240/record.txt" ] && ok || bad "merge_study: 240 is the mirror of 300"
cmp -s "$T/root/setup.txt" "$T/merged/setup.txt" && ok || bad "merge_study: setup.txt copied"
[ "$(awk -F '\t' '$1 == 270 { print $2, $3, $4 }' "$T/merged/u1/index.tsv")" = "optimized 5 1" ] && ok || bad "merge_study: index.tsv ($(cat "$T/merged/u1/index.tsv"))"
# an interrupted run merges with a warning that says whether its checkpoint can resume it
sed -i 's/^stop_reason .*/stop_reason interrupted (rerun with --resume)/' "$T/root/u1/270/record.txt"
sh scripts/merge_study.sh "$T/root" "$T/merged" 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && grep -q "u1/270 has not finished (interrupted (rerun with --resume); no checkpoint.bin: it cannot be resumed" "$T/o" \
    && ! grep -q "u1/300" "$T/o" && ok || bad "merge_study: interrupted without a checkpoint: a warning saying so (exit $rc, $(cat "$T/o"))"
: > "$T/root/u1/270/checkpoint.bin"
sh scripts/merge_study.sh "$T/root" "$T/merged" 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && grep -q "u1/270 has not finished (.*; its checkpoint.bin is there: --resume continues it)" "$T/o" \
    && ok || bad "merge_study: interrupted with a checkpoint: a warning saying so (exit $rc, $(cat "$T/o"))"
rm -f "$T/root/u1/270/checkpoint.bin"
sed -i 's/^stop_reason .*/stop_reason max-iter/' "$T/root/u1/270/record.txt"

# ---- scripts/study_jobs.sh --start-from: the next u_ff starts, direction by direction,
# from a finished one's best (u1 above), through a snapshot that a resume keeps
cp params/study/knee_limit/uff/uff_balanced_n4.97.txt "$T/u2.txt"
sh scripts/study_jobs.sh --out "$T/root" --start-from u1 --directions "270 300" "$T/u2.txt" -- --max-iter 5 >"$T/jobs" 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && [ "$(wc -l < "$T/jobs")" -eq 2 ] \
    && grep -q -- "--direction 300 --out $T/root/u2/300 --jobs 1 --resume --controller-template $T/root/starts/u1/300/best.txt --max-iter 5$" "$T/jobs" \
    && ok || bad "study_jobs --start-from: exit $rc, lines: $(cat "$T/jobs") $(cat "$T/o")"
cmp -s "$T/root/u1/300/groups.txt" "$T/root/starts/u1/300/groups.txt" \
    && [ "$(grep -v '^groups' "$T/root/starts/u1/300/best.txt")" = "$(grep -v '^groups' "$T/root/u1/300/best.txt")" ] \
    && grep -q '^groups groups.txt$' "$T/root/starts/u1/300/best.txt" && ok || bad "study_jobs: the snapshot holds the source's controller and groups"
"$S" simulate --controller "$T/root/starts/u1/270/best.txt" --duration 0.05 --out "$T/snap_sim" >/dev/null 2>"$T/o" \
    && ok || bad "study_jobs: the snapshot is a controller file simulate reads ($(tail -2 "$T/o"))"
cp "$T/root/starts/u1/300/best.txt" "$T/snap_before"
echo "# changed after the snapshot" >> "$T/root/u1/300/best.txt"
sh scripts/study_jobs.sh --out "$T/root" --start-from u1 --directions 300 "$T/u2.txt" >"$T/jobs2" 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && cmp -s "$T/snap_before" "$T/root/starts/u1/300/best.txt" && grep -q "kept the snapshot" "$T/o" \
    && ok || bad "study_jobs: an existing snapshot is kept, with a warning (exit $rc, $(cat "$T/o"))"
sh scripts/study_jobs.sh --out "$T/root" --start-from u1 --directions 0 "$T/u2.txt" >"$T/jobs3" 2>"$T/o"; rc=$?
[ $rc -ne 0 ] && grep -q "$T/root/u1/0 has no best.txt" "$T/o" && ok || bad "study_jobs: a direction the source lacks is refused by name (exit $rc, $(cat "$T/o"))"
sed -i 's/^stop_reason .*/stop_reason running/' "$T/root/u1/270/record.txt"
rm -rf "$T/root/starts/u1/270"
sh scripts/study_jobs.sh --out "$T/root" --start-from u1 --directions 270 "$T/u2.txt" >/dev/null 2>"$T/o"; rc=$?
[ $rc -eq 0 ] && grep -q "u1/270 has not finished" "$T/o" && ok || bad "study_jobs: an unfinished source is a warning (exit $rc, $(cat "$T/o"))"
sh scripts/study_jobs.sh --out "$T/root" --start-from u1 "$T/u2.txt" -- --controller-template x.txt >/dev/null 2>"$T/o"; rc=$?
[ $rc -eq 2 ] && grep -q "give one" "$T/o" && ok || bad "study_jobs: --start-from with a template: exit 2 ($rc, $(cat "$T/o"))"

cli_end
