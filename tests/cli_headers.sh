#!/bin/sh
# The public headers: each compiles alone, as C99 (-pedantic -Werror) and, where a C++
# compiler is found, as C++ (the extern "C" guards); include/stance/stance.h includes
# every one of them and gives the version macros. Prints "cli_headers: N passed, N failed".
cd "$(dirname "$0")/.." || exit 2
. tests/common.sh
CC=${CC:-cc}
CXX=${CXX:-$(command -v g++ || command -v c++ || command -v clang++)}
cli_begin cli_headers headers

for h in include/stance/*/*.h include/stance/stance.h; do
    inc=${h#include/}
    printf '#include "%s"\n#include "%s"\nint stance_header_check_%s;\n' "$inc" "$inc" \
        "$(echo "$inc" | tr -c 'a-z0-9\n' '_')" > "$T/h.c"
    if $CC -std=c99 -Wall -Wextra -pedantic -Werror -D_POSIX_C_SOURCE=200809L -Iinclude \
           -fsyntax-only "$T/h.c" 2> "$T/err"; then ok; else bad "$h alone (C99): $(head -3 "$T/err")"; fi
    if [ -n "$CXX" ]; then
        cp "$T/h.c" "$T/h.cpp"
        if $CXX -Wall -Wextra -Werror -Iinclude -fsyntax-only "$T/h.cpp" 2> "$T/err"; then ok
        else bad "$h alone (C++): $(head -3 "$T/err")"; fi
    fi
    case $h in
        */stance.h) ;;
        *) grep -q "^#include \"$inc\"" include/stance/stance.h && ok \
               || bad "include/stance/stance.h does not include $inc" ;;
    esac
done
[ -n "$CXX" ] || echo "cli_headers: no C++ compiler found: the C++ checks were skipped"

# the version macros, as a program sees them
cat > "$T/v.c" <<'EOC'
#include <stdio.h>
#include "stance/stance.h"
int main(void)
{
    printf("%s %d\n", STANCE_VERSION, STANCE_VERSION_NUMBER);
    return 0;
}
EOC
if $CC -std=c99 -Iinclude -o "$T/v" "$T/v.c" 2> "$T/err"; then
    out=$("$T/v")
    want=$(awk '/define STANCE_VERSION_MAJOR/ {a=$3} /define STANCE_VERSION_MINOR/ {b=$3}
                /define STANCE_VERSION_PATCH/ {c=$3}
                END {printf "%d.%d.%d %d", a, b, c, 10000*a + 100*b + c}' include/stance/base/version.h)
    [ "$out" = "$want" ] && ok || bad "version: program prints '$out', the macros say '$want'"
else
    bad "a program including stance/stance.h: $(head -3 "$T/err")"
fi

# the umbrella header after every standard header a C99 program may include first: no
# public name (a parameter called I, a macro of <complex.h>) may clash with theirs
{
    for s in assert complex ctype errno fenv float inttypes iso646 limits locale math \
             setjmp signal stdarg stdbool stddef stdint stdio stdlib string tgmath time \
             wchar wctype; do
        printf '#include <%s.h>\n' "$s"
    done
    printf '#include "stance/stance.h"\nint stance_header_check_std;\n'
} > "$T/std.c"
$CC -std=c99 -Wall -Wextra -pedantic -Werror -D_POSIX_C_SOURCE=200809L -Iinclude -c \
    -o "$T/std.o" "$T/std.c" 2> "$T/err" && ok \
    || bad "stance/stance.h after the standard headers: $(head -3 "$T/err")"

cli_end
