#!/bin/sh
# make check-cluster: a small study run through a real scheduler and compared, byte for
# byte, with the same job lines run one after the other. The study: 2 u_ff of the
# knee-limit study x 2 directions (270, 0), 4 generations of 4 candidates, 0.9 s runs,
# in the world of params/study/knee_limit/paper_40/setup.txt. It runs three ways:
#   serial    sh JOBLIST (scripts/study_jobs.sh), the reference
#   Slurm     a single-node cluster this script starts from a configuration it writes
#             into its temporary folder (munged, slurmctld and slurmd on 127.0.0.1, one
#             partition of 2 CPUs, other ports than the default ones):
#             sbatch --array of scripts/slurm_array.sh, 1 CPU a task; task 1 cancelled
#             (scancel: SIGTERM) after its second generation, task 2 sent the time-limit
#             warning (SIGUSR1 to the batch script, which requeues the task); then the
#             array resubmitted
#   parallel  scripts/run_parallel.sh -j 2, job 1 killed (SIGTERM) after its second
#             generation, then GNU parallel itself (SIGTERM: it passes one to the jobs)
#             once job 3 has one; the same command again (--resume-failed)
# then scripts/merge_study.sh and stance evaluate on each. Every file of the study
# folder, the merged study and the evaluation must be the bytes of the serial run's,
# but for record.txt's wall_time_s, wall_time_total_s, core_time_total_s and
# resumed_from (when and from where the run was invoked).
# Needs: for Slurm root and Debian's slurm-wlm and munge (slurmctld, slurmd, sbatch,
# scancel, squeue, scontrol, sinfo, munged, munge); for the other GNU parallel. A part
# that cannot run prints a SKIP line saying why (STANCE_CLUSTER_REQUIRED=1, set by
# .ci/run after installing them, makes it a failure). The daemons are stopped and the
# folder removed at exit, on failure and on interrupt as well.
# Prints "cluster_study: N passed, N failed"; about 2-3 minutes on 2 cores.
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cluster_study cluster
chmod 755 "$T"
mkdir -p "$T/serial/study" "$T/slurm/study" "$T/par/study"
PATH=$PATH:/usr/sbin:/sbin
t_start=$(date +%s)

SETUP=params/study/knee_limit/paper_40/setup.txt
U1=params/study/knee_limit/uff/uff_balanced_n2.01.txt
U2=params/study/knee_limit/uff/uff_balanced_n4.97.txt
N1=$(basename "$U1" .txt)
GENS=4
say() { echo "cluster_study: $*"; }
skip() {
    if [ "${STANCE_CLUSTER_REQUIRED:-0}" = 1 ]; then bad "$1 cannot run (STANCE_CLUSTER_REQUIRED=1): $2"
    else say "SKIP $1: $2"; fi
}

# ------------------------------------------------------------ cleanup, whatever happens
slurm_up=0 par_pid=""
pid_of() { cat "$1" 2>/dev/null; }
stop_pid() {    # stop_pid PID: SIGTERM, up to 10 s, then SIGKILL
    [ -n "$1" ] && kill -0 "$1" 2>/dev/null || return 0
    kill -TERM "$1" 2>/dev/null
    n=50; while kill -0 "$1" 2>/dev/null && [ $n -gt 0 ]; do sleep 0.2; n=$((n - 1)); done
    kill -KILL "$1" 2>/dev/null || true
}
cleanup() {
    trap - EXIT INT TERM
    [ -n "$par_pid" ] && stop_pid "$par_pid"
    if [ $slurm_up -eq 1 ]; then
        scancel --quiet --user=root 2>/dev/null
        n=150; while [ -n "$(squeue -h -o %i 2>/dev/null)" ] && [ $n -gt 0 ]; do sleep 0.2; n=$((n - 1)); done
    fi
    stop_pid "$(pid_of "$T/slurmd.pid")"
    stop_pid "$(pid_of "$T/slurmctld.pid")"
    stop_pid "$(pid_of "$T/munge/munged.pid")"
    # what is left of the runs (all name the folder): by process id
    for p in $(ps -eo pid=,args= | awk -v t="$T" 'index($0, t) && $1 != '"$$"' { print $1 }'); do
        kill -KILL "$p" 2>/dev/null
    done
    rm -rf "$T"
}
trap 'cleanup' EXIT
trap 'cleanup; exit 130' INT TERM

# ------------------------------------------------------------ helpers
# wait_for SECONDS CMD...: until CMD succeeds, polling 5 times a second; 1 if it never did
wait_for() {
    n=$(($1 * 5)); shift
    while ! "$@"; do n=$((n - 1)); [ $n -gt 0 ] || return 1; sleep 0.2; done
}
# gens DIR: the generations DIR/record.txt says are done (0: none yet)
gens() { if [ -f "$1/record.txt" ]; then awk '$1 == "generations" { g = $2 } END { print g + 0 }' "$1/record.txt"; else echo 0; fi; }
at_least() { [ "$(gens "$1")" -ge "$2" ]; }
field() { awk -v k="$1" '$1 == k { sub(/^[^ ]+ /, ""); print; exit }' "$2"; }
# jobs ROOT: the study's job list, outputs under ROOT/<u_ff>/<deg>/, and the world's setup.txt
joblist() {
    cp "$SETUP" "$1/setup.txt"
    sh scripts/study_jobs.sh --out "$1" --jobs 1 --directions "270 0" "$U1" "$U2" \
        -- --setup "$SETUP" --max-iter $GENS --duration 0.9 --lambda 4
}
# merge_eval DIR: DIR/study merged into DIR/merged, evaluated into DIR/eval
merge_eval() {
    if sh scripts/merge_study.sh "$1/study" "$1/merged" 2>"$1/merge.err" \
        && "$S" evaluate "$1/merged" --duration 0.9 --jobs 2 --quiet --out "$1/eval" >"$1/eval.out" 2>&1; then
        ok
    else
        bad "$1: merge_study.sh or evaluate failed: $(tail -n 3 "$1/merge.err" "$1/eval.out")"
    fi
}
# record.txt without what says when and from where it ran
clean() { sed '/^wall_time_s /d; /^wall_time_total_s /d; /^core_time_total_s /d; /^resumed_from /d'; }
# same WHAT: every file of $T/serial/WHAT and $T/$2/WHAT the same bytes (record.txt cleaned)
same() {
    (cd "$T/serial/$1" && find . -type f | LC_ALL=C sort) > "$T/list_a"
    (cd "$T/$2/$1" && find . -type f | LC_ALL=C sort) > "$T/list_b"
    if ! cmp -s "$T/list_a" "$T/list_b"; then
        bad "$2/$1: not the files of the serial run: $(diff "$T/list_a" "$T/list_b" | head -n 5)"; return
    fi
    differ="" nf=0
    while read -r f; do
        nf=$((nf + 1))
        case $f in
        */record.txt) clean < "$T/serial/$1/$f" > "$T/rec_a"; clean < "$T/$2/$1/$f" > "$T/rec_b"
                      cmp -s "$T/rec_a" "$T/rec_b" ;;
        *) cmp -s "$T/serial/$1/$f" "$T/$2/$1/$f" ;;
        esac || differ="$differ $f"
    done < "$T/list_a"
    if [ -z "$differ" ] && [ $nf -gt 0 ]; then ok; say "$2/$1: $nf files, the bytes of the serial run"
    else bad "$2/$1 differs from the serial run in:$differ"; fi
}

[ -x "$S" ] || { bad "$S: not built (make bin/stance)"; cli_end; exit; }
# what each part lacks ("" if it can run); neither: no serial run either
need_slurm() {
    [ "$(id -u)" -eq 0 ] || { echo "not root (slurmd runs the tasks and munged its key as root)"; return; }
    for c in munged munge slurmctld slurmd sbatch scancel squeue scontrol sinfo; do
        command -v $c >/dev/null 2>&1 || { echo "no $c (apt-get install slurm-wlm munge)"; return; }
    done
}
why_slurm=$(need_slurm)
why_par=""
parallel --version 2>/dev/null | grep -q 'GNU parallel' || why_par="no GNU parallel (apt-get install parallel)"
if [ -n "$why_slurm" ] && [ -n "$why_par" ]; then
    skip slurm "$why_slurm"; skip parallel "$why_par"; cli_end; exit
fi

# ------------------------------------------------------------ serial: the reference
t0=$(date +%s)
joblist "$T/serial/study" > "$T/serial/jobs.txt"
[ "$(wc -l < "$T/serial/jobs.txt")" -eq 4 ] && ok || bad "study_jobs.sh: 4 lines expected: $(cat "$T/serial/jobs.txt")"
if sh "$T/serial/jobs.txt" 2>"$T/serial/jobs.err"; then ok; else bad "serial run failed: $(tail -n 3 "$T/serial/jobs.err")"; fi
merge_eval "$T/serial"
say "serial: 4 optimisations, merged, evaluated in $(($(date +%s) - t0)) s"
ref_ok=0
[ -f "$T/serial/eval/runs.csv" ] && ref_ok=1

# ------------------------------------------------------------ Slurm
# a free TCP port from $1 up (none listening on it in /proc/net/tcp)
free_port() {
    p=$1
    while grep -qi "^ *[0-9]*: [0-9A-F]*:$(printf '%04X' "$p") " /proc/net/tcp /proc/net/tcp6 2>/dev/null; do p=$((p + 1)); done
    echo "$p"
}
slurm_start() {
    mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log"
    chmod 711 "$T/munge"
    dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 2>/dev/null && chmod 400 "$T/munge/munge.key"
    munged --force --socket="$T/munge/socket" --key-file="$T/munge/munge.key" \
        --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
        --seed-file="$T/munge/munged.seed" || { bad "munged did not start: $(tail -n 3 "$T/munge/munged.log")"; return 1; }
    munge -n -S "$T/munge/socket" | unmunge -S "$T/munge/socket" >/dev/null 2>&1 \
        || { bad "munge credentials do not decode: $(tail -n 3 "$T/munge/munged.log")"; return 1; }
    p1=$(free_port $((20000 + ($$ % 9000) * 2)))
    p2=$(free_port $((p1 + 1)))
    host=$(hostname -s)
    export SLURM_CONF="$T/slurm.conf"
    cat > "$SLURM_CONF" <<EOF
ClusterName=stancetest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$p1
SlurmdPort=$p2
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge/socket,cred_expire=5
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
KillWait=30
MinJobAge=600
NodeName=stance1 NodeHostname=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=stance Nodes=stance1 Default=YES MaxTime=INFINITE State=UP
EOF
    slurm_up=1
    slurmctld -f "$SLURM_CONF" || { bad "slurmctld did not start: $(tail -n 3 "$T/log/slurmctld.log")"; return 1; }
    slurmd -f "$SLURM_CONF" -N stance1 || { bad "slurmd did not start: $(tail -n 3 "$T/log/slurmd.log")"; return 1; }
    node_idle() { [ "$(sinfo -h -n stance1 -o %t 2>/dev/null)" = idle ]; }
    wait_for 30 node_idle || { bad "node stance1 not idle after 30 s: $(sinfo 2>&1 | tail -n 1); $(tail -n 3 "$T/log/slurmctld.log")"; return 1; }
    ok
    say "slurm: munged, slurmctld (port $p1), slurmd (port $p2) up; partition stance: 2 CPUs"
}
# array_done ID: no task of array ID pending, running or completing
array_done() { [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; }
# state ID_TASK: its JobState
state() { scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
submit() {
    sbatch --parsable --array=1-4 --cpus-per-task=1 --time=10 --output="$T/slurm/log-%A_%a.out" \
        scripts/slurm_array.sh "$T/slurm/jobs.txt" 2>"$T/slurm/sbatch.err" | cut -d';' -f1
}
slurm_study() {
    t0=$(date +%s)
    slurm_start || return
    R=$T/slurm/study
    joblist "$R" > "$T/slurm/jobs.txt"
    A=$(submit)
    [ -n "$A" ] || { bad "sbatch failed: $(cat "$T/slurm/sbatch.err")"; return; }
    say "slurm: array $A submitted (4 tasks, 1 CPU each)"
    # task 1: cancelled mid-run; task 2: the time-limit warning, as --signal=B:USR1 sends it
    if wait_for 120 at_least "$R/$N1/270" 2; then
        scancel "${A}_1"
        say "slurm: task ${A}_1 cancelled (scancel) at $(gens "$R/$N1/270") generations done"
    else bad "task 1 did not reach 2 generations in 120 s: $(tail -n 3 "$T/slurm/log-${A}_1.out" 2>&1)"; fi
    # (Slurm 22.05 answers this signal to an array task with "Job can not be altered
    # now" although it was delivered, and scancel tries again every 5 s: it would stop
    # the requeued task too. Hence the timeout)
    if wait_for 120 at_least "$R/$N1/0" 2; then
        timeout 4 scancel --batch --signal=USR1 "${A}_2" 2>/dev/null
        say "slurm: task ${A}_2 sent SIGUSR1 (time limit near) at $(gens "$R/$N1/0") generations done"
    else bad "task 2 did not reach 2 generations in 120 s"; fi
    wait_for 240 array_done "$A" || bad "array $A not done after 240 s: $(squeue 2>&1 | tail -n 4)"
    g1=$(gens "$R/$N1/270")
    st1=$(state "${A}_1")
    l1=$T/slurm/log-${A}_1.out
    [ "$st1" = CANCELLED ] && ok || bad "task 1: state $st1, expected CANCELLED"
    grep -q "interrupted by signal 15 (SIGTERM).*holds $g1 generation" "$l1" && [ -f "$R/$N1/270/checkpoint.bin" ] \
        && [ "$g1" -gt 0 ] && [ "$g1" -lt $GENS ] && grep -q '^stop_reason interrupted' "$R/$N1/270/record.txt" \
        && ok || bad "task 1: no clean stop on SIGTERM with a checkpoint of 0 < $g1 < $GENS generations: $(tail -n 2 "$l1")"
    say "slurm: task 1 stopped on SIGTERM: $(field stop_reason "$R/$N1/270/record.txt")"
    l2=$T/slurm/log-${A}_2.out
    [ "$(grep -c "time limit near, stopped at [0-9]* generations (exit 143); requeued" "$l2")" -eq 1 ] \
        && grep -q "restart 1" "$l2" && [ "$(state "${A}_2")" = COMPLETED ] \
        && [ "$(field resumed_from "$R/$N1/0/record.txt")" -gt 0 ] \
        && grep -q '^stop_reason max-iter' "$R/$N1/0/record.txt" \
        && ok || bad "task 2: not requeued and finished after SIGUSR1 ($(state "${A}_2")): $(tail -n 4 "$l2")"
    say "slurm: task 2 requeued itself, resumed from generation $(field resumed_from "$R/$N1/0/record.txt"), $(field stop_reason "$R/$N1/0/record.txt")"
    # the same array again: task 1 continues, the finished lines return at once
    A2=$(submit)
    [ -n "$A2" ] || { bad "sbatch (resubmission) failed: $(cat "$T/slurm/sbatch.err")"; return; }
    wait_for 240 array_done "$A2" || bad "array $A2 not done after 240 s"
    bad_tasks=""
    for k in 1 2 3 4; do [ "$(state "${A2}_$k")" = COMPLETED ] || bad_tasks="$bad_tasks $k:$(state "${A2}_$k")"; done
    [ -z "$bad_tasks" ] && ok || bad "resubmitted array $A2: tasks not COMPLETED:$bad_tasks"
    [ "$(field resumed_from "$R/$N1/270/record.txt")" = "$g1" ] && [ "$(gens "$R/$N1/270")" -eq $GENS ] \
        && grep -q "$g1 generations done" "$T/slurm/log-${A2}_1.out" \
        && ok || bad "task 1 resubmitted: resumed_from $(field resumed_from "$R/$N1/270/record.txt"), expected $g1"
    say "slurm: task 1 resubmitted: resumed from its checkpoint at generation $g1, $(field stop_reason "$R/$N1/270/record.txt")"
    merge_eval "$T/slurm"
    say "slurm: study, cancel, requeue, resubmission, merge and evaluate in $(($(date +%s) - t0)) s"
    for w in study merged eval; do same $w slurm; done
}
if [ -n "$why_slurm" ]; then skip slurm "$why_slurm"
elif [ $ref_ok -eq 0 ]; then skip slurm "no serial reference"
else slurm_study; fi

# ------------------------------------------------------------ GNU parallel
par_study() {
    t0=$(date +%s)
    P=$T/par
    joblist "$P/study" > "$P/jobs.txt"
    sh scripts/run_parallel.sh "$P/jobs.txt" -j 2 --joblog "$P/jobs.log" >"$P/run1.out" 2>&1 &
    par_pid=$!
    d1=$P/study/$N1/270 d3=$P/study/$(basename "$U2" .txt)/270
    # job 1 killed by itself (SIGTERM); then, once job 3 runs, GNU parallel itself
    if wait_for 120 at_least "$d1" 2; then
        pid=$(ps -eo pid=,args= | awk -v o="--out $d1 " '$2 == "bin/stance" && index($0 " ", o) { print $1 }')
        if [ -n "$pid" ]; then
            kill -TERM $pid
            say "parallel: job 1 (pid $pid) sent SIGTERM at $(gens "$d1") generations done"
        else bad "parallel: no stance process for job 1"; fi
    else bad "parallel: job 1 did not reach 2 generations in 120 s: $(tail -n 3 "$P/run1.out")"; fi
    if wait_for 120 at_least "$d3" 1; then
        kill -TERM $par_pid
        say "parallel: run_parallel.sh (GNU parallel) sent SIGTERM at $(gens "$d3") generations of job 3"
    else bad "parallel: job 3 did not reach 1 generation in 120 s: $(tail -n 3 "$P/run1.out")"; fi
    rc=0; wait $par_pid || rc=$?
    par_pid=""
    g1=$(gens "$d1") g3=$(gens "$d3")
    [ $rc -ne 0 ] && ok || bad "run_parallel.sh interrupted: exit 0"
    awk -F '\t' 'NR > 1 && $1 == 1 && $7 == 143' "$P/jobs.log" | grep -q . && [ "$g1" -gt 0 ] && [ "$g1" -lt $GENS ] \
        && grep -q "^1[[:space:]].*interrupted by signal 15" "$P/run1.out" \
        && ok || bad "parallel: job 1 not logged with exit 143 after a clean stop at 0 < $g1 < $GENS generations"
    # (GNU parallel prints nothing more of a job it stopped: its record says how it ended;
    # a second signal would have killed it before it wrote "interrupted" there)
    [ "$g3" -gt 0 ] && [ "$g3" -lt $GENS ] && grep -q '^stop_reason interrupted' "$d3/record.txt" \
        && ok || bad "parallel: job 3 not stopped cleanly by one SIGTERM at 0 < $g3 < $GENS generations: $(grep stop_reason "$d3/record.txt")"
    sh scripts/run_parallel.sh "$P/jobs.txt" -j 2 --joblog "$P/jobs.log" >"$P/run2.out" 2>&1; rc=$?
    notdone=""
    for k in 1 2 3 4; do
        awk -F '\t' -v k=$k 'NR > 1 && $1 == k { e = $7 } END { exit e != "0" }' "$P/jobs.log" || notdone="$notdone $k"
    done
    [ $rc -eq 0 ] && [ -z "$notdone" ] && ok || bad "run_parallel.sh again: exit $rc, lines not done:$notdone: $(tail -n 3 "$P/run2.out")"
    [ "$(field resumed_from "$d1/record.txt")" = "$g1" ] && [ "$(field resumed_from "$d3/record.txt")" = "$g3" ] \
        && [ "$(gens "$d1")" -eq $GENS ] && [ "$(gens "$d3")" -eq $GENS ] \
        && ok || bad "run_parallel.sh again: jobs 1 and 3 not resumed from generations $g1 and $g3"
    say "parallel: job 1 stopped at $g1 generations, job 3 at $g3; run again (--resume-failed): both resumed from their checkpoints, $(field stop_reason "$d1/record.txt")"
    merge_eval "$P"
    say "parallel: study, kill, interrupt, rerun, merge and evaluate in $(($(date +%s) - t0)) s"
    for w in study merged eval; do same $w par; done
}
if [ -n "$why_par" ]; then skip parallel "$why_par"
elif [ $ref_ok -eq 0 ]; then skip parallel "no serial reference"
else par_study; fi

say "wall time $(($(date +%s) - t_start)) s"
cli_end
