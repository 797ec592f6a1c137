#!/bin/sh
# A Slurm array job: task i runs line i of a job list (from scripts/study_jobs.sh) with
# as many threads as the task has CPUs. Submit from the project folder (the lines name
# bin/stance and params/ relative to it; the task runs in the submit folder):
#   sh scripts/study_jobs.sh --selected out/uff-candidates/selected.tsv > jobs.txt
#   sbatch --array=1-$(wc -l < jobs.txt) scripts/slurm_array.sh jobs.txt
# (add %K to the array range to run at most K at once; override the #SBATCH defaults
# below on the sbatch command line). The log of task i is slurm-<array id>_<i>.out in
# the submit folder, appended to when the task runs again.
# Time limit: 120 s before it Slurm sends SIGUSR1 to this script (--signal), which
# passes SIGTERM to stance: no new candidate starts, the generation is abandoned, the
# checkpoint stays. If that run finished at least one generation, the task requeues
# itself (scontrol requeue) and continues from its checkpoint when it starts again;
# else it exits 143 (raise --time). scancel sends SIGTERM to every process of the task:
# stance stops the same way, the task ends CANCELLED (exit 143) and is not requeued;
# resubmit the same array and every line continues from its checkpoint (--resume), a
# finished one returns at once.
# Exit status: that of stance (0 stopped, 1 bad input, 143 interrupted), 2 not in an
# array, 1 no such list or line, 127 no bin/stance in the submit folder.
#SBATCH --job-name=stance-study
#SBATCH --cpus-per-task=6
#SBATCH --time=24:00:00
#SBATCH --output=slurm-%A_%a.out
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@120
set -e
list=${1:-jobs.txt}
[ -n "$SLURM_ARRAY_TASK_ID" ] || { echo "slurm_array.sh: not in a Slurm array (SLURM_ARRAY_TASK_ID unset)" >&2; exit 2; }
cd "${SLURM_SUBMIT_DIR:-.}"
[ -f "$list" ] || { echo "slurm_array.sh: $list: no such file (in $(pwd))" >&2; exit 1; }
line=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$list")
[ -n "$line" ] || { echo "slurm_array.sh: $list has no line $SLURM_ARRAY_TASK_ID" >&2; exit 1; }
set -f
set -- $line
[ -x "$1" ] || { echo "slurm_array.sh: $1: not an executable in $(pwd) (submit from the project folder)" >&2; exit 127; }
# the optimisation's folder: the word after --out, and how far its record is
out=$(echo "$line" | awk '{ for (i = 1; i < NF; i++) if ($i == "--out") o = $(i + 1); print o }')
gens() { awk '$1 == "generations" { print $2; exit }' "$out/record.txt" 2>/dev/null || true; }
before=$(gens)
task=${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}
echo "slurm_array.sh: task $task (job $SLURM_JOB_ID, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname), ${SLURM_CPUS_PER_TASK:-1} CPUs, ${before:-0} generations done: $line" >&2
# SIGUSR1 (the time limit is near): stop stance and requeue. SIGTERM (scancel, the
# time limit itself) reaches stance directly: only wait for it
requeue=0
trap 'requeue=1; kill -TERM "$pid" 2>/dev/null || true' USR1
trap ':' TERM INT
# the last --jobs wins: one thread per CPU of the task
"$@" --jobs "${SLURM_CPUS_PER_TASK:-1}" &
pid=$!
rc=0; wait "$pid" || rc=$?
while kill -0 "$pid" 2>/dev/null; do rc=0; wait "$pid" || rc=$?; done
[ "$requeue" -eq 1 ] || exit "$rc"
after=$(gens)
if [ "$rc" -ne 0 ] && [ "${after:-0}" -gt "${before:-0}" ]; then
    echo "slurm_array.sh: task $task: time limit near, stopped at ${after} generations (exit $rc); requeued" >&2
    scontrol requeue "$task" && exit 0
    echo "slurm_array.sh: task $task: scontrol requeue failed: resubmit the array" >&2
elif [ "$rc" -ne 0 ]; then
    echo "slurm_array.sh: task $task: time limit near and no generation finished in this run (exit $rc): not requeued, raise --time" >&2
fi
exit "$rc"
