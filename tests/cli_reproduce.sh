#!/bin/sh
# The reproduction check of `make check`: evaluates the committed study parameters and
# asserts what the study found. Until the paper's delayed study exists (issue 7) this is
# params/study/zero-delay (see its README: zero-delay default controller, u_ff = 0),
# and it says so. Prints "cli_reproduce: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
S=${STANCE:-./bin/stance}
STUDY=params/study/zero-delay
pass=0; fail=0
T=$(mktemp -d /tmp/stance_cli_repro.XXXXXX) || exit 2
trap 'rm -rf "$T"' EXIT INT TERM
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*" >&2; }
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
# mirrored directions score the same J
awk -F, 'NR > 1 { j[$3] = $10 } END {
    bad = 0
    for (d = 0; d < 360; d += 30) { m = (540 - d) % 360; a = j[d]; b = j[m]
        r = a - b; if (r < 0) r = -r; if (r > 1e-6 * (a > 0 ? a : -a) + 1e-12) bad = 1 }
    exit bad }' "$R" && ok || bad "J(theta) = J(180 - theta)"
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
for f in fig3b fig5 fig6a; do
    grep -q "</svg>" "$T/eval/$f.svg" && ok || bad "$f.svg written"
done
# the delayed study (params/study/README.md): reproduce re-simulates every committed
# controller; the runs and Table 2 equal what was committed (regression, relative 1e-6
# as above: the runs are deterministic, but chaotic enough that another libm could
# move them); and the findings the README states hold
if ls -d params/study/uff_*/ >/dev/null 2>&1; then
    echo "reproduction check on params/study: the delayed study (40 + 40 ms)"
    "$S" reproduce --out "$T/r" --jobs 2 --quiet >"$T/o2" 2>"$T/e2" && ok || bad "reproduce (params/study): $(tail -3 "$T/e2")"
    grep -q "Table 2" "$T/o2" && grep -q "^paper: Simulation" "$T/o2" && ok || bad "reproduce prints the tables beside the paper's"
    R2=$T/r/runs.csv
    cmpcsv "$R2" params/study/expected_runs.csv >"$T/d3" && ok || bad "delayed runs.csv vs expected: $(head -3 "$T/d3")"
    cmpcsv "$T/r/table2.csv" params/study/expected_table2.csv >"$T/d4" && ok || bad "delayed table2.csv vs expected: $(head -3 "$T/d4")"
    # every direction with a controller (its own or its mirror's) stands
    awk -F, 'NR > 1 && $4 != "none" { n++; if ($6 != 1) bad++ } END { exit !(n > 0 && bad == 0) }' "$R2" \
        && ok || bad "a delayed controller falls: $(awk -F, '$4 != "none" && $6 != 1' "$R2" | head -3)"
    # mirrored directions score the same J where both ran
    awk -F, 'NR > 1 && $5 == 1 { j[$3] = $10 } END {
        bad = 0
        for (d in j) { m = (540 - d) % 360; if (!(m in j)) continue; a = j[d]; b = j[m]
            r = a - b; if (r < 0) r = -r; if (r > 1e-6 * (a > 0 ? a : -a) + 1e-12) bad = 1 }
        exit bad }' "$R2" && ok || bad "delayed: J(theta) = J(180 - theta)"
    for f in fig3b fig5 fig6a; do
        grep -q "</svg>" "$T/r/$f.svg" && ok || bad "delayed $f.svg written"
    done
    # the findings: see params/study/README.md, "Checked by make check"
    [ -x tests/study_claims.sh ] || [ -f tests/study_claims.sh ] && { sh tests/study_claims.sh "$T/r" && ok || bad "study claims (tests/study_claims.sh)"; }
else
    # no delayed study yet: reproduce says so and refuses
    "$S" reproduce --out "$T/r" >"$T/o2" 2>&1; rc=$?
    [ $rc -eq 1 ] && grep -q "no controllers" "$T/o2" && ok || bad "reproduce without the paper's study: exit $rc, $(head -2 "$T/o2")"
fi
echo "cli_reproduce: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
