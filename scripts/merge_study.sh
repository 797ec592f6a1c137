#!/bin/sh
# Assembles a finished study (one folder per (u_ff, direction) written by
# `stance optimize`, as laid out by scripts/study_jobs.sh: ROOT/<u_ff name>/<deg>/) into
# the params/study layout:
#   DEST/<u_ff name>/<deg>/best.txt, groups.txt   the controller (a `simulate
#                                                 --controller` file) for all 12 directions
#   DEST/<u_ff name>/<deg>/history.tsv, record.txt  for the optimised ones
#   DEST/<u_ff name>/<deg>/MIRROR                 for 120..240: "mirror of <deg'>"
#   DEST/<u_ff name>/index.tsv                    direction, source, best_j, best_stood,
#                                                 generations, stop_reason
#   DEST/setup.txt                                a copy of ROOT/setup.txt if there is
#                                                 one: the world (model, limits, contact,
#                                                 posture) the gains were optimised under,
#                                                 read by stance evaluate / reproduce
# Mirroring: the paper optimises 270 300 330 0 30 60 90 and takes 120..240 as mirror
# images (180 - deg). The controller of the mirrored direction is the same file: the
# gains belong to groups shared by both sides and u_ff is one value per muscle type,
# so swapping right and left muscles (stance_controller_mirror) leaves it unchanged;
# tests/test_search.c checks that runs at deg and 180 - deg with one controller give
# mirrored activations (muscle i <-> its other-side twin) to 1e-6.
# A run whose record.txt has no final stop reason (interrupted, running) is merged as
# it stands, with a warning that says whether its checkpoint.bin is there to resume it.
#
# usage: sh scripts/merge_study.sh ROOT [DEST]     (DEST default params/study)
set -e
if [ $# -lt 1 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
    sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'
    [ $# -ge 1 ] && exit 0 || exit 2
fi
root=$1
dest=${2:-params/study}
[ -d "$root" ] || { echo "merge_study.sh: $root: no such folder" >&2; exit 1; }
mirror() { echo $(( (540 - $1) % 360 )); }   # 180 - deg in [0, 360)
val() { awk -v k="$1" '$1 == k { sub(/^[^ ]+ /, ""); print; exit }' "$2"; }
n=0
for u in "$root"/*/; do
    u=${u%/}
    name=$(basename "$u")
    found=0
    for d in "$u"/*/; do [ -f "$d/best.txt" ] && found=1; done
    [ $found -eq 1 ] || continue
    mkdir -p "$dest/$name"
    idx="$dest/$name/index.tsv"
    : > "$idx.tmp"
    for d in "$u"/*/; do
        d=${d%/}
        deg=$(basename "$d")
        [ -f "$d/best.txt" ] || { echo "merge_study.sh: $d: no best.txt (not started?), skipped" >&2; continue; }
        # an unfinished run (interrupted, running) is merged as it stands; whether it can
        # go on depends on its checkpoint, which a finished study removes
        if ! grep -q '^stop_reason \(max-iter\|converged\|cmaes\|stood\)' "$d/record.txt" 2>/dev/null; then
            if [ -f "$d/checkpoint.bin" ]; then more="its checkpoint.bin is there: --resume continues it"
            else more="no checkpoint.bin: it cannot be resumed, its best is final"; fi
            echo "merge_study.sh: warning: $d has not finished ($(val stop_reason "$d/record.txt"); $more)" >&2
        fi
        o="$dest/$name/$deg"
        mkdir -p "$o"
        for f in best.txt groups.txt history.tsv record.txt; do cp "$d/$f" "$o/$f"; done
        rm -f "$o/MIRROR"
        printf '%s\toptimized\t%s\t%s\t%s\t%s\n' "$deg" "$(val best_j "$d/record.txt")" \
            "$(val best_stood "$d/record.txt")" "$(val generations "$d/record.txt")" \
            "$(val stop_reason "$d/record.txt")" >> "$idx.tmp"
        m=$(mirror "$deg")
        if [ "$m" != "$deg" ] && [ ! -f "$u/$m/best.txt" ]; then
            mo="$dest/$name/$m"
            mkdir -p "$mo"
            cp "$d/best.txt" "$d/groups.txt" "$mo/"
            rm -f "$mo/history.tsv" "$mo/record.txt"
            echo "mirror of $deg (180 - $deg): the same controller, see scripts/merge_study.sh" > "$mo/MIRROR"
            printf '%s\tmirror of %s\t%s\t%s\t%s\t%s\n' "$m" "$deg" "$(val best_j "$d/record.txt")" \
                "$(val best_stood "$d/record.txt")" "$(val generations "$d/record.txt")" "-" >> "$idx.tmp"
        fi
    done
    { printf 'direction\tsource\tbest_j\tbest_stood\tgenerations\tstop_reason\n'; sort -n "$idx.tmp"; } > "$idx"
    rm -f "$idx.tmp"
    n=$((n + 1))
    echo "merge_study.sh: $name -> $dest/$name ($(($(wc -l < "$idx") - 1)) directions)" >&2
done
[ $n -gt 0 ] || { echo "merge_study.sh: no <u_ff>/<deg>/best.txt under $root" >&2; exit 1; }
if [ -f "$root/setup.txt" ]; then
    cp "$root/setup.txt" "$dest/setup.txt.tmp" && mv "$dest/setup.txt.tmp" "$dest/setup.txt"
    echo "merge_study.sh: $root/setup.txt -> $dest/setup.txt" >&2
fi
