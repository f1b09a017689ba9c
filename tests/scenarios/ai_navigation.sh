#!/bin/sh
# Navigation on a graph the robot made itself: map vansco.map (seed 2),
# then tests/navtrial.sh runs seeded trials from a fresh robot put at a
# decision node with that graph loaded: 20 goals among the decision nodes
# and 20 with every other goal a cubicle (an unknown node).  A trial counts
# when the robot reaches the goal node within 50 cm of where the node was
# made.  The figures (99% and 95%) are measured over many maps and
# pairs by `make sweep`; here every trial of these seeds must succeed,
# bar one of the cubicle set.
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }
botsim maps/vansco.map --seed 2 --commands maps/vansco.commands --until 4000 --graph $T/g.graph \
    --report $T/map.json --quiet
grep -q '"loops_closed": 4' $T/map.json || fail "the map did not close its four loops"
B=$(command -v botsim)
sh tests/navtrial.sh --botsim "$B" --pairs 20 --seed 2 --jobs 2 $T/g.graph >$T/dec.txt
cat $T/dec.txt
grep -q '^navigation: 20 of 20 ' $T/dec.txt || fail "decision goals: $(tail -n 1 $T/dec.txt)"
sh tests/navtrial.sh --botsim "$B" --pairs 20 --seed 2 --unknown --jobs 2 $T/g.graph >$T/unk.txt
cat $T/unk.txt
grep -q '^navigation: \(19\|20\) of 20 ' $T/unk.txt || fail "goals with cubicles: $(tail -n 1 $T/unk.txt)"
# a bad graph is refused with a one-line error
echo "navbot-graph 1 nodes=3" >$T/bad.graph
if botsim maps/vansco.map --graph-in $T/bad.graph --until 1 --quiet 2>$T/err.txt; then fail "bad graph accepted"; fi
[ "$(wc -l <$T/err.txt)" -eq 1 ] || fail "bad graph: $(cat $T/err.txt)"
echo "navigation scenarios passed"
