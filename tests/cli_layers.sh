#!/bin/sh
# The layers of src/ (the LAYERS line of the Makefile, bottom up): a source or header of
# layer L includes only headers of L itself or of a layer below it, whether public
# (include/stance/M/x.h, written "stance/M/x.h") or private (src/M/x.h, written "M/x.h");
# a public header never includes a private one. Every folder of src/ and include/stance/
# is a layer, and every layer has a README.md. Tests and the fuzz targets may use any
# layer. Prints "cli_layers: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*" >&2; }

layers=$(sed -n '/^LAYERS/,/[^\\]$/p' Makefile | sed 's/^LAYERS *= *//; s/\\//g' | tr -s ' \n' '  ')
[ -n "$layers" ] && ok || bad "no LAYERS line in the Makefile"
# rank NAME: position of layer NAME in $layers (1 = bottom), empty if not a layer
rank() { i=0; for l in $layers; do i=$((i + 1)); [ "$l" = "$1" ] && { echo $i; return; }; done; }

for d in src/*/ include/stance/*/; do
    [ -d "$d" ] || continue
    l=$(basename "$d")
    [ -n "$(rank "$l")" ] && ok || bad "$d: not a layer of the Makefile's LAYERS"
done
for l in $layers; do
    [ -f "src/$l/README.md" ] && ok || bad "src/$l/README.md: missing (what the layer holds, what it may use)"
done

# every include line of every file of a layer
tmp=$(mktemp) || exit 2
trap 'rm -f "$tmp"' EXIT INT TERM
for f in src/*/*.c src/*/*.h include/stance/*/*.h include/stance/*.h; do
    [ -f "$f" ] || continue
    case $f in
        include/stance/*/*) own=$(echo "$f" | cut -d/ -f3); public=1 ;;
        include/stance/*)   own=top; public=1 ;;
        *)                  own=$(echo "$f" | cut -d/ -f2); public=0 ;;
    esac
    grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" | while IFS= read -r line; do
        n=${line%%:*}
        inc=$(printf '%s' "$line" | sed 's/.*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/')
        printf '%s\t%s\t%s\t%s\t%s\n' "$f" "$n" "$own" "$public" "$inc"
    done
done > "$tmp"
[ -s "$tmp" ] && ok || bad "no include lines found"

# judge: reads "file<TAB>line<TAB>layer<TAB>public<TAB>include" lines, prints a line
# for every include that goes up, names no layer, or leaves the public headers
judge() {
    while IFS="$(printf '\t')" read -r f n own public inc; do
        case $inc in
            stance/*/*) m=$(echo "$inc" | cut -d/ -f2); file=include/$inc ;;
            stance/*)   m=top; file=include/$inc ;;
            */*)        m=$(echo "$inc" | cut -d/ -f1); file=src/$inc
                        [ "$public" = 1 ] && { echo "$f:$n: public header includes private $inc"; continue; } ;;
            *)          echo "$f:$n: \"$inc\" names no layer (write \"stance/LAYER/x.h\" or \"LAYER/x.h\")"; continue ;;
        esac
        [ -f "$file" ] || { echo "$f:$n: $inc: no such header ($file)"; continue; }
        [ "$own" = top ] && continue             # the umbrella header includes all
        [ "$m" = top ] && { echo "$f:$n: layer $own includes the umbrella header $inc"; continue; }
        ro=$(rank "$own"); rm_=$(rank "$m")
        [ -n "$rm_" ] || { echo "$f:$n: $inc: $m is not a layer"; continue; }
        [ "$rm_" -le "$ro" ] || echo "$f:$n: layer $own includes $inc of the higher layer $m"
    done
}
bad_lines=$(judge < "$tmp")
if [ -z "$bad_lines" ]; then ok; else bad "includes that go up:"; printf '%s\n' "$bad_lines" >&2; fi
echo "includes checked: $(wc -l < "$tmp" | tr -d ' ')"

# the judge can fail: made-up includes that go up, leave the public headers, name no
# layer or no file are each reported; one that goes down is not
printf '%s\t1\tbase\t0\tstance/cli/x.h\n' src/base/x.c > "$tmp"        # up (public)
printf '%s\t2\tmodel\t0\tcli/cmd.h\n' src/model/x.c >> "$tmp"          # up (private)
printf '%s\t3\tsim\t1\tdynamics/inertia.h\n' include/stance/sim/x.h >> "$tmp"  # public -> private
printf '%s\t4\tsim\t0\tsim.h\n' src/sim/x.c >> "$tmp"                     # no layer
printf '%s\t5\tsim\t0\tstance/sim/nothing.h\n' src/sim/x.c >> "$tmp"      # no file
printf '%s\t6\tcli\t0\tstance/base/error.h\n' src/cli/x.c >> "$tmp"       # down: fine
r=$(judge < "$tmp" | sed 's/^[^:]*:\([0-9]*\):.*/\1/' | tr '\n' ' ')
[ "$r" = "1 2 3 4 5 " ] && ok || bad "the judge reported lines '$r' of the made-up includes, expected '1 2 3 4 5 '"

echo "cli_layers: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
