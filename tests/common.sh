# stance CLI tests — what every tests/cli_*.sh shares. Source it from the repository
# root after `cd`, then call cli_begin NAME:
#     . tests/common.sh
#     cli_begin cli_example        # S, SA, T, ok, bad, expect; end with cli_end
# S is the binary (STANCE=path overrides it), SA its absolute path, T a temporary
# folder removed at exit; ok and bad count checks; cli_end prints
# "NAME: N passed, N failed" and exits non-zero on any failure.

S=${STANCE:-./bin/stance}
case $S in /*) SA=$S ;; *) SA=$(pwd)/$S ;; esac
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*" >&2; }

# cli_begin NAME [STEM]: the closing line's name, and the temporary folder
# /tmp/stance_STEM.XXXXXX (STEM defaults to NAME) as T, removed at exit
cli_begin() {
    cli_name=$1
    T=$(mktemp -d "/tmp/stance_${2:-$1}.XXXXXX") || exit 2
    trap 'rm -rf "$T"' EXIT
    trap 'rm -rf "$T"; exit 130' INT TERM
}

# expect STATUS PATTERN CMD...: CMD exits with STATUS and, if PATTERN is not empty,
# its stderr contains PATTERN (stdout and stderr are left in $T/out and $T/err)
expect() {
    want=$1; pat=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"; rc=$?
    if [ "$rc" -ne "$want" ]; then bad "$* exited $rc, expected $want: $(head -c 300 "$T/err")"; return; fi
    if [ -n "$pat" ] && ! grep -q -- "$pat" "$T/err"; then bad "$*: no '$pat' in: $(head -c 300 "$T/err")"; return; fi
    ok
}

cli_end() {
    echo "$cli_name: $pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}
