#!/bin/sh
# radio_loop.sh - the radio acceptance run (issue 6): maps/loop.map mapped
# over a bad link, 20 % of the packets lost and one byte in a thousand
# corrupted.  The graph botmon rebuilds from botsim's radio log is exactly
# the robot's final graph (botsim --graph, its simulator-only truth column
# aside), every node arrived through acknowledgements and resends (the run
# ends with nothing waiting), the channel did corrupt packets, and not one
# corrupted message was accepted.
set -u
T=$NAVBOT_TMP
fail() { echo "FAIL: $*"; exit 1; }
field() { sed -n "s/.*\"$1\": *\([0-9.a-z]*\).*/\1/p" "$2" | head -1; }

# A node resent for a lost acknowledgement is a chance event: over loop.map
# at this loss it happens 0 to 4 times a run (none for seeds 1, 2 and 5 of
# the sensor models of December 2026, 1 to 4 for 3, 4 and 6; with the AI of
# issue 13, none for 3 and 7, 1 or 2 for 4, 6 and 8 to 12), so the run is
# pinned to a seed that exercises it; a change to any model can move it.
botsim maps/loop.map --seed 4 --loss 0.2 --corrupt 0.001 --quiet --radio-log "$T/run.rlog" \
    --graph "$T/robot.graph" --report "$T/run.json" || fail "botsim exit $?"
botmon -q --stats --graph "$T/monitor.graph" "$T/run.rlog" >"$T/stats.txt" || fail "botmon exit $?"
botmon -q --stats --json "$T/run.rlog" >"$T/stats.json" || fail "botmon --json exit $?"

# the graphs: the robot's (truth stripped, docs/graph-format.md) and botmon's
sed -e 's/ truth=[^ ]*//' -e 's/ origin=[^ ]*//' "$T/robot.graph" >"$T/robot.shared"
diff "$T/robot.shared" "$T/monitor.graph" || fail "botmon's graph is not the robot's"
nodes=$(sed -n 's/^navbot-graph 1 nodes=\([0-9]*\)$/\1/p' "$T/monitor.graph")
[ "$nodes" -ge 40 ] || fail "only $nodes nodes mapped"
[ "$(field loops_closed "$T/run.json")" -ge 1 ] || fail "the loop was not closed"

# delivered: nothing left waiting, through losses, retransmissions and resends
grep -q '"delivered": true' "$T/run.json" || fail "the radio still had nodes waiting at the end"
lost=$(field lost "$T/stats.json")
retx=$(field retransmissions "$T/stats.json")
repeats=$(field node_repeats "$T/stats.json")
[ "$lost" -gt 1000 ] || fail "expected the 20 % loss to cost packets, got $lost"
[ "$retx" -gt 1000 ] || fail "expected retransmissions, got $retx"
[ "$repeats" -ge 1 ] || fail "expected a node resent for a lost acknowledgement"

# corrupted by the channel, caught, none accepted
corrupted=$(field corrupted_packets "$T/stats.json")
crc=$(field crc_errors "$T/stats.json")
[ "$corrupted" -ge 5 ] || fail "expected corrupted packets, got $corrupted"
[ "$crc" -ge 1 ] || fail "expected the CRC to catch corruption, got $crc"
[ "$(field corrupted_accepted "$T/stats.json")" = 0 ] || fail "corrupted messages accepted: $(cat "$T/stats.json")"
grep -q '^corrupted accepted 0$' "$T/stats.txt" || fail "text stats disagree: $(cat "$T/stats.txt")"

echo "radio loop: $nodes nodes rebuilt exactly; $lost packets lost, $retx retransmissions, $repeats node resends; $corrupted packets corrupted, $crc caught by the CRC, 0 accepted"
