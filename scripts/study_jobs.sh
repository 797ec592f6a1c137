#!/bin/sh
# Prints the job list of a study: one `bin/stance optimize ...` command per (u_ff file,
# direction), for the 7 directions the paper optimises (270 300 330 0 30 60 90; the
# other 5 are their mirror images, see scripts/merge_study.sh). Any scheduler can run
# the lines: scripts/run_parallel.sh (GNU parallel, local or over ssh),
# scripts/slurm_array.sh (a Slurm array, task id = line number), or plain `sh`.
# Every command passes --resume, so re-running a line continues its checkpoint (or
# starts it fresh) and a finished job returns at once.
#
# usage: sh scripts/study_jobs.sh [--out ROOT] [--jobs N] [--directions "D ..."]
#                                 [--selected DIR/selected.tsv] [UFF_FILE ...]
#                                 [-- EXTRA OPTIONS]
#   --out ROOT        outputs go to ROOT/<u_ff name>/<direction>/ (default out/study)
#   --jobs N          threads per optimisation (default 1; lambda = 18 keeps up to 18 busy)
#   --directions "…"  default "270 300 330 0 30 60 90"
#   --selected FILE   take the u_ff files listed in a selected.tsv of
#                     `stance uff-candidates` (column 5, relative to its folder)
#   --start-from NAME continue in ||u_ff||^2 direction by direction: the optimisation
#                     of direction D starts from the best controller of the finished
#                     u_ff NAME at the same D (ROOT/NAME/D/best.txt). That file is
#                     snapshotted now into ROOT/starts/NAME/D/ (best.txt, groups.txt), and
#                     the command names the snapshot as --controller-template, so that
#                     a resume always finds the start it was hashed with; an existing
#                     snapshot is kept (a warning says if the source has changed since)
#   -- EXTRA          appended to every command (e.g. -- --max-iter 1500 --seed 1);
#                     everything after it is EXTRA, so the u_ff files come before it
# Example:
#   sh scripts/study_jobs.sh --selected out/uff-candidates/selected.tsv --jobs 2 > jobs.txt
set -e
out=out/study
jobs=1
dirs="270 300 330 0 30 60 90"
from=""
files=""
extra=""
while [ $# -gt 0 ]; do
    case $1 in
    --out) out=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --directions) dirs=$2; shift 2 ;;
    --start-from) from=$2; shift 2 ;;
    --selected)
        sel=$2; shift 2
        [ -f "$sel" ] || { echo "study_jobs.sh: $sel: no such file" >&2; exit 1; }
        d=$(dirname "$sel")
        for f in $(awk -F '\t' 'NR > 1 && $5 != "" { print $5 }' "$sel"); do files="$files $d/$f"; done ;;
    --) shift; extra="$*"; break ;;
    -h|--help) sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'; exit 0 ;;
    -*) echo "study_jobs.sh: unknown option $1" >&2; exit 2 ;;
    *) files="$files $1"; shift ;;
    esac
done
if [ -z "$files" ]; then
    echo "study_jobs.sh: no u_ff file (give files or --selected FILE; try --help)" >&2
    exit 2
fi
case " $extra " in
*" --controller-template "*)
    [ -z "$from" ] || { echo "study_jobs.sh: --start-from and -- --controller-template both name the start; give one" >&2; exit 2; } ;;
esac
# the snapshot of ROOT/NAME/D as the start of direction D (printed: its best.txt)
snapshot() {
    src=$out/$from/$1 snap=$out/starts/$from/$1
    [ -f "$src/best.txt" ] && [ -f "$src/groups.txt" ] \
        || { echo "study_jobs.sh: --start-from $from: $src has no best.txt and groups.txt (not run?)" >&2; return 1; }
    grep -q '^stop_reason \(max-iter\|converged\|cmaes\|stood\)' "$src/record.txt" 2>/dev/null \
        || echo "study_jobs.sh: warning: $src has not finished; its best so far is the start" >&2
    if [ -f "$snap/best.txt" ]; then
        cmp -s "$src/best.txt" "$snap/best.txt" \
            || echo "study_jobs.sh: warning: kept the snapshot $snap/best.txt; $src/best.txt has changed since" >&2
    else
        mkdir -p "$snap"
        cp "$src/groups.txt" "$snap/groups.txt"
        sed 's/^groups .*/groups groups.txt/' "$src/best.txt" > "$snap/best.txt.tmp"
        mv "$snap/best.txt.tmp" "$snap/best.txt"
    fi
    echo "$snap/best.txt"
}
for f in $files; do
    [ -f "$f" ] || { echo "study_jobs.sh: $f: no such file" >&2; exit 1; }
    name=$(basename "$f" .txt)
    for d in $dirs; do
        tmpl=""
        if [ -n "$from" ]; then
            [ "$from" != "$name" ] || { echo "study_jobs.sh: --start-from $from is the u_ff being optimised" >&2; exit 2; }
            tmpl=" --controller-template $(snapshot "$d")" || exit 1
        fi
        echo "bin/stance optimize --uff $f --direction $d --out $out/$name/$d --jobs $jobs --resume$tmpl${extra:+ $extra}"
    done
done
