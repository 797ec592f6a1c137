#!/bin/sh
# CLI tests of `stance animate` and `stance plot` on a 1 s run of the paper's condition
# (simulate --out writes animation.svg by default there): frame counts at two frame
# rates, the elements of the frames, every coordinate inside the viewBox, the size a
# 5 s run's animation would have, the plots, the refusals (no run folder, no world.txt,
# a bad --fps, plots there already) and, when a Chromium is installed, two headless
# screenshots at two virtual times: neither blank, and not the same picture. The SVG
# parsed back with our XML reader: tests/test_view.c. Prints "cli_view: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_view
count() { grep -o "$1" "$2" | wc -l | tr -d ' '; }

"$S" simulate --duration 1 --quiet --out "$T/run" >"$T/o" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && [ -s "$T/run/animation.svg" ] && [ -s "$T/run/world.txt" ] && ok || bad "simulate --out: exit $rc, $(cat "$T/e")"
A=$T/run/animation.svg
n=$(count 'class="frame"' "$A")
[ "$n" = 26 ] && grep -q 'data-frames="26" data-fps="25"' "$A" && ok || bad "1 s at 25 fps: $n frames, 26 expected"
for e in 'rect class="floor"' 'path class="skeleton"' 'circle class="com"' 'circle class="com-ground"' 'path class="com-line"'; do
    [ "$(count "<$e" "$A")" = 52 ] && ok || bad "$e: $(count "<$e" "$A") in 26 frames of 2 views"
done
[ "$(count '<polygon class="foot"' "$A")" = 104 ] && ok || bad "two foot outlines in each view of each frame: $(count '<polygon class="foot"' "$A")"
[ "$(count '<animate attributeName="visibility" calcMode="discrete"' "$A")" = 26 ] && ok || bad "one discrete visibility animation per frame"
[ "$(count '<path class="muscles"' "$A")" -ge 52 ] && ok || bad "muscle paths in every view of every frame"
# every coordinate of the real run's frames inside the viewBox: x, y, cx, cy, x1..y2
# attributes, rect extents, and the x y pairs of points and d
r=$(awk '
    match($0, /viewBox="0 0 [0-9.]+ [0-9.]+"/) { split(substr($0, RSTART + 9, RLENGTH - 10), v, " "); W = v[3]; H = v[4] }
    /class="frame"/ { inframe = 1 }
    inframe {
        line = $0
        while (match(line, / (x|y|cx|cy|x1|y1|x2|y2)="-?[0-9.]+"/)) {
            a = substr(line, RSTART + 1, RLENGTH - 1); line = substr(line, RSTART + RLENGTH)
            split(a, kv, "="); val = kv[2]; gsub(/"/, "", val); n++
            lim = (kv[1] ~ /x/) ? W : H
            if (val + 0 < 0 || val + 0 > lim) out++
        }
        line = $0
        while (match(line, / (points|d)="[^"]*"/)) {
            a = substr(line, RSTART, RLENGTH); line = substr(line, RSTART + RLENGTH)
            sub(/^ (points|d)="/, "", a); gsub(/[^-0-9.]+/, " ", a)
            k = split(a, num, " ")
            for (i = 1; i <= k; i++) { n++; lim = (i % 2) ? W : H; if (num[i] + 0 < 0 || num[i] + 0 > lim) out++ }
        }
    }
    END { print n + 0, out + 0 }' "$A")
set -- $r
[ "$1" -gt 20000 ] && [ "$2" = 0 ] && ok || bad "coordinates inside the viewBox: $2 of $1 outside"
# a 5 s run (126 frames) stays under 2 MB
b=$(wc -c < "$A")
awk -v b="$b" 'BEGIN { exit !(b / 26 * 126 < 2e6) }' && ok || bad "$b bytes for 26 frames: a 5 s run would pass 2 MB"

# stance animate: the same run at 10 fps, elsewhere
"$S" animate "$T/run" -o "$T/a10.svg" --fps 10 >"$T/o" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && [ "$(cat "$T/o")" = "frames 11 fps 10 file $T/a10.svg" ] && [ "$(count 'class="frame"' "$T/a10.svg")" = 11 ] \
    && ok || bad "animate --fps 10: exit $rc, '$(cat "$T/o")' $(cat "$T/e")"
"$S" animate "$T/run" --fps=25 -o "$T/a25.svg" >/dev/null 2>&1 && cmp -s "$T/a25.svg" "$A" && ok || bad "animate at 25 fps differs from simulate's animation.svg"
(cd "$T" && "$SA" animate run --fps 5 >/dev/null 2>&1) && [ "$(count 'class="frame"' "$A")" = 6 ] && ok || bad "animate from another folder (world.txt's absolute paths): RUN_DIR/animation.svg at 5 fps"
expect 2 "expected RUN_DIR" "$S" animate
expect 2 "fps must be" "$S" animate "$T/run" --fps 0
expect 2 "unknown option" "$S" animate "$T/run" --bogus
expect 1 "not a folder" "$S" animate "$T/none"
mkdir "$T/bare"
expect 1 "$T/bare/world.txt: no such file" "$S" animate "$T/bare"

# stance plot
"$S" plot "$T/run" >"$T/o" 2>"$T/e"; rc=$?
[ $rc -eq 0 ] && [ "$(cat "$T/o")" = "plots 7 dir $T/run/plots" ] && ok || bad "plot: exit $rc, '$(cat "$T/o")' $(cat "$T/e")"
rows=$(grep -c '^[0-9]' "$T/run/com.sto")
for f in com_height:1 com_sway:2 activations:6 floor:2 contact_forces:6 cop:4; do
    p=$T/run/plots/${f%%:*}.svg
    [ "$(count '<polyline class="series"' "$p")" = "${f#*:}" ] && ok || bad "$p: $(count '<polyline class="series"' "$p") series, ${f#*:} expected"
    pts=$(sed -n 's/.*<polyline class="series"[^>]*points="\([^"]*\)".*/\1/p' "$p" | head -1 | wc -w | tr -d ' ')
    [ "$pts" = "$rows" ] && ok || bad "$p: $pts points in a series, $rows rows recorded"
done
grep -q '>ESP (ercspn_l)<' "$T/run/plots/activations.svg" && grep -q '>MGS (med_gas_l)<' "$T/run/plots/activations.svg" && ok || bad "activations.svg: the Fig 6 muscles"
expect 1 "already holds plots (com_height.svg); give --force" "$S" plot "$T/run"
"$S" plot "$T/run" --force >/dev/null 2>&1 && ok || bad "plot --force"
"$S" plot "$T/run" --out "$T/pl" >/dev/null 2>&1 && [ -s "$T/pl/cop.svg" ] && ok || bad "plot --out DIR"
expect 1 "world.txt" "$S" plot "$T/bare"

# a browser shows it: two virtual times, neither blank (a white page is ~2.4 KB), not the same
B=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
if [ -n "$B" ]; then
    shot() { timeout 120 "$B" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=600,640 \
        --virtual-time-budget="$1" --screenshot="$2" "file://$A" >/dev/null 2>&1; }
    "$S" animate "$T/run" >/dev/null 2>&1
    shot 100 "$T/s1.png"; shot 700 "$T/s2.png"
    s1=$(wc -c < "$T/s1.png" 2>/dev/null || echo 0); s2=$(wc -c < "$T/s2.png" 2>/dev/null || echo 0)
    [ "$s1" -gt 10000 ] && [ "$s2" -gt 10000 ] && ok || bad "screenshots of $B: $s1 and $s2 bytes (blank?)"
    cmp -s "$T/s1.png" "$T/s2.png" && bad "the screenshots at two virtual times are the same picture" || ok
else
    echo "cli_view: no chromium installed: the browser check is skipped"
fi
cli_end
