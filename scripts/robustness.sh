#!/bin/sh
# How robust is a controller that stands? Each controller is re-simulated eight ways with
# `stance simulate`: as optimised (its direction D), at D + DELTA degrees, with the error
# tolerances halved (rtol 5e-5, atol 5e-6), without the perturbation, under a third
# of it (1 cm, --amplitude 0.01), carried on to HORIZON s instead of 5 (`stance
# evaluate --robustness` makes these five runs, to 4x its duration), and with all 22
# gains (KP and KD) multiplied by 1 + STEP and by 1 - STEP. A stance that survives only
# the first is a chaotic fluke of its optimisation; the paper's criterion (the mass
# center above 0.9 m for 5 s) asks only for the first.
#
# usage: sh scripts/robustness.sh [--setup FILE] [--delta DEG] [--horizon S] [--gain-step STEP]
#                                 [--jobs N] DIR...
#   DIR        a folder holding best.txt (an optimize output folder, e.g.
#              params/study/knee_limit/study_40/uff_balanced_n2.98/30); its direction is
#              the --direction of the settings line of DIR/record.txt (else of best.txt);
#              a mirrored folder of scripts/merge_study.sh (DIR/MIRROR) is named by it
#   --setup F  the world the controllers were optimised in (a study's setup.txt: model,
#              limits, contact, posture); default: the folder two levels up holds one
#   --delta D  the direction offset (default 1)
#   --horizon S  how long the run carried on goes on (default 20 s, 4x the paper's 5)
#   --gain-step STEP  the relative change of the gains (default 0.001: x1.001, x0.999)
#   --jobs N   simulations at a time (default 1)
# Prints one tab-separated line per DIR (the columns: dir, direction, then stood (1/0)
# and T_fall (s) of each run, and J of the nominal one; then the run carried on to
# HORIZON and the two with scaled gains), then a summary line on stderr:
# how many of the DIRs stand each way. $STANCE names the binary (default bin/stance).
set -e
usage() { sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'; }
S=${STANCE:-bin/stance}
setup= delta=1 jobs=1 horizon=20 step=0.001
while [ $# -gt 0 ]; do
    case $1 in
    --setup) [ $# -ge 2 ] || { echo "robustness.sh: --setup needs a file" >&2; exit 2; }; setup=$2; shift 2 ;;
    --delta) [ $# -ge 2 ] || { echo "robustness.sh: --delta needs a number" >&2; exit 2; }; delta=$2; shift 2 ;;
    --horizon) [ $# -ge 2 ] || { echo "robustness.sh: --horizon needs a number" >&2; exit 2; }; horizon=$2; shift 2 ;;
    --gain-step) [ $# -ge 2 ] || { echo "robustness.sh: --gain-step needs a number" >&2; exit 2; }; step=$2; shift 2 ;;
    --jobs) [ $# -ge 2 ] || { echo "robustness.sh: --jobs needs a number" >&2; exit 2; }; jobs=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "robustness.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
    esac
done
[ $# -ge 1 ] || { usage >&2; exit 2; }
case $delta in ''|*[!0-9.-]*) echo "robustness.sh: --delta: expected a number, got '$delta'" >&2; exit 2 ;; esac
# VALUE is an unsigned decimal number with 0 < VALUE (< MAX if given)
in_range() {
    case $1 in ''|*[!0-9.]*|*.*.*|.) return 1 ;; esac
    awk -v v="$1" -v m="${2:-}" 'BEGIN { exit !(v + 0 > 0 && (m == "" || v + 0 < m + 0)) }'
}
in_range "$horizon" || { echo "robustness.sh: --horizon: expected a positive number of seconds, got '$horizon'" >&2; exit 2; }
in_range "$step" 1 || { echo "robustness.sh: --gain-step: expected a number between 0 and 1, got '$step'" >&2; exit 2; }
case $jobs in ''|*[!0-9]*|0) echo "robustness.sh: --jobs: expected a positive integer, got '$jobs'" >&2; exit 2 ;; esac
[ -z "$setup" ] || [ -f "$setup" ] || { echo "robustness.sh: --setup $setup: no such file" >&2; exit 1; }
# the direction a folder's controller is for: a mirrored folder of scripts/merge_study.sh
# (a MIRROR file) is named by its direction; else its optimisation's --direction
direction_of() {
    if [ -f "$1/MIRROR" ]; then
        d=$(basename "$1")
        case $d in ''|*[!0-9]*) echo "robustness.sh: $1: a MIRROR folder not named by its direction" >&2; return 1 ;; esac
        echo "$d"; return 0
    fi
    for f in "$1/record.txt" "$1/best.txt"; do
        [ -f "$f" ] || continue
        d=$(sed -n 's/.*--direction \([-0-9.e+]*\).*/\1/p' "$f" | head -n 1)
        [ -n "$d" ] && { echo "$d"; return 0; }
    done
    return 1
}
for d in "$@"; do
    [ -f "$d/best.txt" ] || { echo "robustness.sh: $d: no best.txt" >&2; exit 1; }
    direction_of "$d" >/dev/null || { echo "robustness.sh: $d: no --direction in record.txt or best.txt" >&2; exit 1; }
done
T=$(mktemp -d /tmp/stance_robust.XXXXXX)
trap 'rm -rf "$T"' EXIT INT TERM
# one run: FILE OPTIONS...; FILE gets "stood t_fall j" (or "error")
sim() {
    out=$1; shift
    "$S" simulate "$@" --quiet 2>"$out.err" | awk '{ print $2, $4, $10 }' >"$out" || true
    [ -s "$out" ] || echo "error" >"$out"
}
# controller file IN with its gains times FACTOR, written to OUT; its groups and uff_file
# paths, relative to IN's folder ABSDIR, made absolute (OUT is elsewhere)
scale_gains() {
    awk -v f="$3" -v d="$4" '$1 == "gain" && NF >= 4 { $3 = sprintf("%.17g", $3 * f); $4 = sprintf("%.17g", $4 * f) }
        ($1 == "groups" || $1 == "uff_file") && NF >= 2 && substr($2, 1, 1) != "/" { $2 = d "/" $2 }
        { print }' "$1" >"$2"
}
# the eight runs of a controller optimised for direction D: "TAG OPTIONS" lines, in
# the order of $tags (gup and gdown run a copy of the controller with scaled gains)
tags="nom plus tol still third long gup gdown"
runs_of() {
    echo "nom --direction $1"
    echo "plus --direction $(awk -v a="$1" -v b="$delta" 'BEGIN { print a + b }')"
    echo "tol --direction $1 --rtol 5e-5 --atol 5e-6"
    echo "still --no-perturbation"
    echo "third --direction $1 --amplitude 0.01"
    echo "long --direction $1 --duration $horizon"
    echo "gup --direction $1"
    echo "gdown --direction $1"
}
# the world of folder DIR: --setup's, else DIR/../../setup.txt if there is one
setup_of() {
    if [ -n "$setup" ]; then echo "$setup"
    elif [ -f "$1/../../setup.txt" ]; then echo "$1/../../setup.txt"; fi
}
i=0 n=0
for dir in "$@"; do
    i=$((i + 1))
    su=$(setup_of "$dir")
    w=""; [ -z "$su" ] || w="--setup $su"
    runs_of "$(direction_of "$dir")" >"$T/runs"
    abs=$(cd "$dir" && pwd)
    scale_gains "$dir/best.txt" "$T/$i.gup.txt" "$(awk -v e="$step" 'BEGIN { printf "%.17g", 1 + e }')" "$abs"
    scale_gains "$dir/best.txt" "$T/$i.gdown.txt" "$(awk -v e="$step" 'BEGIN { printf "%.17g", 1 - e }')" "$abs"
    while read -r tag opts; do
        ctl="$dir/best.txt"
        case $tag in gup|gdown) ctl="$T/$i.$tag.txt" ;; esac
        # shellcheck disable=SC2086
        sim "$T/$i.$tag" --controller "$ctl" $w $opts &
        n=$((n + 1))
        [ $((n % jobs)) -ne 0 ] || wait
    done <"$T/runs"
done
wait
printf 'dir\tdirection\tstood\tt_fall\tJ\tstood_plus\tt_fall_plus\tstood_tol2\tt_fall_tol2\tstood_unperturbed\tt_fall_unperturbed\tstood_third\tt_fall_third\tstood_long\tt_fall_long\tstood_gain_up\tt_fall_gain_up\tstood_gain_down\tt_fall_gain_down\n'
i=0
for dir in "$@"; do
    i=$((i + 1))
    for tag in $tags; do
        if [ "$(cat "$T/$i.$tag")" = error ]; then
            echo "robustness.sh: $dir ($tag): stance simulate failed: $(cat "$T/$i.$tag.err")" >&2
            exit 1
        fi
    done
    # stood, T_fall and J of the nominal run, stood and T_fall of the others
    row="$dir	$(direction_of "$dir")	$(tr ' ' '\t' <"$T/$i.nom")"
    for tag in ${tags#nom }; do row="$row	$(cut -d' ' -f1-2 "$T/$i.$tag" | tr ' ' '\t')"; done
    printf '%s\n' "$row"
done | tee "$T/table"
awk -F '\t' -v d="$delta" -v h="$horizon" -v e="$step" '{ n++; a += $3; b += $6; c += $8; e2 += $10; g += $12; l += $14; u += $16; w += $18 }
    END { printf "robustness.sh: of %d: %d stand, %d at +%s deg, %d with halved tolerances, %d unperturbed, %d under 1 cm, %d to %s s, %d with gains x(1+%s), %d x(1-%s)\n", n, a, b, d, c, e2, g, l, h, u, e, w, e > "/dev/stderr" }' "$T/table"
