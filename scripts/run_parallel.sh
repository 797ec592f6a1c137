#!/bin/sh
# Runs a job list (one shell command per line, e.g. from scripts/study_jobs.sh) with
# GNU parallel, on this machine or on several over ssh.
#
# usage: sh scripts/run_parallel.sh JOBLIST [-j N] [--sshlogin LOGINS] [--joblog FILE]
#   -j N              jobs at once per machine (default 1); with `optimize --jobs T`
#                     in the lines, keep N x T <= the cores of a machine
#   --sshlogin LOGINS GNU parallel's --sshlogin (e.g. "2/node1,2/node2,:" — ":" is this
#                     machine); the project must be at the same path on every machine
#                     (a shared file system: each job writes its checkpoint and results
#                     into its --out folder), with bin/stance built there
#   --joblog FILE     default JOBLIST.log; rerunning this script skips the lines that
#                     finished (--resume-failed reruns the failed and interrupted ones;
#                     they continue from their checkpoints since the lines pass --resume)
# Interrupting this script (Ctrl-C, kill) makes GNU parallel send one SIGTERM to the
# running jobs (--termseq: SIGKILL only after 30 s): each abandons its current
# generation and exits 143, its last checkpoint intact (a repeated signal kills it at
# once; checkpoints are replaced by rename, so even then it is intact). The jobs run
# in the project folder (where bin/stance is), whatever the current one.
# Exit status: 0 every line finished; N lines failed or were interrupted (101: over 100):
# rerun the same command to continue them; 255 GNU parallel itself was interrupted.
set -e
if [ $# -lt 1 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
    sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'
    [ $# -ge 1 ] && exit 0 || exit 2
fi
list=$1; shift
n=1; login=""; log="$list.log"
while [ $# -gt 0 ]; do
    case $1 in
    -j) n=$2; shift 2 ;;
    --sshlogin) login=$2; shift 2 ;;
    --joblog) log=$2; shift 2 ;;
    *) echo "run_parallel.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
[ -f "$list" ] || { echo "run_parallel.sh: $list: no such file" >&2; exit 1; }
abs() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }
list=$(abs "$list")
log=$(abs "$log")
command -v parallel >/dev/null 2>&1 || { echo "run_parallel.sh: GNU parallel is not installed" >&2; exit 1; }
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
if [ -n "$login" ]; then
    exec parallel --jobs "$n" --joblog "$log" --resume-failed --line-buffer --tagstring '{#}' \
        --termseq TERM,30000,KILL,25 --sshlogin "$login" --workdir "$root" < "$list"
fi
exec parallel --jobs "$n" --joblog "$log" --resume-failed --line-buffer --tagstring '{#}' \
    --termseq TERM,30000,KILL,25 < "$list"
