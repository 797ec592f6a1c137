#!/bin/sh
# CLI tests of `stance simulate` (short runs, --duration 0.3): the default, the paper's
# condition (the study's 40 + 40 ms controller for --uff-norm and the direction, on the
# study's world) and --zero-delay (the zero-delay controller on the default world, which
# the checks below use); usage
# and exit codes, write errors, the output files as Storage tables with the expected
# columns, summary.txt, and values checked against independent computations —
#  - platform.sto against Eq 6 computed here (3 cm in 200 ms, 10s^3 - 15s^4 + 6s^5,
#    direction cos(theta) right (+Z) + sin(theta) forward (+X)) for two directions, and
#    scaled for --amplitude 0.012 --rise 0.15 (the paper's size given explicitly must
#    give the default run's bits);
#  - the floor's vertical force at t = 0 against the body weight (bodies.txt masses);
#  - com.sto at t = 0 against `stance fk` of the posture file, and at every row against
#    `stance fk` of the written states.sto (which `stance fk` reads by its state paths);
#  - the number of fiber_length states against the model folder's tendons: the default
#    model has no tendons.txt (all 70 compliant), the rigid-tendon one lists 22 rigid,
#    the muscles with l_ts < l_opt;
# --no-perturbation keeps the floor at 0; two identical runs write identical files.
# Nothing here needs the model to stand: every check uses the rows the run produced.
# Prints "cli_simulate: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
M=params/model/gait2392_70
P=params/posture/quiet_stance.txt
cli_begin cli_simulate cli_sim
trap 'chmod -R u+w "$T" 2>/dev/null; rm -rf "$T"' EXIT INT TERM
# body FILE: the label line and data rows of a Storage file
body() { awk 's { print; next } $0 == "endheader" { s = 1 }' "$1"; }
# col FILE LABEL: that column's values, one per data row
col() {
    body "$1" | awk -F '\t' -v L="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == L) c = i; if (!c) exit 1; next } { print $c }'
}
# storage_ok FILE NCOL: a version-1 Storage table: nRows/nColumns match the body, every
# row has NCOL numeric fields (no NaN, no Inf), time non-decreasing
storage_ok() {
    awk -F '\t' -v want="$2" '
        BEGIN { num = "^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$"; st = 0 }
        st == 0 { if ($0 ~ /^nRows=/) nr = substr($0, 7); if ($0 ~ /^nColumns=/) nc = substr($0, 10)
                  if ($0 ~ /^inDegrees=no$/) deg = 1; if ($0 == "endheader") st = 1; next }
        st == 1 { if (NF != want || $1 != "time") { print "labels: " NF; bad = 1 } st = 2; next }
        { rows++; if (NF != want) { print "row " rows ": " NF " fields"; bad = 1 }
          for (i = 1; i <= NF; i++) if ($i !~ num) { print "row " rows " field " i ": " $i; bad = 1 }
          if (rows > 1 && $1 + 0 < prev) { print "time decreases at row " rows; bad = 1 } prev = $1 + 0 }
        END { if (st != 2 || nr != rows || nc != want || !deg || rows < 2) { print "header: nRows " nr " nColumns " nc " rows " rows; bad = 1 }
              exit bad }' "$1"
}

# ---- usage and exit codes
"$S" simulate --help >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "usage: stance simulate" "$T/o" && grep -q "here and now:" "$T/o" && grep -q "^Examples:" "$T/o" && ok || bad "--help: exit 0, usage, the controller in use"
"$S" --help | grep -q "simulate" && ok || bad "stance --help lists simulate"
"$S" simulate --bogus >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "unknown option" "$T/o" && ok || bad "unknown option: exit 2"
"$S" simulate --method leapfrog >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "unknown method: exit 2"
"$S" simulate --duration abc >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "non-numeric duration: exit 2"
"$S" simulate --duration -1 >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "negative duration: exit 2"
"$S" simulate --out >"$T/o" 2>&1; [ $? -eq 2 ] && ok || bad "--out without a value: exit 2"
"$S" simulate --amplitude -0.01 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "amplitude must be" "$T/o" && ok || bad "negative amplitude: exit 2"
"$S" simulate --rise 0 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "rise must be" "$T/o" && ok || bad "zero rise: exit 2"
printf '# a controller file with a bad second line\nbogus 1 2\n' >"$T/bad_ctl.txt"
"$S" simulate --controller "$T/bad_ctl.txt" --duration 0.01 >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "bad_ctl.txt:2" "$T/o" && ok || bad "bad controller: exit 1 naming file:line ($(cat "$T/o"))"
"$S" simulate --posture "$T/missing.txt" --duration 0.01 >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "missing posture: exit 1"
"$S" simulate --model "$T/nomodel" --duration 0.01 >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "missing model: exit 1"
"$S" simulate --duration 0.01 --out "$T/no/such/dir" >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "--out under a missing parent: exit 1"
"$S" simulate --duration 0.01 --out /dev/full >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "--out /dev/full (not a folder): exit 1"
"$S" simulate --duration 0.01 --quiet >/dev/full 2>"$T/e"; [ $? -eq 1 ] && ok || bad "summary line to /dev/full: exit 1"
# tables that would not fit in memory are refused before anything runs or is written
# (1 s at 1e-6 s: 10^6 rows of 403 numbers on the study's model, whose 22 rigid tendons
# have no fiber length, 3 GiB; the limit is 1 GiB)
"$S" simulate --duration 1 --output-dt 1e-6 --out "$T/huge" >"$T/o" 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "output-dt 1e-06: 1000003 rows for 1 s need 3 GiB .* more than the 1 GiB allowed" "$T/o" \
    && [ ! -e "$T/huge" ] && ok || bad "--output-dt 1e-6 over 1 s: exit 1 before the run, no folder (exit $rc: $(cat "$T/o"))"
if [ "$(id -u)" != 0 ]; then    # root writes into read-only folders
    mkdir "$T/ro" && chmod a-w "$T/ro"
    "$S" simulate --duration 0.01 --quiet --out "$T/ro" >"$T/o" 2>&1; [ $? -eq 1 ] && ok || bad "read-only --out: exit 1"
fi

# a numerical blow-up (the pelvis at its Euler singularity, pelvis_list = 90 deg): reported
# on stderr with its time, blowup 1, scored as a fall, exit 0
sed 's/^coordinate pelvis_list .*/coordinate pelvis_list 1.5707963267948966/' $P >"$T/singular.txt"
"$S" simulate --posture "$T/singular.txt" --duration 0.05 --quiet --out "$T/blow" >"$T/o" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && grep -q "blow-up at t = " "$T/e" && grep -q '^blowup 1$' "$T/blow/summary.txt" \
    && grep -q '^stood 0$' "$T/blow/summary.txt" && grep -q '^stood 0 ' "$T/o" && ok || bad "blow-up: exit $rc, $(cat "$T/e")"

# ---- the runs: 270 deg twice (determinism), 45 deg, no perturbation
run() {  # run NAME OPTIONS...: writes $T/NAME/, stdout in $T/NAME.out
    n=$1; shift
    "$S" simulate --zero-delay --duration 0.3 --onset 0.02 --quiet --out "$T/$n" "$@" >"$T/$n.out" 2>"$T/$n.err"
    r=$?
    [ $r -eq 0 ] && ok || bad "run $n: exit $r: $(cat "$T/$n.err")"
}
run a --direction 270
run b --direction 270
run c --direction 45
run d --no-perturbation
run amp --direction 120 --amplitude 0.012 --rise 0.15
run paper --direction 270 --amplitude 0.03 --rise 0.2
R22=params/model/gait2392_70_rigid22
run r22 --direction 270 --model $R22

# ---- files, columns, summary
nq=$(grep -c '^coordinate ' $P)
nmtu=$(grep -c '^muscle ' $M/muscles.txt)
# elastic tendons: all of them in the default model (it has no tendons.txt)
[ ! -e $M/tendons.txt ] && ok || bad "$M has a tendons.txt"
nlm=$nmtu
[ "$nmtu" = 70 ] && [ "$nq" -ge 15 ] && ok || bad "expected 70 muscles and >= 15 coordinates, got $nmtu, $nq"
for f in states:$((1 + 2 * nq + nmtu + nlm)) activations:$((1 + nmtu)) controls:$((1 + nmtu)) \
         muscle_forces:$((1 + nmtu)) contact:15 platform:7 com:7; do
    name=${f%%:*}; nc=${f#*:}
    out=$(storage_ok "$T/a/$name.sto" "$nc" 2>&1) && ok || bad "$name.sto is not a Storage table of $nc columns: $out"
done
for l in /jointset/knee_r/knee_angle_r/value /jointset/knee_r/knee_angle_r/speed \
         /jointset/ground_pelvis/pelvis_ty/value /jointset/back/lumbar_extension/speed \
         /forceset/soleus_r/activation /forceset/soleus_r/fiber_length /forceset/glut_max1_l/activation; do
    col "$T/a/states.sto" "$l" >/dev/null && ok || bad "states.sto has no column $l"
done
col "$T/a/states.sto" /forceset/glut_max1_l/fiber_length >/dev/null && ok || bad "compliant glut_max1_l has no fiber_length state"
n=$(body "$T/a/states.sto" | head -n 1 | tr '\t' '\n' | grep -c '/fiber_length$')
[ "$n" = "$nlm" ] && ok || bad "fiber_length states: $n, the model has $nlm compliant tendons"
# the rigid-tendon model: a fiber_length state for each compliant tendon of its folder,
# which are the muscles whose tendon slack length is not shorter than their optimal
# fiber length (the rule `stance import --rigid-tendons 1` made it with)
n22=$(grep -c '^tendon [^ ]* compliant$' $R22/tendons.txt)
nrule=$(awk '$1 == "optimal_fiber_length" { lo = $2 } $1 == "tendon_slack_length" { if ($2 + 0 >= lo + 0) n++ } END { print n + 0 }' $R22/muscles.txt)
[ "$n22" = 48 ] && [ "$nrule" = 48 ] && ok || bad "$R22: $n22 compliant tendons, $nrule by the rule, expected 48"
n=$(body "$T/r22/states.sto" | head -n 1 | tr '\t' '\n' | grep -c '/fiber_length$')
[ "$n" = 48 ] && ok || bad "rigid-tendon model: $n fiber_length states, expected 48"
col "$T/r22/states.sto" /forceset/glut_max1_l/fiber_length >/dev/null && bad "rigid-tendon glut_max1_l has a fiber_length state" || ok
grep -q '^inDegrees=no$' "$T/a/states.sto" && ok || bad "states.sto: inDegrees=no"
awk '$1 == "muscle" { print $2 }' $M/muscles.txt >"$T/names"
for name in activations controls muscle_forces; do
    body "$T/a/$name.sto" | head -n 1 | tr '\t' '\n' | tail -n +2 | cmp -s - "$T/names" && ok || bad "$name.sto columns are not the muscles in model order"
done
for l in foot_r_ground_force_vx foot_r_ground_force_vy foot_r_ground_force_vz foot_r_ground_force_px \
         foot_r_ground_force_py foot_r_ground_force_pz foot_r_ground_torque_y foot_l_ground_force_vy; do
    col "$T/a/contact.sto" "$l" >/dev/null && ok || bad "contact.sto has no column $l"
done
for k in stood t_fall j_fail j_pos j steps rejected evaluations muscle_faults blowup integrator_status \
         com_min wall_s sim_per_wall direction onset duration amplitude rise controller posture \
         method rtol atol step; do
    grep -q "^$k [^ ]" "$T/a/summary.txt" && ok || bad "summary.txt has no key $k"
done
# the stdout line: the format, and the values of summary.txt
line=$(cat "$T/a.out")
echo "$line" | grep -Eq '^stood [01] t_fall [^ ]+ j_fail [^ ]+ j_pos [^ ]+ j [^ ]+ steps [0-9]+ evaluations [0-9]+ wall_s [^ ]+ rate [^ ]+$' && ok || bad "summary line format: $line"
set -- $line
[ "$2" = "$(awk '$1 == "stood" { print $2 }' "$T/a/summary.txt")" ] && [ "${12}" = "$(awk '$1 == "steps" { print $2 }' "$T/a/summary.txt")" ] \
    && [ "${14}" = "$(awk '$1 == "evaluations" { print $2 }' "$T/a/summary.txt")" ] && ok || bad "summary line vs summary.txt"
# rows at t = 0 and every 0.01 s, the last at the end of the run (t_fall or the duration)
r=$(col "$T/a/com.sto" time | awk -v tf="$(awk '$1 == "t_fall" { print $2 }' "$T/a/summary.txt")" '
    { t[NR] = $1 } END { b = 0
        for (i = 1; i < NR; i++) { d = t[i] - 0.01 * (i - 1); if (d < 0) d = -d; if (d > 1e-9) b = 1 }
        d = t[NR] - tf; if (d < 0) d = -d; if (d > 1e-9) b = 1
        if (t[NR] - t[NR - 1] > 0.01 + 1e-9 || t[NR] <= t[NR - 1]) b = 1
        print b, NR, t[NR] }')
[ "${r%% *}" = 0 ] && ok || bad "row times: every 0.01 s, then the final time (bad, rows, last: $r)"

# ---- Eq 6: platform displacement and velocity, two directions
eq6() {  # eq6 DIR THETA_DEG ONSET [AMPLITUDE RISE]: worst |error| of platform.sto against Eq 6
    paste "$(col_file "$1" time)" "$(col_file "$1" platform_x)" "$(col_file "$1" platform_y)" \
          "$(col_file "$1" platform_z)" "$(col_file "$1" platform_vx)" "$(col_file "$1" platform_vz)" |
    awk -v th="$2" -v t0="$3" -v A="${4:-0.03}" -v R="${5:-0.2}" '
        { s = ($1 - t0) / R; if (s < 0) s = 0; if (s > 1) s = 1
          y = A * (10 * s^3 - 15 * s^4 + 6 * s^5)
          v = (s > 0 && s < 1) ? A * (30 * s^2 - 60 * s^3 + 30 * s^4) / R : 0
          a = th * 3.14159265358979323846 / 180
          e[1] = $2 - y * sin(a); e[2] = $3; e[3] = $4 - y * cos(a)
          e[4] = $5 - v * sin(a); e[5] = $6 - v * cos(a)
          for (i = 1; i <= 5; i++) { d = e[i] < 0 ? -e[i] : e[i]; if (d > w) w = d }
          if (s > 0 && s < 1) inside++ }
        END { printf "%.3g %d\n", w, inside }'
}
col_file() { f="$T/col.$(basename "$1").$2"; col "$1/platform.sto" "$2" >"$f"; echo "$f"; }
for run_dir in a:270 c:45; do
    r=$(eq6 "$T/${run_dir%%:*}" "${run_dir#*:}" 0.02)
    set -- $r
    awk -v w="$1" 'BEGIN { exit !(w < 1e-12) }' && [ "$2" -ge 3 ] && ok || bad "platform.sto vs Eq 6 at ${run_dir#*:} deg: worst $1 m (m/s), $2 rows inside the ramp"
done
r=$(eq6 "$T/amp" 120 0.02 0.012 0.15); set -- $r
awk -v w="$1" 'BEGIN { exit !(w < 1e-12) }' && [ "$2" -ge 3 ] && ok || bad "platform.sto vs Eq 6 scaled to 1.2 cm in 150 ms: worst $1 m (m/s), $2 rows inside the ramp"
awk '$1 == "amplitude" { a = $2 } $1 == "rise" { r = $2 } END { exit !(a == 0.012 && r == 0.15) }' "$T/amp/summary.txt" && ok || bad "summary.txt: amplitude and rise of run amp"
for f in states activations controls muscle_forces contact platform com; do
    cmp -s "$T/a/$f.sto" "$T/paper/$f.sto" && ok || bad "--amplitude 0.03 --rise 0.2: $f.sto differs from the default run"
done
n=$(body "$T/d/platform.sto" | tail -n +2 | awk '{ for (i = 2; i <= NF; i++) if ($i != 0) n++ } END { print n + 0 }')
[ "$n" = 0 ] && ok || bad "--no-perturbation: $n non-zero platform values"
grep -q '^perturbation 0$' "$T/d/summary.txt" && ok || bad "--no-perturbation: summary says perturbation 0"

# ---- the floor carries the body weight at t = 0
W=$(awk '$1 == "body" { m += $3 } END { printf "%.17g", m * 9.80665 }' $M/bodies.txt)
fy=$(body "$T/a/contact.sto" | awk -F '\t' 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /_ground_force_vy$/) c[i] = 1; next }
                                   NR == 2 { for (i in c) s += $i; printf "%.17g", s; exit }')
awk -v f="$fy" -v w="$W" 'BEGIN { d = f - w; if (d < 0) d = -d; exit !(d <= 0.005 * w) }' && ok || bad "vertical floor force at t = 0: $fy N, weight $W N"
# at t = 0 the posture is in static balance: the centre of pressure of both feet together
# (their COPs weighted by their vertical forces) is under the mass center (within 1 mm)
cop=$(body "$T/a/contact.sto" | awk -F '\t' 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i ~ /_ground_force_vy$/) fy[i] = 1 }; next }
        NR == 2 { for (i in fy) { s += $i; x += $i * $(i + 2); z += $i * $(i + 4) } printf "%.17g %.17g", x / s, z / s; exit }')
cx=$(col "$T/a/com.sto" center_of_mass_X | head -n 1); cz=$(col "$T/a/com.sto" center_of_mass_Z | head -n 1)
awk -v c="$cop" -v x="$cx" -v z="$cz" 'BEGIN { split(c, p, " "); dx = p[1] - x; dz = p[2] - z
        exit !(dx < 1e-3 && dx > -1e-3 && dz < 1e-3 && dz > -1e-3) }' && ok || bad "centre of pressure at t = 0 ($cop) not under the mass center ($cx, $cz)"
# every centre of pressure lies on the floor plane (floor_height of the posture file)
h=$(awk '$1 == "floor_height" { print $2 }' $P)
n=$(body "$T/a/contact.sto" | awk -F '\t' -v h="$h" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /_ground_force_py$/) c[i] = 1; next }
                                   { for (i in c) if ($i != h) n++ } END { print n + 0 }')
[ "$n" = 0 ] && ok || bad "centre of pressure off the floor plane in $n entries"

# ---- the mass center: at t = 0 as `stance fk` of the posture, at every row as fk of states.sto
awk 'BEGIN { printf "posture\ninDegrees=no\nendheader\ntime" }
     $1 == "coordinate" { n[++k] = $2; v[k] = $3 }
     END { for (i = 1; i <= k; i++) printf "\t%s", n[i]; printf "\n0"
           for (i = 1; i <= k; i++) printf "\t%s", v[i]; printf "\n" }' $P >"$T/posture.mot"
"$S" fk $M "$T/posture.mot" >"$T/fk0.sto" 2>"$T/e" && ok || bad "fk of the posture: $(cat "$T/e")"
"$S" fk $M "$T/a/states.sto" >"$T/fk.sto" 2>"$T/e" && ok || bad "fk of states.sto: $(cat "$T/e")"
cmpcom() {  # cmpcom FK_FILE: worst |com.sto - fk| over the rows of FK_FILE (X, Y, Z), entries
    for x in X Y Z; do
        col "$1" "center_of_mass_$x" >"$T/c1"; col "$T/a/com.sto" "center_of_mass_$x" >"$T/c2"
        awk 'FNR == NR { a[FNR] = $1; next } FNR in a { print a[FNR] - $1 }' "$T/c1" "$T/c2"
    done | awk '{ d = $1 < 0 ? -$1 : $1; if (d > w) w = d; n++ } END { printf "%.3g %d\n", w, n }'
}
r=$(cmpcom "$T/fk0.sto"); set -- $r
awk -v w="$1" 'BEGIN { exit !(w < 1e-12) }' && [ "$2" = 3 ] && ok || bad "com.sto at t = 0 vs stance fk of the posture: $r"
r=$(cmpcom "$T/fk.sto"); set -- $r
nrow=$(col "$T/a/com.sto" time | wc -l)
awk -v w="$1" 'BEGIN { exit !(w < 1e-12) }' && [ "$2" = $((3 * nrow)) ] && ok || bad "com.sto vs stance fk of states.sto, every row: $r"

# ---- determinism: two runs, identical bits (summary.txt apart from the wall clock)
for f in states activations controls muscle_forces contact platform com; do
    cmp -s "$T/a/$f.sto" "$T/b/$f.sto" && ok || bad "$f.sto differs between two identical runs"
done
grep -v '^wall_s \|^sim_per_wall ' "$T/a/summary.txt" >"$T/sa"
grep -v '^wall_s \|^sim_per_wall ' "$T/b/summary.txt" >"$T/sb"
cmp -s "$T/sa" "$T/sb" && ok || bad "summary.txt differs between two identical runs"
ls -a "$T/a" | grep -q '\.tmp$' && bad "temporary files left in --out" || ok

# ---- --limits: errors name the file and line; a stop the motion never reaches changes no
# bit; the DeMers knee stop at -5 deg (the posture's knee is at 0) flexes the knee
"$S" simulate --quiet --duration 0.05 --limits "$T/none.txt" >/dev/null 2>"$T/e"
[ $? -eq 1 ] && grep -q "$T/none.txt" "$T/e" && ok || bad "--limits missing file: $(cat "$T/e")"
printf 'limit a knee_angle_r -120 -5 10 20 0.25 10\nlimit b knee_angle_r -120 5 10 20 0.25\n' >"$T/lim_bad.txt"
"$S" simulate --quiet --duration 0.05 --limits "$T/lim_bad.txt" >/dev/null 2>"$T/e"
[ $? -eq 1 ] && grep -q "$T/lim_bad.txt:2: limit: expected" "$T/e" && ok || bad "--limits bad line: $(cat "$T/e")"
printf 'limit far_r knee_angle_r -170 170 10 20 0.25 5\nlimit far_l knee_angle_l -170 170 10 20 0.25 5\n' >"$T/lim_far.txt"
run lf --direction 270 --limits "$T/lim_far.txt"
cmp -s "$T/a/states.sto" "$T/lf/states.sto" && ok || bad "a limit never reached changed states.sto"
run ld --direction 270 --limits params/limits/demers2017.txt
k0=$(col "$T/a/states.sto" /jointset/knee_r/knee_angle_r/value | tail -1)
k1=$(col "$T/ld/states.sto" /jointset/knee_r/knee_angle_r/value | tail -1)
awk -v a="$k0" -v b="$k1" 'BEGIN { exit !(b < a - 0.01) }' && ok || bad "the -5 deg knee stop did not flex the knee: $k0 without, $k1 with"

# --method ros2: fixed 1 ms steps by default, two evaluations a step, --step 0 refused
"$S" simulate --method ros2 --step 0 >"$T/o" 2>&1; [ $? -eq 2 ] && grep -q "step must be > 0" "$T/o" && ok || bad "ros2 --step 0: exit 2 ($(cat "$T/o"))"
"$S" simulate --method ros2 --duration 0.2 --quiet >"$T/o" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "stood 1 .* steps 200 evaluations 40[0-9] " "$T/o" && ok || bad "ros2: 200 steps of 1 ms, ~2 evaluations each: exit $rc ($(cat "$T/o"))"
"$S" simulate --method ros2 --step 0.0005 --duration 0.2 --quiet >"$T/o2" 2>&1
grep -q " steps 400 " "$T/o2" && ok || bad "ros2 --step 0.0005: 400 steps ($(cat "$T/o2"))"

# ---- --setup FILE: a study's world for the options not given (a given option wins)
printf '# a study world\nlimits params/limits/demers2017.txt\nposture params/posture/knee_limit.txt\n' >"$T/setup.txt"
"$S" simulate --zero-delay --setup "$T/setup.txt" --duration 0.3 --quiet >"$T/su1" 2>&1
"$S" simulate --zero-delay --limits params/limits/demers2017.txt --posture params/posture/knee_limit.txt --duration 0.3 --quiet >"$T/su2" 2>&1
"$S" simulate --zero-delay --duration 0.3 --quiet >"$T/su3" 2>&1
cut -d' ' -f1-14 "$T/su1" >"$T/su1c"; cut -d' ' -f1-14 "$T/su2" >"$T/su2c"; cut -d' ' -f1-14 "$T/su3" >"$T/su3c"
cmp -s "$T/su1c" "$T/su2c" && ok || bad "--setup = its limits and posture given as options ($(cat "$T/su1") / $(cat "$T/su2"))"
cmp -s "$T/su1c" "$T/su3c" && bad "--setup changed nothing against the defaults ($(cat "$T/su1"))" || ok
"$S" simulate --zero-delay --setup "$T/setup.txt" --posture $P --duration 0.3 >"$T/su4" 2>"$T/su4e"
cut -d' ' -f1-14 "$T/su4" >"$T/su4c"
grep -q "note: --posture $P replaces params/posture/knee_limit.txt of $T/setup.txt" "$T/su4e" && ok || bad "a given --posture wins with a note ($(cat "$T/su4e"))"
"$S" simulate --zero-delay --limits params/limits/demers2017.txt --duration 0.3 --quiet >"$T/su5" 2>&1
cut -d' ' -f1-14 "$T/su5" >"$T/su5c"
cmp -s "$T/su4c" "$T/su5c" && ok || bad "--setup with --posture given: the setup's limits, the given posture"
"$S" simulate --setup "$T/nosetup.txt" --duration 0.01 >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "nosetup.txt: no such file" "$T/o" && ok || bad "--setup of a missing file: exit 1 ($(cat "$T/o"))"
printf 'limits a\nposture\n' >"$T/badsetup.txt"
"$S" simulate --setup "$T/badsetup.txt" --duration 0.01 >"$T/o" 2>&1; [ $? -eq 1 ] && grep -q "badsetup.txt:2" "$T/o" && ok || bad "--setup with a bad line: exit 1 naming file:line ($(cat "$T/o"))"

# recording leaves the run alone (dopri5's rows are interpolated): the summary line of
# a run recorded every 1 ms or every 13 ms is that of the unrecorded run, wall time
# aside, here for a 40 + 40 ms controller of the study (1.2 s, perturbed at 0.5 s)
P40=params/study/knee_limit/paper_40

# ---- the default: the paper's condition, the study's controller for --uff-norm (4.97)
# and the direction (270) on the study's world; the same run as spelled out in full
cut14() { cut -d' ' -f1-14 "$1"; }
"$S" simulate --duration 0.3 --quiet >"$T/p1" 2>&1
"$S" simulate --setup $P40/setup.txt --controller $P40/uff_balanced_n4.97/270/best.txt --direction 270 \
    --duration 0.3 --quiet >"$T/p2" 2>&1
[ -s "$T/p1" ] && [ "$(cut14 "$T/p1")" = "$(cut14 "$T/p2")" ] && ok || bad "the default is not n4.97/270 of $P40: $(cat "$T/p1") / $(cat "$T/p2")"
"$S" simulate --uff-norm 2.01 --direction 90 --duration 0.3 --quiet >"$T/p3" 2>&1
"$S" simulate --setup $P40/setup.txt --controller $P40/uff_balanced_n2.01/90/best.txt --direction 90 \
    --duration 0.3 --quiet >"$T/p4" 2>&1
[ -s "$T/p3" ] && [ "$(cut14 "$T/p3")" = "$(cut14 "$T/p4")" ] && ok || bad "--uff-norm 2.01 --direction 90 is not n2.01/90: $(cat "$T/p3") / $(cat "$T/p4")"
"$S" simulate --duration 0.3 --direction 90 >/dev/null 2>"$T/e"
grep -q "controller $P40/uff_balanced_n4.97/90/best.txt, posture params/posture/knee_limit.txt" "$T/e" && ok || bad "the set-up line names the study's controller and posture: $(cat "$T/e")"
"$S" simulate --zero-delay --duration 0.3 --quiet >"$T/p5" 2>&1
"$S" simulate --controller params/controller/default.txt --duration 0.3 --quiet >"$T/p6" 2>&1
[ "$(cut14 "$T/p5")" = "$(cut14 "$T/p6")" ] && [ "$(cut14 "$T/p5")" != "$(cut14 "$T/p1")" ] && ok || bad "--zero-delay is params/controller/default.txt on the default world"
expect 2 "0, 30, ..., 330 deg.*--controller" "$S" simulate --direction 45 --duration 0.1
expect 1 "uff_balanced_n3.00/270/best.txt (the study's norms: 1.00, 2.01" "$S" simulate --uff-norm 3 --duration 0.1
expect 2 "not with --controller" "$S" simulate --uff-norm 2.01 --controller params/controller/default.txt
expect 2 "not with --controller" "$S" simulate --zero-delay --controller params/controller/default.txt
expect 2 "not with --zero-delay" "$S" simulate --zero-delay --study $P40
expect 2 "needs --out" "$S" simulate --animate --duration 0.1
# the animation beside the tables: by default for the paper's condition, on request else
"$S" simulate --duration 0.2 --quiet --out "$T/pa" >/dev/null 2>"$T/e" && [ -s "$T/pa/animation.svg" ] && ok || bad "paper's condition --out: no animation.svg ($(cat "$T/e"))"
grep -q "^limits  */.*params/limits/demers2017.txt$" "$T/pa/world.txt" && grep -q "^posture  */.*params/posture/knee_limit.txt$" "$T/pa/world.txt" \
    && grep -q "^model  */.*params/model/gait2392_70_rigid22$" "$T/pa/world.txt" && ok || bad "world.txt: the study's world, absolute paths: $(cat "$T/pa/world.txt")"
"$S" simulate --zero-delay --duration 0.2 --quiet --out "$T/pz" >/dev/null 2>&1 && [ ! -e "$T/pz/animation.svg" ] && ok || bad "--zero-delay --out wrote an animation"
"$S" simulate --zero-delay --animate --fps 10 --duration 0.2 --quiet --out "$T/pz2" >/dev/null 2>&1 \
    && grep -q 'data-frames="3"' "$T/pz2/animation.svg" && ok || bad "--animate --fps 10 over 0.2 s: 3 frames"
"$S" simulate --no-animate --duration 0.2 --quiet --out "$T/pn" >/dev/null 2>&1 && [ ! -e "$T/pn/animation.svg" ] && ok || bad "--no-animate wrote an animation"
# a folder that holds a run: refused without --force, replaced with it
expect 1 "$T/pz: the folder already holds a run (states.sto); give --force" "$S" simulate --zero-delay --duration 0.1 --quiet --out "$T/pz"
"$S" simulate --zero-delay --duration 0.1 --quiet --out "$T/pz" --force >/dev/null 2>&1 \
    && grep -q '^duration 0.10*1*$' "$T/pz/summary.txt" && ok || bad "--force: the run replaced ($(grep duration "$T/pz/summary.txt"))"
mkdir "$T/empty"
"$S" simulate --zero-delay --duration 0.1 --quiet --out "$T/empty" >/dev/null 2>&1 && ok || bad "an empty existing --out folder is taken without --force"

if [ -f "$P40/uff_balanced_n6.39/60/best.txt" ]; then
    run40() { "$S" simulate --setup "$P40/setup.txt" --controller "$P40/uff_balanced_n6.39/60/best.txt" \
        --direction 60 --duration 1.2 --quiet "$@" | cut -d' ' -f1-14; }
    a=$(run40); b=$(run40 --out "$T/rec1" --output-dt 0.001); c=$(run40 --out "$T/rec13" --output-dt 0.013)
    [ -n "$a" ] && [ "$a" = "$b" ] && [ "$a" = "$c" ] && ok || bad "recorded runs differ from the unrecorded one: $a | $b | $c"
    n1=$(grep -c '^[0-9]' "$T/rec1/states.sto"); n13=$(grep -c '^[0-9]' "$T/rec13/states.sto")
    [ "$n1" -eq 1201 ] && [ "$n13" -eq 94 ] && ok || bad "rows every 1 ms and 13 ms over 1.2 s: $n1, $n13 (1201, 94 expected)"
fi

# a setup's method and tolerances: taken where the command line gives none, recorded in
# summary.txt, the same run as the options would give; a given option wins
mkdir -p "$T/su"
printf 'posture params/posture/knee_limit.txt\nmethod ros34pw2\nrtol 1e-3\natol 1e-4\n' > "$T/su/setup.txt"
a=$("$S" simulate --setup "$T/su/setup.txt" --zero-delay --duration 0.6 --quiet --out "$T/su/run" | cut -d' ' -f1-14)
b=$("$S" simulate --zero-delay --posture params/posture/knee_limit.txt --method ros34pw2 --rtol 1e-3 --atol 1e-4 --duration 0.6 --quiet | cut -d' ' -f1-14)
[ -n "$a" ] && [ "$a" = "$b" ] && ok || bad "setup's method: $a | options: $b"
grep -q '^method ros34pw2$' "$T/su/run/summary.txt" && grep -q '^rtol 0.001$' "$T/su/run/summary.txt" \
    && grep -q '^atol 0.0001$' "$T/su/run/summary.txt" && ok || bad "summary.txt: method, rtol, atol of the setup"
"$S" simulate --setup "$T/su/setup.txt" --method dopri5 --duration 0.05 >/dev/null 2>"$T/e"
grep -q "note: --method dopri5 replaces ros34pw2 of $T/su/setup.txt" "$T/e" && ok || bad "no note for --method over the setup's: $(cat "$T/e")"
printf 'method rk4\n' > "$T/su/bad.txt"
expect 1 "bad.txt:1: method: expected dopri5, ros34pw2 or merson, got 'rk4'" "$S" simulate --setup "$T/su/bad.txt" --duration 0.05

cli_end
