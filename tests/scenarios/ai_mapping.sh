#!/bin/sh
# The AI maps through botsim, judged against ground truth (maps/*.truth):
#   loop.map at noise 0 and 1: the loop closes, mapping stops, every
#     decision node within 30 cm of where it stands, no collision;
#   vansco.map with its commands file: all four inner loops, a decision
#     node at every junction and an unknown node at every cubicle opening
#     but at most one, no collision; then three goals on the graph just made.
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }
# num FILE KEY: the first number after "KEY": (nested objects: the key
# inside them, e.g. max of decision_error_cm via jkey)
num() { sed -n "s/.*\"$2\": *\(-\{0,1\}[0-9.]*\).*/\1/p" "$1" | head -n 1; }
sub() { sed -n "s/.*\"$2\": *{[^}]*\"$3\": *\([0-9.]*\).*/\1/p" "$1" | head -n 1; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

for noise in 0 1; do
    r=$T/loop$noise.json
    botsim maps/loop.map --noise $noise --seed 1 --truth maps/loop.truth --report $r --log $T/loop$noise.log --quiet
    [ "$(num $r loops_closed)" = 1 ] || fail "loop.map noise $noise: loops_closed $(num $r loops_closed)"
    [ "$(num $r collisions)" = 0 ] || fail "loop.map noise $noise: $(num $r collisions) collisions"
    e=$(sub $r decision_error_cm max)
    le "$e" 30 || fail "loop.map noise $noise: a decision node $e cm from its truth"
    [ "$(sub $r truth junctions_found)" = "$(sub $r truth junctions)" ] || fail "loop.map noise $noise: junctions"
    # it closed the loop (status 2) and then stopped (status 0, idle) for good
    grep -q '"status":2' $T/loop$noise.log || fail "loop.map noise $noise: no loop-closed status"
    last=$(grep '"event":"status"' $T/loop$noise.log | tail -n 1)
    case $last in *'"status":0'*) ;; *) fail "loop.map noise $noise: did not stop: $last" ;; esac
done

# vansco: the four loops (with the cluster of four decision nodes at the
# central cross), then three goals on the fresh graph
cp maps/vansco.commands $T/v.commands
cat >>$T/v.commands <<'GOALS'
goto near 921 -693
goto near -155 735
goto near 278 -8
GOALS
r=$T/vansco.json
botsim maps/vansco.map --seed 1 --commands $T/v.commands --truth maps/vansco.truth --until 5000 \
    --report $r --graph $T/vansco.graph --quiet
[ "$(num $r loops_closed)" = 4 ] || fail "vansco: loops_closed $(num $r loops_closed)"
[ "$(num $r collisions)" = 0 ] || fail "vansco: $(num $r collisions) collisions"
[ "$(sub $r truth junctions_found)" = "$(sub $r truth junctions)" ] ||
    fail "vansco: $(sub $r truth junctions_found) of $(sub $r truth junctions) junctions"
# one cubicle opening of 32 may be missed (over 30 seeds the AI finds
# 927 of 960: docs/notes/ai.md); two fail
[ "$(sub $r truth openings_found)" -ge $(($(sub $r truth openings) - 1)) ] ||
    fail "vansco: $(sub $r truth openings_found) of $(sub $r truth openings) cubicle openings"
[ "$(num $r navigations)" = 3 ] || fail "vansco: $(num $r navigations) navigations"
[ "$(num $r navigations_ok)" = 3 ] || fail "vansco: $(num $r navigations_ok) of 3 goals reached"
head -n 1 $T/vansco.graph | grep -q '^navbot-graph 1 nodes=[0-9]* origin=650.000,1183.000,0.000$' ||
    fail "vansco graph header: $(head -n 1 $T/vansco.graph)"
# the central cross: the thesis's cluster of four decision nodes, one in
# each quadrant around the junction, each made by a different loop
cx=$(awk '$1 == "junction" && $2 == "c" { print $3 }' maps/vansco.truth)
cy=$(awk '$1 == "junction" && $2 == "c" { print $4 }' maps/vansco.truth)
quads=$(grep ' type=decision ' $T/vansco.graph |
    sed 's/.* loop=\([0-9]*\) .*truth=\([-0-9.]*\),\([-0-9.]*\).*/\1 \2 \3/' |
    awk -v cx="$cx" -v cy="$cy" '{ dx = $2 - cx; dy = $3 - cy
        if (dx * dx + dy * dy < 80 * 80) { q[(dx > 0) + 2 * (dy > 0)] = 1; l[$1] = 1 } }
        END { for (k in q) nq++; for (k in l) nl++; print nq + 0, nl + 0 }')
[ "$quads" = "4 4" ] || fail "vansco: decision nodes at the central cross in $quads (quadrants, loops), not 4 4"
# every link between two decision nodes points the way the world does:
# the second node lies ahead along the link's direction, and less far off
# its axis than the larger of 35 cm and half the gap (a clone linked across
# the diagonal of a crossing would break this)
bad=$(grep '^node ' $T/vansco.graph | awk '
    { id = ""; for (i = 2; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
      id = f["id"]; type[id] = f["type"]; links[id] = f["links"]; split(f["truth"], t, ","); tx[id] = t[1]; ty[id] = t[2] }
    END { for (a in links) { if (type[a] != "decision") continue; n = split(links[a], l, ",")
        for (d = 1; d <= n; d++) { b = l[d]; if (b == "-" || type[b] != "decision") continue
            dx = tx[b] - tx[a]; dy = ty[b] - ty[a]
            gap = d == 1 ? dx : d == 2 ? dy : d == 3 ? -dx : -dy; skew = (d % 2) ? dy : dx; if (skew < 0) skew = -skew
            lim = gap / 2 > 35 ? gap / 2 : 35
            if (gap <= 0 || skew > lim) printf "%s-%s ", a, b } } }')
[ -z "$bad" ] || fail "vansco: links between decision nodes that point the wrong way: $bad"
echo "mapping scenarios passed"
