#!/bin/sh
# The delayed study for one u_ff: the 7 optimised directions (270 300 330 0 30 60 90;
# 120..240 are their mirror images, scripts/merge_study.sh), each with the paper's
# 40 + 40 ms delays, in the order that makes partial results useful:
#   1. 270 deg by the delay ladder of scripts/delay_continuation.sh, from the zero-delay
#      controller params/controller/default.txt;
#   2. every other direction by a one-rung ladder at 0.04 s started from the gains found
#      for 270 deg; if that finds no standing candidate, by the full ladder from
#      params/controller/default.txt.
# Outputs: ROOT/<u_ff name>/<deg>/ (stage folders, best.txt, groups.txt, and
# record.txt/history.tsv of the final stage copied beside them), the layout
# scripts/merge_study.sh reads. Everything is resumable: re-run the same command after an
# interruption; finished directions return at once.
#
# usage: sh scripts/study_delayed.sh --uff FILE [--root params/study]
#            [--directions "270 300 330 0 30 60 90"] [--jobs N]
#            [--ladder-args "DELAY_CONTINUATION OPTIONS"] [-- EXTRA OPTIMIZE OPTIONS]
#   --ladder-args  passed to every scripts/delay_continuation.sh call (e.g. "--lambda 8")
set -e
uff=""; root=params/study; dirs="270 300 330 0 30 60 90"; jobs=0; extra=""; ladder=""
while [ $# -gt 0 ]; do
    case $1 in
    --uff) uff=$2; shift 2 ;;
    --root) root=$2; shift 2 ;;
    --directions) dirs=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --ladder-args) ladder=$2; shift 2 ;;
    --) shift; extra="$*"; break ;;
    -h|--help) sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'; exit 0 ;;
    *) echo "study_delayed.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
[ -f "$uff" ] || { echo "study_delayed.sh: --uff FILE: '$uff' is not a file" >&2; exit 2; }
name=$(basename "$uff" .txt)
here=$(dirname "$0")
first=""
# the last rung of a ladder folder (stage_K_tauD with the largest K)
last_rung() { ls -d "$1"/stage_* | awk -F/ '{ split($NF, p, "_"); print p[2] "\t" $0 }' | sort -n | tail -n 1 | cut -f2; }
for d in $dirs; do
    out=$root/$name/$d
    if [ -z "$first" ]; then
        # shellcheck disable=SC2086
        sh "$here/delay_continuation.sh" --uff "$uff" --direction "$d" --out "$out" \
            --jobs "$jobs" $ladder -- $extra
        first=$out/best.txt
        last=$(last_rung "$out")
    else
        set +e
        # shellcheck disable=SC2086
        sh "$here/delay_continuation.sh" --uff "$uff" --direction "$d" --out "$out/from_$(basename "$(dirname "$first")")" \
            --template "$first" --delays 0.04 --jobs "$jobs" $ladder -- $extra
        rc=$?
        set -e
        if [ $rc -eq 0 ]; then
            src=$out/from_$(basename "$(dirname "$first")")
        elif [ $rc -eq 1 ]; then
            echo "study_delayed.sh: $d deg: the $(basename "$(dirname "$first")") deg gains found nothing standing; full ladder" >&2
            # shellcheck disable=SC2086
            sh "$here/delay_continuation.sh" --uff "$uff" --direction "$d" --out "$out/ladder" \
                --jobs "$jobs" $ladder -- $extra
            src=$out/ladder
        else
            exit $rc
        fi
        cp "$src/best.txt" "$src/groups.txt" "$out/"
        last=$(last_rung "$src")
    fi
    for f in record.txt history.tsv; do cp "$last/$f" "$out/$f.tmp" && mv "$out/$f.tmp" "$out/$f"; done
    echo "$name $d: $(awk '$1 == "best_j" || $1 == "best_stood" || $1 == "generations" { printf "%s %s  ", $1, $2 }' "$out/record.txt")"
done
