#!/bin/sh
# radio_telemetry.sh - a plain botsim robot (no --firmware) reports itself
# over the radio as the firmware does: a status each second (with the
# board's 25 C and the AI's status), pose and sensors every 250 ms.  A
# clean 30 s loop.map run must decode (botmon --json) to about that many
# of each, the pose dead-reckoned from encoders that really counted, and
# the sensors as the API reads them (the left IR sees the followed wall).
set -u
T=$NAVBOT_TMP
fail() { echo "FAIL: $*"; exit 1; }

botsim maps/loop.map --quiet --until 30 --radio-log "$T/t.rlog" || fail "botsim exit $?"
botmon --json "$T/t.rlog" >"$T/t.json" || fail "botmon exit $?"
count() { grep -c "\"from\":\"robot\",\"type\":\"$1\"" "$T/t.json"; }
poses=$(count pose)
sensors=$(count sensors)
statuses=$(count status)
# 30 s and the settling after it: at least 120 of each, 30 statuses
[ "$poses" -ge 120 ] || fail "only $poses pose messages"
[ "$sensors" -ge 120 ] || fail "only $sensors sensors messages"
[ "$statuses" -ge 30 ] || fail "only $statuses status messages"
grep '"type":"status"' "$T/t.json" | grep -v '"temp":25,' && fail "a status without the board's temperature"
grep '"type":"status"' "$T/t.json" | grep -q '"ai":"mapping"' || fail "no status says the AI is mapping"
last=$(grep '"type":"pose"' "$T/t.json" | tail -1)
enc1=$(echo "$last" | sed -n 's/.*"enc1":\(-*[0-9]*\).*/\1/p')
x=$(echo "$last" | sed -n 's/.*"x":\(-*[0-9]*\).*/\1/p')
[ "${enc1#-}" -ge 100 ] || fail "the encoders hardly counted: $last"
[ "${x#-}" -ge 1 ] || fail "the dead-reckoned pose did not move: $last"
grep '"type":"sensors"' "$T/t.json" | grep -q '"ir":\[[^]]*,[0-9][0-9]*,[^,]*\]' || fail "the left IR never saw the wall"
grep '"type":"sensors"' "$T/t.json" | grep -q '"sonar":[1-9]' || fail "no sonar reading"
echo "telemetry: $poses poses, $sensors sensors, $statuses statuses in 30 s; last $last"
