#!/bin/sh
# botsim's fault knobs on the command line: --gaps, --gap-width and
# --start-jitter reach the run (the report's "faults" and "start_pose"),
# the same seed gives the same start, and bad values are refused with one
# line and exit status 2.
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }
run() { botsim maps/test/corridor.map --ai none --until 1 --quiet "$@"; }
field() { sed -n "s/^  \"$1\": \(.*\),\$/\1/p" "$2"; }

run --report $T/plain.json
[ "$(field start_pose $T/plain.json)" = "[1050.0, 1048.0, 0.0]" ] || fail "plain start: $(field start_pose $T/plain.json)"
field faults $T/plain.json | grep -q '"gaps": 0, "gap_cm": 3, "start_jitter": \[0, 0\]' || fail "plain faults"

run --seed 5 --gaps 0.4 --gap-width 2.5 --start-jitter 12,6 --ir-noise 2 --dark 0.1 --slip 3 --sonar-loss 0.2 --report $T/a.json
run --seed 5 --gaps 0.4 --gap-width 2.5 --start-jitter 12,6 --ir-noise 2 --dark 0.1 --slip 3 --sonar-loss 0.2 --report $T/b.json
run --seed 6 --start-jitter 12,6 --report $T/c.json
f=$(field faults $T/a.json)
[ "$f" = '{"ir_noise": 2, "dark": 0.1, "slip": 3, "sonar_loss": 0.2, "gaps": 0.4, "gap_cm": 2.5, "start_jitter": [12, 6]}' ] ||
    fail "faults: $f"
a=$(field start_pose $T/a.json)
[ "$a" != "[1050.0, 1048.0, 0.0]" ] || fail "the jitter did not move the start"
[ "$a" = "$(field start_pose $T/b.json)" ] || fail "same seed, different start"
[ "$a" != "$(field start_pose $T/c.json)" ] || fail "another seed, the same start"

for bad in "--gaps 1.5" "--gaps -1" "--gap-width 0" "--start-jitter 5" "--start-jitter 5,x" "--start-jitter 5,6,7" \
           "--start-jitter -1,0" "--start-jitter 1,200"; do
    # shellcheck disable=SC2086
    if run $bad 2>$T/err; then fail "accepted $bad"; else rc=$?; fi
    [ "$rc" -eq 2 ] || fail "$bad: exit status $rc"
    grep -q '^botsim: ' $T/err || fail "$bad: no message"
done
echo ok
