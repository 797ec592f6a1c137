#!/bin/sh
# The reproduction check of `make check`: evaluates the committed study parameters and
# asserts what the studies found: params/study/zero-delay (zero-delay default
# controller, u_ff = 0; its README) and the delayed study in params/study (its README,
# "Checked by make check"). Prints "cli_reproduce: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
STUDY=params/study/zero-delay
cli_begin cli_reproduce cli_repro
echo "reproduction check on $STUDY: the zero-delay default controller, u_ff = 0 (not the paper's delayed study)"

"$S" reproduce --study "$STUDY" --out "$T/eval" --jobs 2 --quiet >"$T/o" 2>"$T/e" && ok || bad "reproduce --study $STUDY: $(tail -3 "$T/e")"
# the tables are printed beside the paper's values
grep -q "^paper: Simulation  *0.698" "$T/o" && ok || bad "Table 1 printed beside the paper's row"
grep -q "^uff_zero" "$T/o" && grep -q "Table 2" "$T/o" && ok || bad "our Table 2 row printed"
R=$T/eval/runs.csv
[ -f "$R" ] && ok || bad "runs.csv written"
# all 12 directions ran and stood
n=$(awk -F, 'NR > 1 && $5 == 1 && $6 == 1' "$R" | wc -l)
[ "$n" -eq 12 ] && ok || bad "stood in $n of 12 directions"
# mirror_check RUNS TOL LABEL: a direction and its mirror 180 - theta (the same
# controller, mirrored) both stand or both fall; standers' J agree within TOL relative,
# fallers' fall times within 0.02 s. The two legs' sums run in different orders, so
# mirrored runs are not bit-identical, and marginal runs part over 5 s.
mirror_check() {
    awk -F, -v tol="$2" 'NR > 1 && $5 == 1 { j[$1, $3] = $10; s[$1, $3] = $6; tf[$1, $3] = $8 } END {
        bad = 0
        for (k in j) { split(k, p, SUBSEP); m = (540 - p[2]) % 360; q = p[1] SUBSEP m
            if (!(q in j)) continue
            if (s[k] != s[q]) { bad = 1; continue }
            r = j[k] - j[q]; if (r < 0) r = -r; a = j[k] > 0 ? j[k] : -j[k]
            if (s[k] == 1 && r > tol * a + 1e-12) bad = 1
            r = tf[k] - tf[q]; if (r < 0) r = -r
            if (s[k] == 0 && r > 0.02) bad = 1 }
        exit bad }' "$1" && ok || bad "$3: mirrored directions stand alike, J(theta) = J(180 - theta)"
}
mirror_check "$R" 1e-6 "zero-delay"
# regression: the numbers equal the committed expected values (relative 1e-6)
cmpcsv() {  # FILE EXPECTED: same labels, numbers within 1e-6 relative
    awk -F, 'NR == FNR { for (i = 1; i <= NF; i++) e[FNR, i] = $i; ne[FNR] = NF; nr = FNR; next }
        { if (NF != ne[FNR]) { print "row " FNR ": " NF " fields"; bad = 1; next }
          for (i = 1; i <= NF; i++) { a = $i; b = e[FNR, i]
            if (a ~ /^[-+0-9.eE]+$/ && b ~ /^[-+0-9.eE]+$/) {
                d = a - b; if (d < 0) d = -d; s = (b < 0 ? -b : b)
                if (d > 1e-6 * s + 1e-9) { print "row " FNR " field " i ": " a " vs " b; bad = 1 } }
            else if (a != b) { print "row " FNR " field " i ": " a " vs " b; bad = 1 } } }
        END { if (FNR != nr) bad = 1; exit bad }' "$2" "$1"
}
cmpcsv "$R" "$STUDY/expected_runs.csv" >"$T/d1" && ok || bad "runs.csv vs expected: $(head -3 "$T/d1")"
cmpcsv "$T/eval/table2.csv" "$STUDY/expected_table2.csv" >"$T/d2" && ok || bad "table2.csv vs expected: $(head -3 "$T/d2")"
# the figures exist and are well-formed enough to open (balanced svg element)
for f in fig3b fig5 fig6a stance; do
    grep -q "</svg>" "$T/eval/$f.svg" && ok || bad "$f.svg written"
done
# the stance map has one cell per run of runs.csv, classed as the run ended
n_s=$(grep -o 'class="cell stood"' "$T/eval/stance.svg" | wc -l)
n_r=$(awk -F, 'NR > 1 && $5 == 1 && $6 == 1' "$R" | wc -l)
[ "$n_s" -eq "$n_r" ] && [ "$(grep -o 'class="cell ' "$T/eval/stance.svg" | wc -l)" -eq 12 ] && ok || bad "stance.svg: $n_s standing cells of 12, runs.csv $n_r"
# --robustness: the zero-delay controller stands in every direction also with the
# direction + 1 deg, with half the tolerances, under a third of the translation, when
# run on to 20 s (4x the duration; its t_fall is the 20 s: it went on) and with its
# gains 0.1 % up and down (it is no fluke); the stance table says R
"$S" reproduce --study "$STUDY" --out "$T/rob" --jobs 2 --robustness --quiet >"$T/or" 2>"$T/er" && ok || bad "reproduce --robustness: $(tail -2 "$T/er")"
head -n 1 "$T/rob/runs.csv" | grep -q ",j,stood_dir_plus1,t_fall_dir_plus1,stood_tol_half,t_fall_tol_half,stood_unperturbed,t_fall_unperturbed,stood_third,t_fall_third,stood_long,t_fall_long,stood_gain_up,t_fall_gain_up,stood_gain_down,t_fall_gain_down,robust$" && ok || bad "runs.csv robustness columns"
n=$(awk -F, 'NR > 1 && $11 == 1 && $13 == 1 && $15 == 1 && $17 == 1 && $19 == 1 && $20 == 20 && $21 == 1 && $23 == 1 && $25 == 1' "$T/rob/runs.csv" | wc -l)
[ "$n" -eq 12 ] && ok || bad "zero-delay robust, standing unperturbed, under 1 cm, to 20 s and with gains x1.001, x0.999 in $n of 12 directions"
# the unperturbed run does not depend on the direction: with one controller in all 12
# directions its column is the same in every row, and it is `simulate --no-perturbation`
awk -F, 'NR > 1 { v[$15 FS $16] = 1 } END { n = 0; for (k in v) n++; exit n != 1 }' "$T/rob/runs.csv" && ok || bad "unperturbed columns equal over the 12 directions"
grep -q "^uff_zero (|u_ff|^2 = 0) *\( *R\)\{12\} *$" "$T/or" && ok || bad "stance table: 12 R: $(grep '^uff_zero' "$T/or")"
[ "$(grep -o 'class="cell robust"' "$T/rob/stance.svg" | wc -l)" -eq 12 ] && ok || bad "stance.svg with --robustness: 12 robust cells"
awk -F, 'NR == FNR { a[FNR] = $1 FS $2 FS $3 FS $4 FS $5 FS $6 FS $7 FS $8 FS $9 FS $10; next }
    { if (a[FNR] != $0) bad = 1 } END { exit bad }' "$T/rob/runs.csv" "$R" && ok || bad "--robustness leaves the nominal columns unchanged"
# a needle in the gains: 2.01's 90 deg controller of paper_40 (1317 generations) stands,
# and falls with all 22 gains x1.001 (at 3.51 s) and x0.999 (3.41 s), as the same
# controller file scaled by scripts/robustness.sh does (its test below); it also falls
# at +1 deg, with halved tolerances, unperturbed, under 1 cm and when run on: "Suahg"
FG=params/study/knee_limit/paper_40/uff_balanced_n2.01/90
if [ -f "$FG/best.txt" ]; then
    mkdir -p "$T/needle/uff_balanced_n2.01"
    cp params/study/knee_limit/paper_40/setup.txt "$T/needle/"
    cp -r "$FG" "$T/needle/uff_balanced_n2.01/"
    "$S" evaluate "$T/needle" --out "$T/needle_out" --jobs 2 --robustness --quiet >"$T/on" 2>"$T/en" && ok || bad "evaluate --robustness, one controller: $(tail -2 "$T/en")"
    awk -F, '$3 == 90 { n++; good = $6 == 1 && $21 == 0 && $22 > 3.35 && $22 < 3.65 && $23 == 0 && $24 > 3.25 && $24 < 3.55 && $25 == 0 }
        END { exit !(good && n == 1) }' "$T/needle_out/runs.csv" \
        && ok || bad "evaluate --robustness: 2.01 at 90 deg stands, falls with gains x1.001 near 3.51 s and x0.999 near 3.41 s ($(grep ',90,' "$T/needle_out/runs.csv"))"
    grep -q "^uff_balanced_n2.01 (|u_ff|^2 = 2.01) *\( *-\)\{3\} *Suahg\( *-\)\{8\} *$" "$T/on" && ok || bad "stance table marks the needle Suahg: $(grep '^uff_balanced' "$T/on")"
    [ "$(grep -o 'class="gain"' "$T/needle_out/stance.svg" | wc -l)" -eq 1 ] && ok || bad "stance.svg: one g mark"
fi

# the delayed study (params/study/README.md): reproduce re-simulates every committed
# controller; the runs and Table 2 equal what was committed (regression, relative 1e-6
# as above: the runs are deterministic, but chaotic enough that another libm or
# compiler could move them); and the findings the README states hold
if ls -d params/study/uff_*/ >/dev/null 2>&1; then
    echo "reproduction check on params/study: the delayed study (40 + 40 ms)"
    "$S" reproduce --out "$T/r" --jobs 2 --quiet >"$T/o2" 2>"$T/e2" && ok || bad "reproduce (params/study): $(tail -3 "$T/e2")"
    grep -q "Table 2" "$T/o2" && grep -q "^paper: Simulation" "$T/o2" && ok || bad "reproduce prints the tables beside the paper's"
    R2=$T/r/runs.csv
    cmpcsv "$R2" params/study/expected_runs.csv >"$T/d3" && ok || bad "delayed runs.csv vs expected: $(head -3 "$T/d3")"
    cmpcsv "$T/r/table2.csv" params/study/expected_table2.csv >"$T/d4" && ok || bad "delayed table2.csv vs expected: $(head -3 "$T/d4")"
    mirror_check "$R2" 1e-6 "delayed"
    for f in fig3b fig5 fig6a; do
        grep -q "</svg>" "$T/r/$f.svg" && ok || bad "delayed $f.svg written"
    done
    # the findings (params/study/README.md, "Checked by make check"):
    # 1. the paper's qualitative claim, which ours shares: passive ankle stiffness alone
    #    cannot hold the body up (0 < relative stiffness 2K/(m g h) < 1; paper 0.21-0.81)
    awk -F, 'NR > 1 { n++; if (!($7 > 0 && $7 < 1)) bad++ } END { exit !(n > 0 && bad == 0) }' "$T/r/table2.csv" \
        && ok || bad "relative ankle stiffness in (0, 1): $(cut -d, -f1,7 "$T/r/table2.csv" | tr '\n' ' ')"
    # 2. ours, against the paper's procedure: the 270 deg controller the delay ladder
    #    found stands on the optimizer's own trajectory only (simulate without output
    #    reproduces the recorded J bit for bit in its printed digits, and so does
    #    evaluate, whose 1 ms rows leave the steps alone); a 1 deg change of direction,
    #    or half the integrator tolerances, and it falls: a chaotic fluke, not a robust
    #    stance
    C270=params/study/uff_p2.70_d2.70/270/best.txt
    if [ -f "$C270" ]; then
        "$S" simulate --setup params/study/setup.txt --controller "$C270" --quiet >"$T/f0" 2>&1
        jr=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' "$C270" | awk '{ printf "%.6g", $1 }')
        js=$(awk '{ for (i = 1; i < NF; i++) if ($i == "j") printf "%.6g", $(i + 1) }' "$T/f0")
        grep -q "^stood 1 " "$T/f0" && [ "$jr" = "$js" ] && ok || bad "270 deg: the optimizer's run stands with J $jr: $(cut -d' ' -f1-10 "$T/f0")"
        je=$(awk -F, '$1 == "uff_p2.70_d2.70" && $3 == 270 && $6 == 1 { printf "%.6g", $10 }' "$R2")
        [ "$je" = "$jr" ] && ok || bad "270 deg: evaluate's J $je, the optimizer's $jr"
        "$S" simulate --setup params/study/setup.txt --controller "$C270" --direction 271 --quiet >"$T/f1" 2>&1
        "$S" simulate --setup params/study/setup.txt --controller "$C270" --rtol 5e-5 --atol 5e-6 --quiet >"$T/f2" 2>&1
        grep -q "^stood 0 " "$T/f1" && grep -q "^stood 0 " "$T/f2" && ok \
            || bad "the 270 deg controller was expected to fall at 271 deg and at tolerances / 2: $(cut -d' ' -f1-4 "$T/f1") | $(cut -d' ' -f1-4 "$T/f2")"
    fi
else
    # no delayed study yet: reproduce says so and refuses
    "$S" reproduce --out "$T/r" >"$T/o2" 2>&1; rc=$?
    [ $rc -eq 1 ] && grep -q "no controllers" "$T/o2" && ok || bad "reproduce without the paper's study: exit $rc, $(head -2 "$T/o2")"
fi
# the 40 + 40 ms study on the knee-limit world (params/study/knee_limit/paper_40, its
# setup.txt naming the stops and the posture; params/study/knee_limit/README.md):
# reproduce takes the world from setup.txt, the runs and Table 2 equal what was
# committed (relative 1e-6), and the stance counts the README states hold
P40=params/study/knee_limit/paper_40
if [ -f "$P40/setup.txt" ]; then
    echo "reproduction check on $P40: 40 + 40 ms, DeMers stops, u_ff balanced at the paper's norms"
    "$S" reproduce --study "$P40" --out "$T/k" --jobs 2 --quiet >"$T/o3" 2>"$T/e3" && ok || bad "reproduce --study $P40: $(tail -3 "$T/e3")"
    grep -q "^world: .*limits params/limits/demers2017.txt.*posture params/posture/knee_limit.txt (study setup.txt)" "$T/o3" \
        && ok || bad "reproduce names the study's world: $(grep '^world' "$T/o3")"
    cmpcsv "$T/k/runs.csv" "$P40/expected_runs.csv" >"$T/d5" && ok || bad "paper_40 runs.csv vs expected: $(head -3 "$T/d5")"
    cmpcsv "$T/k/table2.csv" "$P40/expected_table2.csv" >"$T/d6" && ok || bad "paper_40 table2.csv vs expected: $(head -3 "$T/d6")"
    # mirrored standers oscillate for 5 s: measured up to 2.3e-4 apart in J
    mirror_check "$T/k/runs.csv" 1e-3 "paper_40"
    # evaluate records the optimizer's own trajectory (DOPRI5's rows are interpolated,
    # the steps are those of the unrecorded run): every optimized controller stands or
    # falls as its optimization recorded, with the recorded best J (records.tsv, made by
    # scripts/study_records.sh from the record.txt files), to the 10 digits printed
    awk -F'\t' -v OFS=, 'NR > 1 { print $1, $2, $8, $9 }' "$P40/records.tsv" >"$T/rec40"
    awk -F, 'NR == FNR { j[$1, $2] = $3; s[$1, $2] = $4; next }
        FNR > 1 && $4 == "file" { n++; k = $1 SUBSEP $3
          if (!(k in j)) { bad = 1; next }
          r = $10 - j[k]; if (r < 0) r = -r
          if ($6 != s[k] || r > 2e-9 * j[k]) { bad = 1; print $1, $3, $6, $10, s[k], j[k] } }
        END { exit bad || n < 40 }' "$T/rec40" "$T/k/runs.csv" >"$T/d40" \
        && ok || bad "paper_40: evaluate's stance and J are the optimizer's: $(head -3 "$T/d40")"
    # the paper's claims on the muscle responses that ours share, for every u_ff of the
    # study (fig6b.csv: muscle, u_ff, norm, similarity, max_dir, resultant, half-plane):
    # TFL responds most to lateral translations (human and paper); RFM to backward ones
    # (the paper's model; humans: lateral) and ESP to forward ones (human 30 deg, the
    # paper's model 90); and "even if the body stiffness changes, the trends of the
    # muscle responses remain unchanged": per muscle, the resultant directions of all
    # u_ff within 30 deg of each other (ours: within 26 from 2.01 to 6.39). At 1.00,
    # where 2 of 12 directions fall (after the 70-270 ms window of these measures), ESP's
    # resultant turns to 31.6 deg, towards the human 30: ESP is asserted forward and the
    # 30 deg spread from 2.01 up, and between 30 and 90 deg (the human's and the paper's
    # model's maxima) at every u_ff
    awk -F, 'NR > 1 { n++
        if ($1 == "TFL" && $7 != "rightward" && $7 != "leftward") bad = 1
        if ($1 == "RFM" && $7 != "backward") bad = 1
        if ($1 == "ESP" && $3 >= 2 && $7 != "forward") bad = 1
        if ($1 == "ESP" && !($6 >= 30 && $6 <= 90)) bad = 1 }
        END { exit bad || n < 6 }' "$T/k/fig6b.csv" && ok || bad "paper_40: TFL lateral, RFM backward, ESP forward for every u_ff: $(grep -E '^(TFL|RFM|ESP)' "$T/k/fig6b.csv" | tr '\n' ' ')"
    awk -F, 'NR > 1 && $3 >= 2 { r[$1, ++n[$1]] = $6 }
        END { for (m in n) for (i = 1; i <= n[m]; i++) for (j = 1; j < i; j++) {
                d = r[m, i] - r[m, j]; if (d < 0) d = -d; if (d > 180) d = 360 - d
                if (d > 30) bad = 1 }
              exit bad }' "$T/k/fig6b.csv" && ok || bad "paper_40: resultant directions of a muscle within 30 deg across u_ff"
    # the paper's remark that forward translations are the hard ones ("the projection
    # of the CoM was likely to be beyond the base of support because of the structure
    # of the feet"): for every u_ff that stands in all six, the mean J of 30-90 deg is
    # more than 2 times that of 270-330 deg (ours: 4.9-7.0 against 0.6-1.2 from 2.98
    # up, 4.1-8.6 times; 4.35 against 1.95 at 2.01, 2.2 times); and down to
    # ||u_ff||^2 2.01 the only directions that fall at all are forward ones (30-150 deg;
    # from 2.01 up none falls there; at 1.00, below the bound, only 60/120 fall,
    # after the paper's 1500 generations: params/study/README.md)
    awk -F, 'NR > 1 && $6 == 1 { if ($3 >= 270) { b[$1] += $10; nb[$1]++ } else if ($3 >= 30 && $3 <= 90) { f[$1] += $10; nf[$1]++ } }
        NR > 1 && $2 >= 2 && $6 != 1 && !($3 >= 30 && $3 <= 150) { bad = 1 }
        END { for (u in nb) { if (nb[u] != 3 || nf[u] != 3) continue; n++; if (!(f[u] / 3 > 2 * b[u] / 3)) bad = 1 }
              exit bad || n < 6 }' "$T/k/runs.csv" && ok || bad "paper_40: J of the forward directions > 2 x J of the backward ones, falls only forward"
    # Fig 5, the paper's expectation that ours meets: the P gain of the ankle flexors
    # (soleus; the muscles a backward translation stretches) is larger for backward
    # translations (270-330) than for forward ones (30-90): ours 3.4 against 0.5 of the
    # mean gain, asserted as more than twice. (Its other expectation, a large knee
    # extensor P for backward translations, ours does not meet: params/study/README.md.)
    awk -F, '$1 == "p_ankle_flexor" { if ($2 >= 270) { b += $4; nb++ } else if ($2 >= 30 && $2 <= 90) { f += $4; nf++ } }
        END { exit !(nb == 3 && nf == 3 && b / nb > 2 * f / nf) }' "$T/k/fig5.csv" \
        && ok || bad "paper_40 Fig 5: p_ankle_flexor backward > 2 x forward: $(grep '^p_ankle_flexor' "$T/k/fig5.csv" | tr '\n' ' ')"
    # the stance map shows every run of runs.csv, standing where it stood
    n_c=$(grep -o 'class="cell ' "$T/k/stance.svg" | wc -l); n_rows=$(awk 'NR > 1' "$T/k/runs.csv" | wc -l)
    n_s=$(grep -o 'class="cell stood"' "$T/k/stance.svg" | wc -l); n_r=$(awk -F, 'NR > 1 && $6 == 1' "$T/k/runs.csv" | wc -l)
    [ "$n_c" -eq "$n_rows" ] && [ "$n_s" -eq "$n_r" ] && ok || bad "paper_40 stance.svg: $n_c cells ($n_rows runs), $n_s standing ($n_r)"
    # the stance count per u_ff the README states (file: u_ff name, directions standing)
    while read -r name nstood; do
        case $name in '#'*|'') continue ;; esac
        n=$(awk -F, -v u="$name" 'NR > 1 && $1 == u && $6 == 1' "$T/k/runs.csv" | wc -l)
        [ "$n" -eq "$nstood" ] && ok || bad "paper_40 $name: stands in $n directions, README says $nstood"
    done < "$P40/expected_stood.txt"
    # a finding of params/study/README.md: the 90 deg stander of 6.39 answers the
    # 3 cm push only (stands at 3 cm, falls under 1 cm and under 1 mm, near 3.2 and
    # 3.8 s); the 0 deg one stands under 1 cm too
    sim40() { d40=$1; shift; "$S" simulate --setup "$P40/setup.txt" --controller "$P40/uff_balanced_n6.39/$d40/best.txt" --direction "$d40" --quiet "$@" | awk '{ print $2, $4 }'; }
    r3=$(sim40 90 --amplitude 0.03); r1=$(sim40 90 --amplitude 0.01); rm=$(sim40 90 --amplitude 0.001); r0=$(sim40 0 --amplitude 0.01)
    echo "$r3|$r1|$rm|$r0" | awk -F'|' '{ split($1, a, " "); split($2, b, " "); split($3, c, " "); split($4, d, " ")
        exit !(a[1] == 1 && b[1] == 0 && b[2] > 3.0 && b[2] < 3.4 && c[1] == 0 && c[2] > 3.6 && c[2] < 4.0 && d[1] == 1) }' \
        && ok || bad "paper_40 6.39: 90 deg stands at 3 cm only, 0 deg under 1 cm too (3 cm, 1 cm, 1 mm at 90; 1 cm at 0: $r3 | $r1 | $rm | $r0)"
fi

# Table 2 for the paper's seven norms (params/study/knee_limit/passive_270, made by
# scripts/passive_table.sh): one 270 deg controller per balanced u_ff, all with one gain
# set. With 40 + 40 ms delays no feedback reaches a muscle within the 0-70 ms fit
# window, so the fit depends on u_ff alone: the same folder with every gain 0 must give
# the same K, B and relative stiffness (1e-3 relative, measured 4.2e-4: the samples are
# interpolated within DOPRI5's steps, and the step across 80 ms, where the two runs
# part, holds the last samples of the window; the integrator's tolerance, 1e-5 rad on
# excursions of about 1e-2 rad, allows 1e-3). The runs are
# cut at 0.8 s (the window ends at 0.57 s): the committed table came from 5 s runs, so
# the comparison also shows that the fit does not depend on the run's length.
PS=params/study/knee_limit/passive_270
if [ -f "$PS/expected_table2.csv" ]; then
    echo "passive ankle table on $PS: 7 u_ff, 270 deg, 0-70 ms"
    "$S" evaluate "$PS" --duration 0.8 --out "$T/p" --jobs 2 --quiet >"$T/op" 2>"$T/ep" && ok || bad "evaluate $PS: $(tail -2 "$T/ep")"
    cmpcsv "$T/p/table2.csv" "$PS/expected_table2.csv" >"$T/d7" && ok || bad "passive_270 table2.csv vs expected: $(head -3 "$T/d7")"
    # the paper's claims on Table 2: relative stiffness below one for every u_ff, and
    # ankle stiffness rising with ||u_ff||^2 (ours without the paper's exceptions at
    # 4.97 and 5.95); ours spans less than the paper's 0.208-0.808 (README: 0.182-0.479)
    awk -F, 'NR > 1 { n++; if (!($7 > 0 && $7 < 1)) bad = 1; if (n > 1 && !($2 > pn && $3 > pk)) bad = 1; pn = $2; pk = $3 }
        END { exit bad || n != 7 }' "$T/p/table2.csv" && ok || bad "passive_270: 0 < relative < 1 and K rising with ||u_ff||^2 over 7 u_ff"
    awk '/^gain/ { $3 = 0; $4 = 0 } { print }' "$PS/uff_balanced_n6.39/270/best.txt" >"$T/zero_gain.txt"
    cp "$PS/uff_balanced_n6.39/270/groups.txt" "$T/groups.txt"
    sh scripts/passive_table.sh --setup "$PS/setup.txt" "$T/zero_gain.txt" "$T/pz" \
        params/study/knee_limit/uff/uff_balanced_n*.txt 2>/dev/null && ok || bad "passive_table.sh with zero gains"
    "$S" evaluate "$T/pz" --duration 0.8 --out "$T/pze" --jobs 2 --quiet >/dev/null 2>"$T/epz" && ok || bad "evaluate zero gains: $(tail -2 "$T/epz")"
    awk -F, 'NR == FNR { k[$1] = $3; b[$1] = $4; r[$1] = $7; next }
        FNR > 1 { n++; if (!($1 in k)) { bad = 1; next }
          if ((k[$1] - $3)^2 > (1e-3 * $3)^2 || (b[$1] - $4)^2 > (1e-3 * $4)^2 || (r[$1] - $7)^2 > (1e-3 * $7)^2) bad = 1 }
        END { exit bad || n != 7 }' "$T/p/table2.csv" "$T/pze/table2.csv" \
        && ok || bad "passive_270: K, B, relative stiffness independent of the gains (zero gains, 1e-3)"
    # bad input: a u_ff file without uff lines is refused by name
    printf 'gain x 1 1\n' >"$T/notuff.txt"
    sh scripts/passive_table.sh "$T/zero_gain.txt" "$T/pbad" "$T/notuff.txt" 2>"$T/epb" && bad "passive_table.sh accepted a file without uff lines" \
        || { grep -q "notuff.txt: no 'uff' lines" "$T/epb" && ok || bad "passive_table.sh error names the file: $(cat "$T/epb")"; }
fi

# scripts/robustness.sh on a committed stander (paper_40, 4.02 at 0 deg: stands as
# optimised, with halved tolerances, unperturbed and under 1 cm; falls at 1 deg, 4.34 s,
# and when run on, at 6.50 s): its nominal J is the optimizer's record (computed by
# `optimize`, not by `simulate`), to 1e-6
RB=params/study/knee_limit/paper_40/uff_balanced_n4.02/0
if [ -f "$RB/best.txt" ]; then
    echo "robustness of $RB"
    RBM=params/study/knee_limit/paper_40/uff_balanced_n4.02/180
    STANCE=$S sh scripts/robustness.sh --jobs 2 "$RB" "$RBM" >"$T/rb" 2>"$T/erb" && ok || bad "robustness.sh $RB $RBM: $(cat "$T/erb")"
    want=$(sed -n 's/^# J \([^ ]*\) .*/\1/p' "$RB/best.txt")
    awk -F '\t' -v w="$want" 'NR == 2 { d = $5 - w; if (d < 0) d = -d; good = $2 == 0 && $3 == 1 && $4 == 5 && d <= 1e-6 * w }
        END { exit !(good && NR == 3) }' "$T/rb" && ok || bad "robustness.sh: nominal run stands with the recorded J $want ($(cat "$T/rb"))"
    awk -F '\t' 'NR == 2 { exit !($6 == 0 && $7 > 4.2 && $7 < 4.5 && $8 == 1 && $10 == 1 && $12 == 1 && $13 == 5) }' "$T/rb" \
        && ok || bad "robustness.sh: falls at +1 deg near 4.34 s, stands with halved tolerances, unperturbed and under 1 cm ($(cat "$T/rb"))"
    # the mirrored folder (MIRROR, named 180) runs at 180 deg and scores 0 deg's J (1e-5)
    awk -F '\t' 'NR == 2 { j = $5 } NR == 3 { d = $5 - j; if (d < 0) d = -d; exit !($2 == 180 && $3 == 1 && d <= 1e-5 * j) }' "$T/rb" \
        && ok || bad "robustness.sh: the mirror 180 of 0 deg stands with its J ($(cat "$T/rb"))"
    # run on past 5 s it falls, later than 5 s (its first 5 s are the nominal run's), and
    # its mirror falls with it (mirrored runs agree to 0.2 ms)
    awk -F '\t' 'NR == 2 { t = $15; exit !($14 == 0 && t > 6.3 && t < 6.7) } ' "$T/rb" \
        && ok || bad "robustness.sh: run on to 20 s, falls near 6.50 s ($(cat "$T/rb"))"
    awk -F '\t' 'NR == 2 { t = $15 } NR == 3 { d = $15 - t; if (d < 0) d = -d; exit !($14 == 0 && d < 1e-3) }' "$T/rb" \
        && ok || bad "robustness.sh: the mirror, run on, falls with 0 deg ($(cat "$T/rb"))"
    grep -q "of 2: 2 stand, .*, 2 under 1 cm, 0 to 20 s, 2 with gains x(1+0.001), 2 x(1-0.001)$" "$T/erb" && ok || bad "robustness.sh summary: $(cat "$T/erb")"
    # 4.02's 0 deg stands with all its gains 0.1 % up or down; 2.01's 90 deg, found after
    # 1317 generations, falls both ways (at 3.51 and 3.41 s): a run that did not scale
    # the gains would stand
    awk -F '\t' 'NR == 2 { exit !($16 == 1 && $17 == 5 && $18 == 1 && $19 == 5) }' "$T/rb" \
        && ok || bad "robustness.sh: 4.02 at 0 deg stands with its gains x1.001 and x0.999 ($(cat "$T/rb"))"
    RF=params/study/knee_limit/paper_40/uff_balanced_n2.01/90
    STANCE=$S sh scripts/robustness.sh --jobs 2 "$RF" >"$T/rf" 2>"$T/erf" && ok || bad "robustness.sh $RF: $(cat "$T/erf")"
    awk -F '\t' 'NR == 2 { exit !($3 == 1 && $16 == 0 && $17 > 3.35 && $17 < 3.65 && $18 == 0 && $19 > 3.25 && $19 < 3.55) }' "$T/rf" \
        && ok || bad "robustness.sh: 2.01 at 90 deg stands, falls near 3.51 s with gains x1.001 and near 3.41 s x0.999 ($(cat "$T/rf"))"
    STANCE=$S sh scripts/robustness.sh --horizon 2x "$RB" >/dev/null 2>"$T/erb4"; [ $? -eq 2 ] && grep -q "horizon: expected a positive number" "$T/erb4" && ok || bad "robustness.sh --horizon 2x: usage error"
    STANCE=$S sh scripts/robustness.sh --gain-step 1 "$RB" >/dev/null 2>"$T/erb6"; [ $? -eq 2 ] && grep -q "gain-step: expected a number between 0 and 1" "$T/erb6" && ok || bad "robustness.sh --gain-step 1: usage error"
    STANCE=$S sh scripts/robustness.sh --horizon 0.0 "$RB" >/dev/null 2>"$T/erb5"; [ $? -eq 2 ] && grep -q "horizon: expected a positive number" "$T/erb5" && ok || bad "robustness.sh --horizon 0.0: usage error"
    STANCE=$S sh scripts/robustness.sh "$T" >/dev/null 2>"$T/erb2" && bad "robustness.sh accepted a folder without best.txt" \
        || { grep -q "no best.txt" "$T/erb2" && ok || bad "robustness.sh error names the missing best.txt: $(cat "$T/erb2")"; }
    STANCE=$S sh scripts/robustness.sh --jobs 0 "$RB" >/dev/null 2>"$T/erb3"; [ $? -eq 2 ] && grep -q "expected a positive integer" "$T/erb3" && ok || bad "robustness.sh --jobs 0: usage error"
fi

cli_end
