#!/bin/sh
# CLI tests of `make install` and `make uninstall`: into a temporary PREFIX (and again
# staged with DESTDIR) they put bin/stance, lib/libstance.a (the engine: no object of
# src/cli), include/stance/ (every public header), share/stance/ (the data, params/) and
# lib/pkgconfig/stance.pc; the installed binary runs from another folder on the
# installed data (the run of the tree's binary); programs compiled with only
# `cc ex.c $(pkg-config --cflags --libs stance)` (the .pc's fields when pkg-config is
# missing) run on the installed data from anywhere (examples/minimal.c: the installed
# simulate's result); uninstall leaves the tree empty.
# Prints "cli_install: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
cli_begin cli_install install
CC=${CC:-cc}
R=$(pwd)
I=$T/prefix
strip() { sed 's/wall_s [0-9.eE+-]*//; s/ rate [0-9.eE+-]*//' "$1"; }

make -s install PREFIX="$I" > "$T/make.log" 2>&1 && ok || bad "make install: $(tail -n 5 "$T/make.log")"
for f in bin/stance lib/libstance.a lib/pkgconfig/stance.pc include/stance/stance.h \
         include/stance/base/data.h share/stance/model/gait2392_70/model.txt \
         share/stance/controller/default.txt share/stance/study/knee_limit/paper_40/setup.txt; do
    [ -f "$I/$f" ] && ok || bad "install: no $f"
done
nh=$(ls include/stance/*.h include/stance/*/*.h | wc -l)
ni=$(cd "$I" && ls include/stance/*.h include/stance/*/*.h | wc -l)
[ "$nh" -eq "$ni" ] && ok || bad "install: $ni headers, the tree has $nh"
diff -r params "$I/share/stance" > /dev/null && ok || bad "install: share/stance is not params/"
# the library is the engine only
ar t "$I/lib/libstance.a" > "$T/members"
grep -q '^data.o$' "$T/members" && grep -q '^sim.o$' "$T/members" && ok || bad "libstance.a lacks engine objects"
for c in src/cli/*.c; do
    o=$(basename "$c" .c).o
    grep -qx "$o" "$T/members" && bad "libstance.a holds the CLI object $o" || ok
done

# the installed binary, from elsewhere: the installed data, the tree's run
"$SA" simulate --duration 0.2 --quiet > "$T/ref" 2>&1
mkdir -p "$T/away" && cd "$T/away" || exit 2
"$I/bin/stance" simulate --duration 0.2 --out run > out 2> err && ok || bad "installed simulate: $(cat err)"
strip out > outc; strip "$T/ref" > refc
cmp -s outc refc && ok || bad "installed simulate: not the tree's run ($(cat out) / $(cat "$T/ref"))"
grep -q "^posture $I/share/stance/posture/" run/summary.txt \
    && ok || bad "installed simulate: the installed data ($(tail -n 1 run/summary.txt))"
"$I/bin/stance" --version | grep -q '^stance [0-9]' && ok || bad "installed --version"

# a program built against the installed header and library only
cat > ex.c <<'EOC'
#include <stdio.h>
#include "stance/stance.h"
int main(void)
{
    char dir[STANCE_DATA_PATH], err[STANCE_DATA_PATH];
    if (stance_data_find(NULL, NULL, dir, sizeof dir, err, sizeof err)) {
        fprintf(stderr, "ex: %s\n", err);
        return 1;
    }
    printf("%s %s\n", STANCE_VERSION, dir);
    return 0;
}
EOC
if command -v pkg-config > /dev/null 2>&1; then
    flags=$(PKG_CONFIG_PATH="$I/lib/pkgconfig" pkg-config --cflags --libs stance) && ok || bad "pkg-config stance"
    [ "$(PKG_CONFIG_PATH="$I/lib/pkgconfig" pkg-config --modversion stance)" = "$("$SA" --version | cut -d' ' -f2)" ] \
        && ok || bad "pkg-config --modversion is not the binary's version"
else
    echo "cli_install: no pkg-config: the example is built with the fields of stance.pc"
    flags="-I$I/include -L$I/lib -lstance -lm -lpthread"
fi
# shellcheck disable=SC2086
$CC -std=c99 -o ex ex.c $flags 2> cc.err && ok || bad "cc ex.c \$(pkg-config ...): $(head -n 3 cc.err)"
./ex > out 2> err && grep -qx "[0-9.]* $I/share/stance" out \
    && ok || bad "the example finds the installed data from elsewhere ($(cat out err))"
# examples/minimal.c the same way: a trial on the installed data, simulate's result
cp "$R/examples/minimal.c" .
# shellcheck disable=SC2086
$CC -std=c99 -o minimal minimal.c $flags 2> cc.err && ok || bad "cc minimal.c \$(pkg-config ...): $(head -n 3 cc.err)"
./minimal > out 2> err && ok || bad "minimal on the installed library: $(cat err)"
"$I/bin/stance" simulate --controller "$I/share/stance/controller/default.txt" --direction 90 --duration 2 --quiet \
    | sed 's/ steps .*//' > want
[ "$(tail -n 1 out)" = "$(cat want)" ] && ok || bad "minimal: '$(tail -n 1 out)', simulate '$(cat want)'"
cd "$R" || exit 2

make -s uninstall PREFIX="$I" > "$T/make.log" 2>&1 && ok || bad "make uninstall: $(tail -n 5 "$T/make.log")"
left=$(find "$I" -mindepth 1 | head -n 5)
[ -z "$left" ] && ok || bad "uninstall left: $left"

# DESTDIR: staged under it, the data still looked for in PREFIX
make -s install PREFIX=/opt/stance DESTDIR="$T/stage" > "$T/make.log" 2>&1 && ok || bad "make install DESTDIR: $(tail -n 5 "$T/make.log")"
[ -x "$T/stage/opt/stance/bin/stance" ] && [ -f "$T/stage/opt/stance/share/stance/contact/contact.txt" ] \
    && grep -qx 'prefix=/opt/stance' "$T/stage/opt/stance/lib/pkgconfig/stance.pc" \
    && ok || bad "DESTDIR: not staged under it, or the .pc names the stage"
make -s uninstall PREFIX=/opt/stance DESTDIR="$T/stage" > "$T/make.log" 2>&1 && ok || bad "make uninstall DESTDIR"
[ -z "$(find "$T/stage/opt/stance" -mindepth 1 | head -n 5)" ] && ok || bad "uninstall DESTDIR left files"
cli_end
