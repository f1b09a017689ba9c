#!/bin/sh
# The AI on a handful of the floor suite's floors (maps/floors,
# docs/floors.md), one seed each, judged as tests/floors.sh judges a
# trial: every loop the truth lists closed, every junction found (a
# decision node within 100 cm), no collision, and the worst decision node
# within its class's bound (30 cm on a rectilinear floor, 50 cm on an
# angled one).  The floors cover the cases: furniture standing out
# of the walls, pillars, walls at 30/45/60 degrees, walls rounded at 1 m
# and more, the loop round the outside of a floor, dead ends and a wide
# hallway's turn; and `explore all` with
# no other command maps every loop of a two-loop floor by itself, says it
# has (status explored) and goes back to where it began.  The figures over
# many seeds are `make sweep`'s (docs/ai.md); these seeds are ones the
# present AI passes, so a change that breaks one of the cases shows here.
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }
num() { sed -n "s/.*\"$2\": *\(-\{0,1\}[0-9.]*\).*/\1/p" "$1" | head -n 1; }
sub() { sed -n "s/.*\"$2\": *{[^}]*\"$3\": *\(-\{0,1\}[0-9.]*\).*/\1/p" "$1" | head -n 1; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

# trial NAME SEED [COMMANDS]: the floor with its truth and script (or
# COMMANDS instead), judged; the report in $T/NAME.json, the log beside it
trial() {
    name=$1 seed=$2 base=maps/floors/$1
    cmds=${3:-$base.commands}
    what="$name seed $seed${3:+ (explore all)}"
    loops=$(grep -c '^loop ' $base.truth)
    bound=30
    grep -q '^class angled' $base.truth && bound=50
    set -- $base.map --truth $base.truth --seed $seed --until $((1500 * loops + 1000)) \
        --report $T/$name.json --log $T/$name.log --quiet
    [ -r "$cmds" ] && set -- "$@" --commands "$cmds"
    botsim "$@" || fail "$name seed $seed: botsim failed"
    r=$T/$name.json
    [ "$(num $r collisions)" = 0 ] || fail "$what: $(num $r collisions) collisions"
    closed=$(num $r loops_closed)
    [ "$closed" -ge "$loops" ] || fail "$what: $closed of $loops loops closed"
    [ "$(sub $r truth junctions_found)" = "$(sub $r truth junctions)" ] ||
        fail "$what: $(sub $r truth junctions_found) of $(sub $r truth junctions) junctions found"
    e=$(sub $r decision_error_cm max)
    le "$e" $bound || fail "$what: the worst decision node $e cm from where it was made (bound $bound)"
    echo "$what: $closed loops, every junction, no collision, worst decision node $e cm (bound $bound)"
}

trial cabinets 1      # light and black furniture 30 cm out of the wall, a black one beside a light one
trial pillars 2       # free-standing columns in the hallways, one built into a face, one near a wall
trial angled 12       # corners cut at 45 degrees, faces at 30 and 60
trial curves 1        # corners rounded at 1 to 3 m, a curved bay
trial outside 1       # the loop round the outside of the floor (left hand), then both blocks inside
trial stubs 2         # a dead end, stubs, and a 3 m hallway round the reflex corner under a block's overhang

# explore all, by itself: every loop of widths, then "explored", then home
trial widths 2 maps/floors/explore-all.commands
grep -q '"event":"status","true":\[[^]]*\],"status":11,' $T/widths.log ||
    fail "widths (explore all): no 'explored' status"
last=$(grep '"event":"status"' $T/widths.log | tail -n 2 | head -n 1)
case $last in *'"status":4,'*) ;; *) fail "widths (explore all): did not go back to its start: $last" ;; esac
echo "floor scenarios passed"
