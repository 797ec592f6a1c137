#!/bin/sh
# Lays out a study folder whose only controllers are 270 deg (backward) ones, one per
# u_ff, all with the same feedback gains and delays, so that `stance evaluate` fits
# Table 2 (the passive ankle response of Eq 19, 0-70 ms after the onset) for every u_ff:
#   DEST/<u_ff name>/270/best.txt     the gains and delays of CONTROLLER, the u_ff of the
#                                     file (its `uff` lines replace CONTROLLER's)
#   DEST/<u_ff name>/270/groups.txt   CONTROLLER's muscle groups
#   DEST/setup.txt                    a copy of SETUP (the world), if given
# Why the gains do not matter: with tau_fb + tau_trans >= 70 ms (the paper's 80 ms), no
# feedback from the perturbation reaches a muscle before the fit window closes, so
# the 0-70 ms response is the body and its u_ff alone (tests/cli_reproduce.sh checks
# it with a second gain set). The runs fall or stand later; Table 2 does not look.
#
# usage: sh scripts/passive_table.sh [--setup SETUP] CONTROLLER DEST UFF_FILE...
set -e
usage() { sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//; /^set -e/d'; }
[ "$1" = -h ] || [ "$1" = --help ] && { usage; exit 0; }
setup=
if [ "$1" = --setup ]; then setup=$2; shift 2; fi
[ $# -ge 3 ] || { usage >&2; exit 2; }
ctrl=$1 dest=$2
shift 2
[ -f "$ctrl" ] || { echo "passive_table.sh: $ctrl: no such controller file" >&2; exit 1; }
[ -z "$setup" ] || [ -f "$setup" ] || { echo "passive_table.sh: $setup: no such setup file" >&2; exit 1; }
groups=$(awk '$1 == "groups" { print $2; exit }' "$ctrl")
[ -n "$groups" ] || { echo "passive_table.sh: $ctrl: no 'groups FILE' line" >&2; exit 1; }
case $groups in /*) ;; *) groups=$(dirname "$ctrl")/$groups ;; esac
[ -f "$groups" ] || { echo "passive_table.sh: $ctrl: groups file $groups not found" >&2; exit 1; }
for u in "$@"; do
    [ -f "$u" ] || { echo "passive_table.sh: $u: no such u_ff file" >&2; exit 1; }
    grep -q '^uff ' "$u" || { echo "passive_table.sh: $u: no 'uff' lines (not a u_ff file?)" >&2; exit 1; }
    name=$(basename "$u" .txt)
    o=$dest/$name/270
    mkdir -p "$o"
    cp "$groups" "$o/groups.txt"
    {
        echo "# scripts/passive_table.sh: the gains and delays of $ctrl, the u_ff of $u"
        grep -v '^uff ' "$ctrl" | sed 's/^groups .*/groups groups.txt/'
        grep '^uff ' "$u"
    } > "$o/best.txt.tmp"
    mv "$o/best.txt.tmp" "$o/best.txt"
done
[ -z "$setup" ] || cp "$setup" "$dest/setup.txt"
echo "passive_table.sh: $# u_ff -> $dest (270 deg each; evaluate with: bin/stance evaluate $dest)" >&2
