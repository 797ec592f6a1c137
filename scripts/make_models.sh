#!/bin/sh
# Regenerates the committed model folders params/model/gait2392_70 (tendons as the file
# says: all 70 compliant) and params/model/gait2392_70_rigid22 (the same with
# --rigid-tendons 1: the 22 muscles whose tendon slack length is shorter than their
# optimal fiber length get a rigid tendon; the model the shipped study was optimised
# on) from OpenSim's gait2392 (see params/model/gait2392_70/README.md for every choice
# made here).
# Called by `make models` as: sh scripts/make_models.sh PATH/gait2392_millard2012muscle.osim
# The output does not depend on where the .osim file lives (its source lines name only
# the file's basename); tests/test_osim.c checks that this command reproduces the
# committed files of both folders byte for byte.
set -e
if [ $# -ne 1 ]; then
    echo "usage: sh scripts/make_models.sh PATH/gait2392_millard2012muscle.osim" >&2
    exit 2
fi
ref=$1
root=$(cd "$(dirname "$0")/.." && pwd)
if [ ! -f "$ref" ]; then
    echo "make_models.sh: $ref: no such file (the OpenSim reference models are not in the repo)" >&2
    exit 1
fi

# the 35 muscles of Kaminishi et al. 2019, Fig 1, in the paper's order: right side, then left
m="glut_med1 glut_med2 glut_med3 bifemlh bifemsh sar add_mag2 tfl pect grac glut_max1 glut_max2
   glut_max3 iliacus psoas quad_fem gem peri rect_fem vas_med med_gas lat_gas soleus tib_post
   flex_dig flex_hal tib_ant per_brev per_long per_tert ext_dig ext_hal ercspn intobl extobl"
keep=""
for side in r l; do
    for x in $m; do keep="$keep${keep:+,}${x}_$side"; done
done

"$root/bin/stance" import "$ref" -o "$root/params/model/gait2392_70" --force \
    --lock mtp_angle_r,mtp_angle_l --keep-muscles "$keep"
"$root/bin/stance" import "$ref" -o "$root/params/model/gait2392_70_rigid22" --force \
    --lock mtp_angle_r,mtp_angle_l --keep-muscles "$keep" --rigid-tendons 1
