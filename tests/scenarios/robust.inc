# robust.inc - sourced by the robust_*.sh scenarios (issue 12): one error
# check for every tool.  (Not a .sh: the runner runs every .sh.)
#
#   run TOOL STATUS TEXT ARGS...   TOOL ARGS must exit with STATUS and say
#                                  one line on stderr holding TEXT
#   no_temps DIR WHAT              no temporary (hidden or *tmp*) in DIR
fail() { echo "FAIL: $*" >&2; exit 1; }
run() {
    tool=$1 want_rc=$2 want=$3
    shift 3
    rc=0
    "$tool" "$@" > $T/out.txt 2> $T/err.txt || rc=$?
    [ "$rc" -eq "$want_rc" ] || fail "$tool $*: status $rc, not $want_rc: $(cat $T/err.txt)"
    [ "$(wc -l < $T/err.txt)" -eq 1 ] || fail "$tool $*: not one error line: $(cat $T/err.txt)"
    grep -qF -- "$want" $T/err.txt || fail "$tool $*: '$(cat $T/err.txt)' does not say '$want'"
}
no_temps() { if ls -A "$1" | grep -q '^\.\|tmp'; then fail "$2: temporary left: $(ls -A "$1")"; fi; }
