#!/bin/sh
# Failure injection on the command line: bad input is refused cleanly, a failing write
# is an error (exit 1 and a message), never a crash or a torn file, and a numerical
# blow-up inside a simulation is a result (exit 0, reported in the summary).
#  - output folders that cannot be written: under a regular file, under a missing
#    parent (simulate --out, import -o, posture -o, optimize --out);
#  - a full disk for stdout: /dev/full as the output of fk, muscles, moment-arms
#    and the simulate summary line;
#  - a full file system for simulate --out (a tiny tmpfs, mounted here if this runs as
#    root and mount works; skipped with a note otherwise): exit 1, a message, no
#    temporary file left and every file present complete; the same folder written
#    again with room succeeds;
#  - optimize (tests/cli_optimize.sh covers SIGTERM, corrupted and truncated
#    checkpoints): SIGINT (exit 130, the checkpoint valid, --resume ends on the same
#    checkpoint bytes as an uninterrupted run), SIGKILL at several moments (the
#    checkpoint is never torn: --resume always accepts it), an empty or corrupted
#    checkpoint refused with a message and left untouched;
#  - a forced numerical fault: a posture with pelvis_list = 90 deg (the pelvis joint's
#    Euler singularity) blows up at once; the summary reports blowup 1 and a failed
#    integrator status, the exit status is 0.
# Prints "cli_failures: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
M=params/model/gait2392_70
P=params/posture/quiet_stance.txt
U=params/uff/zero.txt
cli_begin cli_failures cli_failures
MNT=$T/mnt
cleanup() {
    if [ -n "$mounted" ]; then umount "$MNT" 2>/dev/null; fi
    rm -rf "$T"
}
trap cleanup EXIT INT TERM
# expect RC WORD LABEL: the last command's status was RC and $T/e mentions WORD
expect() {
    if [ "$rc" -eq "$1" ] && grep -q -- "$2" "$T/e"; then ok; else bad "$3: exit $rc, want $1 and '$2' in: $(head -c 400 "$T/e")"; fi
}
# storage_complete FILE: nRows of the header equals the data rows after the labels
storage_complete() {
    awk 'st == 0 && /^nRows=/ { nr = substr($0, 7) } st == 0 && $0 == "endheader" { st = 1; next }
         st == 1 { st = 2; next } st == 2 && NF { rows++ }
         END { exit !(st == 2 && nr != "" && nr == rows) }' "$1"
}

: >"$T/regular"
printf 'ok\n' >"$T/regular2"
OSIM=tests/fuzz/corpus/osim/minimal

# ---- output folders that cannot be written
"$S" simulate --duration 0.01 --quiet --out "$T/regular/run" >"$T/o" 2>"$T/e"; rc=$?
expect 1 "$T/regular" "simulate --out under a regular file"
"$S" simulate --duration 0.01 --quiet --out "$T/missing/run" >"$T/o" 2>"$T/e"; rc=$?
expect 1 "$T/missing" "simulate --out under a missing parent"
[ ! -e "$T/missing" ] && ok || bad "simulate --out under a missing parent created it"
"$S" import "$OSIM" -o "$T/regular/model" >"$T/o" 2>"$T/e"; rc=$?
expect 1 "$T/regular" "import -o under a regular file"
"$S" import "$OSIM" -o "$T/regular2" >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 1 ] && [ "$(cat "$T/regular2")" = ok ] && ok || bad "import -o onto a regular file: exit $rc, file kept ($(head -c 300 "$T/e"))"
"$S" import "$OSIM" -o "$T/model" >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && [ -f "$T/model/joints.txt" ] && ok || bad "import of the minimal .osim: exit $rc ($(head -c 300 "$T/e"))"
"$S" posture -o "$T/regular/p.txt" >"$T/o" 2>"$T/e"; rc=$?
expect 1 "$T/regular" "posture -o under a regular file"
"$S" optimize --uff "$U" --direction 270 --duration 0.05 --lambda 4 --jobs 1 --max-iter 1 --quiet \
    --out "$T/regular/opt" >"$T/o" 2>"$T/e"; rc=$?
expect 1 "$T/regular" "optimize --out under a regular file"

# ---- a full disk as stdout
"$S" fk "$M" params/motion/stand_and_squat.mot >/dev/full 2>"$T/e"; rc=$?
expect 1 "stdout\|write\|space" "fk to /dev/full"
"$S" muscles "$M" params/motion/stand_and_squat.mot >/dev/full 2>"$T/e"; rc=$?
expect 1 "stdout\|write\|space" "muscles to /dev/full"
"$S" moment-arms "$M" knee_angle_r params/motion/stand_and_squat.mot >/dev/full 2>"$T/e"; rc=$?
expect 1 "stdout\|write\|space" "moment-arms to /dev/full"
"$S" simulate --duration 0.01 >/dev/full 2>"$T/e"; rc=$?
expect 1 "stdout\|write\|space" "simulate summary to /dev/full"
# the same commands with a working stdout exit 0 (the failures above are the disk's)
"$S" fk "$M" params/motion/stand_and_squat.mot >"$T/fk.sto" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && storage_complete "$T/fk.sto" && ok || bad "fk to a file: exit $rc"

# ---- a full file system for simulate --out
mounted=""
if mkdir -p "$MNT" && mount -t tmpfs -o size=48k tmpfs "$MNT" 2>/dev/null; then
    mounted=1
    "$S" simulate --duration 0.2 --quiet --out "$MNT/run" >"$T/o" 2>"$T/e"; rc=$?
    expect 1 "space\|write" "simulate --out on a full tmpfs"
    left=$(find "$MNT" -name '*.tmp' -o -name '.*tmp*' | head -n 3)
    [ -z "$left" ] && ok || bad "full tmpfs: temporary files left: $left"
    torn=""
    for f in "$MNT"/run/*.sto; do
        [ -f "$f" ] || continue
        storage_complete "$f" || torn="$torn $f"
    done
    [ -z "$torn" ] && ok || bad "full tmpfs: torn files:$torn"
    # a bigger one filled up to ~120 kB free: states.sto (~72 kB) and the next files
    # fit, a later one does not; the run fails there, cleanly
    umount "$MNT" && mount -t tmpfs -o size=160k tmpfs "$MNT" || bad "tmpfs remount"
    dd if=/dev/zero of="$MNT/fill" bs=1k count=40 2>/dev/null
    "$S" simulate --duration 0.2 --quiet --out "$MNT/run" >"$T/o" 2>"$T/e"; rc=$?
    expect 1 "space\|write" "simulate --out on a nearly full tmpfs"
    left=$(find "$MNT" -name '*.tmp' -o -name '.*tmp*' | head -n 3)
    [ -z "$left" ] && ok || bad "nearly full tmpfs: temporary files left: $left"
    torn=""; n=0
    for f in "$MNT"/run/*.sto; do
        [ -f "$f" ] || continue
        if storage_complete "$f"; then n=$((n + 1)); else torn="$torn $f"; fi
    done
    [ -z "$torn" ] && [ "$n" -ge 1 ] && ok || bad "nearly full tmpfs: torn files:$torn ($n complete; want >= 1 written before the failure)"
    # with room again, the same folder is written completely
    rm -f "$MNT/fill"
    umount "$MNT" && mount -t tmpfs -o size=16m tmpfs "$MNT" || bad "tmpfs remount"
    "$S" simulate --duration 0.2 --quiet --out "$MNT/run" >"$T/o" 2>"$T/e"; rc=$?
    n=0; for f in "$MNT"/run/*.sto; do storage_complete "$f" && n=$((n + 1)); done
    [ "$rc" -eq 0 ] && [ "$n" -ge 7 ] && [ -s "$MNT/run/summary.txt" ] && ok \
        || bad "simulate --out with room: exit $rc, $n complete .sto files ($(head -c 300 "$T/e"))"
    umount "$MNT" && mounted=""
else
    echo "cli_failures: NOTE: cannot mount a tmpfs here (not root?): full-file-system checks skipped" >&2
fi

# ---- optimize: signals, resume, corrupted checkpoints
OPT="--uff $U --direction 270 --duration 0.1 --lambda 4 --jobs 1 --stop-window 0 --quiet"
# wait_ckpt DIR: until DIR/checkpoint.bin exists (at most ~20 s)
wait_ckpt() {
    i=0
    while [ ! -f "$1/checkpoint.bin" ] && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
}
# gens DIR: generations recorded in history.tsv (data lines)
gens() { awk 'NR > 1 && NF' "$1/history.tsv" 2>/dev/null | wc -l; }
"$S" optimize $OPT --max-iter 12 --out "$T/ref" >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && [ -f "$T/ref/checkpoint.bin" ] && ok || bad "optimize reference run: exit $rc ($(head -c 300 "$T/e"))"
# (SIGTERM, resume bit-identity, corrupted and truncated checkpoints are tests/cli_optimize.sh's;
# here: SIGINT, SIGKILL, an empty checkpoint, and that a refused checkpoint is left as it was)
for sig in INT; do
    want=130
    d=$T/opt_$sig
    "$S" optimize $OPT --max-iter 12 --out "$d" >"$T/o" 2>"$T/e_$sig" &
    pid=$!
    wait_ckpt "$d"
    sleep 0.1
    kill -$sig $pid 2>/dev/null
    wait $pid; rc=$?
    if [ "$rc" -eq 0 ]; then
        echo "cli_failures: NOTE: optimize finished before SIG$sig arrived" >&2; ok
    else
        [ "$rc" -eq $want ] && grep -q "resume" "$T/e_$sig" && ok || bad "SIG$sig: exit $rc, want $want and a resume hint ($(head -c 300 "$T/e_$sig"))"
    fi
    "$S" optimize $OPT --max-iter 12 --out "$d" --resume >"$T/o" 2>"$T/e"; rc=$?
    [ "$rc" -eq 0 ] && cmp -s "$d/checkpoint.bin" "$T/ref/checkpoint.bin" && ok \
        || bad "SIG$sig then --resume: exit $rc, checkpoint equal to the uninterrupted run's? ($(head -c 300 "$T/e"))"
done
# SIGKILL at several moments: whatever the moment, --resume accepts the checkpoint
d=$T/opt_KILL
for delay in 0.05 0.13 0.21 0.29 0.37; do
    "$S" optimize $OPT --max-iter 100000 --out "$d" --resume >"$T/o" 2>"$T/e" &
    pid=$!
    wait_ckpt "$d"
    sleep $delay
    kill -KILL $pid 2>/dev/null
    wait $pid 2>/dev/null
done
g=$(gens "$d")
"$S" optimize $OPT --max-iter $((g + 1)) --out "$d" --resume >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && [ "$(gens "$d")" -eq $((g + 1)) ] && ok || bad "after SIGKILLs, --resume: exit $rc, $(gens "$d") generations, want $((g + 1)) ($(head -c 300 "$T/e"))"
# a corrupted checkpoint (one byte changed) and a truncated one are refused, and kept
cp "$T/ref/checkpoint.bin" "$T/good.bin"
size=$(wc -c <"$T/good.bin")
for kind in flip empty; do
    d=$T/opt_$kind
    mkdir -p "$d"
    case $kind in
        flip) { head -c 100 "$T/good.bin"; printf 'X'; tail -c $((size - 101)) "$T/good.bin"; } >"$d/checkpoint.bin" ;;
        truncate) head -c $((size / 2)) "$T/good.bin" >"$d/checkpoint.bin" ;;
        empty) : >"$d/checkpoint.bin" ;;
    esac
    cp "$d/checkpoint.bin" "$T/before.bin"
    "$S" optimize $OPT --max-iter 13 --out "$d" --resume >"$T/o" 2>"$T/e"; rc=$?
    expect 1 "checkpoint.bin" "optimize --resume on a $kind checkpoint"
    cmp -s "$d/checkpoint.bin" "$T/before.bin" && ok || bad "$kind checkpoint: the refused file was changed"
done

# ---- a forced numerical fault is a result, not a crash
sed -E 's/^(coordinate +pelvis_list +)[^ #]+/\11.5707963267948966/' "$P" >"$T/singular.txt"
grep -q '^coordinate *pelvis_list *1.5707963267948966' "$T/singular.txt" && ok || bad "singular posture not made"
"$S" simulate --posture "$T/singular.txt" --duration 0.05 --out "$T/sing" >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && ok || bad "singular posture: exit $rc, want 0 ($(head -c 300 "$T/e"))"
grep -q '^blowup 1$' "$T/sing/summary.txt" 2>/dev/null && ok || bad "singular posture: summary.txt lacks 'blowup 1'"
st=$(sed -n 's/^integrator_status //p' "$T/sing/summary.txt" 2>/dev/null)
[ -n "$st" ] && [ "$st" != ok ] && ok || bad "singular posture: integrator_status '$st', want a failure"
grep -q '^muscle_faults [0-9][0-9]*$' "$T/sing/summary.txt" 2>/dev/null && ok || bad "singular posture: no muscle_faults count"
grep -q '^stood 0$' "$T/sing/summary.txt" && ok || bad "singular posture: a blow-up must not count as standing"
grep -q 'blow-up' "$T/e" && ok || bad "singular posture: no blow-up message on stderr"
for f in "$T"/sing/*.sto; do storage_complete "$f" || bad "singular posture: $f incomplete"; done
"$S" simulate --posture "$T/singular.txt" --duration 0.05 >"$T/o" 2>"$T/e"; rc=$?
[ "$rc" -eq 0 ] && grep -q '^stood 0 ' "$T/o" && ok || bad "singular posture, summary line: exit $rc: $(cat "$T/o")"

cli_end
