#!/bin/sh
# botsim end to end: a mapping run of maps/loop.map with every record
# (report JSON with its required keys, event log, graph, picture), the same
# seed repeating it byte for byte (but for the wall-clock fields) and
# another seed not; bad input (missing or corrupt map, no placement,
# unknown option or AI, malformed script line, bad --seed, a run that fails
# part way) gets a one-line error naming the problem, a non-zero exit and
# no output file, not even a temporary one, and what can be checked before
# the run is (output paths, picture type, the whole script); the default
# robot is found from any directory; the report's strings are valid JSON;
# the two 3D cameras draw different frames; the progress line is written
# only when stderr is a terminal, with --realtime too.
set -eu
T=$NAVBOT_TMP
M=maps
fail() { echo "FAIL: $*" >&2; exit 1; }
have_python=false
if command -v python3 >/dev/null 2>&1 && python3 -c 'import json' 2>/dev/null; then have_python=true; fi

# --help: every option, exit 0
botsim --help > $T/help.txt || fail "--help exits non-zero"
for o in --robot --ai --commands --seed --noise --until --report --graph --graph-png --graph-in --log \
         --truth --frames --every --3d --3d-camera --realtime --start --ai-period --radio-log --radio-pty --loss \
         --corrupt --bandwidth --latency --turnaround --ir-noise --dark --slip --sonar-loss --quiet; do
    grep -q -- "$o" $T/help.txt || fail "--help does not mention $o"
done
grep -q 'settles: 3 s more' $T/help.txt || fail "--help does not say that --until is followed by the settling"

# ---- a good run ----------------------------------------------------------
botsim $M/loop.map --seed 3 --report $T/r.json --log $T/l.jsonl --graph $T/g.txt --graph-png $T/g.png \
    --truth $M/loop.truth --quiet > $T/out.txt 2> $T/err.txt || fail "loop run failed: $(cat $T/err.txt)"
[ ! -s $T/out.txt ] || fail "--quiet printed: $(cat $T/out.txt)"
[ ! -s $T/err.txt ] || fail "stderr is not a terminal, but botsim wrote: $(cat $T/err.txt)"
for f in r.json l.jsonl g.txt g.png; do [ -s $T/$f ] || fail "$f not written"; done
head -c 8 $T/g.png | od -An -c | grep -q 'P   N   G' || fail "graph picture is not a PNG"
keys="sim_seconds wall_seconds realtime_factor ticks distance_cm collisions nodes loops_closed loop_gap_cm node_error_cm goal_reached"
if $have_python; then
    python3 - $T/r.json $T/l.jsonl $keys <<'EOF' || fail "report or log check failed"
import json, sys
r = json.load(open(sys.argv[1]))
missing = [k for k in sys.argv[3:] if k not in r]
assert not missing, "report lacks %s" % missing
assert r["ticks"] == round(r["sim_seconds"] * 1000), (r["ticks"], r["sim_seconds"])
assert r["sim_seconds"] > 100 and r["loops_closed"] == 1, r
assert isinstance(r["goal_reached"], bool)
assert set(r["nodes"]) == {"total", "landmark", "decision", "unknown"}
assert r["nodes"]["total"] == r["nodes"]["landmark"] + r["nodes"]["decision"] + r["nodes"]["unknown"] > 10
assert set(r["node_error_cm"]) == {"mean", "max"}
assert r["wall_seconds"] > 0 and abs(r["realtime_factor"] - r["sim_seconds"] / r["wall_seconds"]) < 0.02 * r["realtime_factor"] + 1
assert r["truth"]["junctions"] > 0, r.get("truth")
events = set()
with open(sys.argv[2]) as f:
    for n, line in enumerate(f, 1):
        e = json.loads(line)
        assert {"t", "event", "true"} <= set(e), (n, e)
        events.add(e["event"])
assert events <= {"collision", "beep", "node", "status", "text", "scan", "timeout", "command"}, events
assert {"node", "status", "scan"} <= events, events
EOF
else
    echo "note: no python3: checking the report's keys with grep only"
    for k in $keys; do grep -q "^  \"$k\": " $T/r.json || fail "report lacks $k"; done
fi

# ---- determinism -----------------------------------------------------------
botsim $M/loop.map --seed 3 --report $T/r2.json --log $T/l2.jsonl --graph $T/g2.txt --quiet
cmp -s $T/l.jsonl $T/l2.jsonl || fail "same seed, different logs"
cmp -s $T/g.txt $T/g2.txt || fail "same seed, different graphs"
wallfree() { grep -v -e '"wall_seconds"' -e '"realtime_factor"' -e '"truth"' -e '"ai_cost"' "$1"; } # host time, not the run's
wallfree $T/r.json > $T/r.a
wallfree $T/r2.json > $T/r.b
cmp -s $T/r.a $T/r.b || fail "same seed, reports differ beyond the wall clock: $(diff $T/r.a $T/r.b | head -5)"
botsim $M/loop.map --seed 4 --report $T/r3.json --log $T/l3.jsonl --quiet
if cmp -s $T/l.jsonl $T/l3.jsonl; then fail "another seed gives the same log"; fi
wallfree $T/r3.json > $T/r.c
if cmp -s $T/r.a $T/r.c; then fail "another seed gives the same report"; fi

# ---- bad input ----------------------------------------------------------------
# expect_fail WANT OUTPUTS -- ARGS: botsim ARGS must fail with exactly one
# error line containing WANT and leave none of OUTPUTS behind.
expect_fail() {
    want=$1 outs=$2
    shift 2
    rm -f $T/bad.err
    if botsim "$@" > $T/bad.out 2> $T/bad.err; then fail "accepted: botsim $*"; fi
    n=$(wc -l < $T/bad.err)
    [ "$n" -eq 1 ] || fail "botsim $*: $n error lines: $(cat $T/bad.err)"
    head -1 $T/bad.err | grep -q "^botsim: " || fail "botsim $*: error does not start 'botsim: ': $(cat $T/bad.err)"
    grep -qF -- "$want" $T/bad.err || fail "botsim $*: error '$(head -1 $T/bad.err)' does not say '$want'"
    [ ! -s $T/bad.out ] || fail "botsim $*: wrote to stdout: $(cat $T/bad.out)"
    for o in $outs; do [ ! -e $T/$o ] || fail "botsim $*: left $o behind"; done
    if ls -A $T | grep -q 'tmp\|^\.'; then fail "botsim $*: left a temporary file: $(ls -A $T | grep 'tmp\|^\.')"; fi
}
OUTS="x.json x.jsonl x.txt x.png x.rlog"
REC="--report $T/x.json --log $T/x.jsonl --graph $T/x.txt --graph-png $T/x.png --radio-log $T/x.rlog"

expect_fail "$T/none.map: cannot open" "$OUTS" $T/none.map $REC
printf 'line 0 0 10 10\nrect 5 5 0 3\nrobot 100 100 0\n' > $T/corrupt.map
expect_fail "corrupt.map:2: rect: width and height must not be zero" "$OUTS" $T/corrupt.map $REC
mapedit build $M/loop.map -o $T/loop.qt
head -c 300 $T/loop.qt > $T/trunc.qt
expect_fail "trunc.qt: length 300 does not match" "$OUTS" $T/trunc.qt $REC
printf 'rect 100 100 500 500\n' > $T/noplace.map
expect_fail "the map places no robot" "$OUTS" $T/noplace.map $REC
expect_fail "overlaps a wall" "$OUTS" $M/loop.map --start 400,400,0 $REC
expect_fail "unknown option: --frobnicate" "$OUTS" $M/loop.map --frobnicate $REC
expect_fail "missing MAP" "$OUTS" $REC
expect_fail "more than one MAP" "$OUTS" $M/loop.map $M/loop.map $REC
expect_fail "unknown AI" "$OUTS" $M/loop.map --ai wander $REC
expect_fail "$T/nocmds.txt: cannot open" "$OUTS" $M/loop.map --commands $T/nocmds.txt $REC
printf 'map right\n# then\nforward 5\n' > $T/cmd.txt
expect_fail "cmd.txt:3: forward needs SPEED (-9..9) and TICKS (1..32767)" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
printf '@soon map right\n' > $T/cmd.txt
expect_fail "cmd.txt:1: '@soon': the time must be @SECONDS" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
printf 'explore near 10 east right\n' > $T/cmd.txt
expect_fail "cmd.txt:1: near needs X Y" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
for s in x -1 1e16 1.5x ''; do
    expect_fail "--seed: '$s'" "$OUTS" $M/loop.map --seed "$s" $REC
done
expect_fail "missing value for: --seed" "$OUTS" $M/loop.map $REC --seed
expect_fail "--seed: '1.5' is not a whole number" "$OUTS" $M/loop.map --seed 1.5 $REC
expect_fail "--ai-period: '35.5' is not a whole number" "$OUTS" $M/loop.map --ai-period 35.5 $REC
expect_fail "--start X,Y,DEG: '0x' is not a decimal number" "$OUTS" $M/loop.map --start 100,100,0x $REC
expect_fail "unknown option: --frobnicate (see botsim --help)" "$OUTS" $M/loop.map --frobnicate $REC
expect_fail "--noise: 'loud' is not a decimal number" "$OUTS" $M/loop.map --noise loud $REC
expect_fail "--dark: '2' out of range [0, 1]" "$OUTS" $M/loop.map --dark 2 $REC
# failures once the run has started: the event and radio logs must not be
# left half-written
printf 'goto near 0 0\n' > $T/cmd.txt
expect_fail "script line 1: no decision node near 0 0 yet" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
expect_fail "$T/none.truth: cannot open" "$OUTS" $M/loop.map --truth $T/none.truth $REC

# ---- checked before the run ---------------------------------------------------
# Each of these would otherwise fail only after the run (or part way): the
# frames directory shows that no tick was simulated (its first frame is
# drawn at 1 ms).
rm -rf $T/fr
BEFORE="--frames $T/fr --every 100000"
noframe() { [ ! -e $T/fr/frame00000.png ] || fail "$1: the run started before the error"; rm -rf $T/fr; }
mkdir -p $T/hw
expect_fail "$T/hw/nodir/g.txt: cannot create" "hw/r.json hw/l.jsonl hw/nodir/g.txt" $M/loop.map \
    --report $T/hw/r.json --log $T/hw/l.jsonl --graph $T/hw/nodir/g.txt $BEFORE
noframe "a graph in a missing directory"
expect_fail "$T/hw/nodir/r.json: cannot create" "hw/l.jsonl hw/g.txt" $M/loop.map \
    --report $T/hw/nodir/r.json --log $T/hw/l.jsonl --graph $T/hw/g.txt $BEFORE
noframe "a report in a missing directory"
if ls $T/hw | grep -q .; then fail "left in hw/: $(ls $T/hw)"; fi
expect_fail "$T/x.bmp: unknown picture type (use .png, .svg or .pdf)" "$OUTS x.bmp" $M/loop.map \
    $REC --graph-png $T/x.bmp $BEFORE
noframe "--graph-png x.bmp"
expect_fail "$T/nodir/x.svg: cannot create" "$OUTS" $M/loop.map --graph-png $T/nodir/x.svg \
    --report $T/x.json --log $T/x.jsonl $BEFORE
noframe "--graph-png in a missing directory"
printf 'beep 1 10\nwait 2\nmap right\n' > $T/cmd.txt
expect_fail "cmd.txt:3: an AI command, but the run has no AI (--ai none)" "$OUTS" $M/loop.map --ai none \
    --commands $T/cmd.txt $REC $BEFORE
noframe "an AI command with --ai none"
# options that would do nothing without another
expect_fail "--3d needs --frames DIR" "$OUTS" $M/loop.map --3d $REC
expect_fail "--every needs --frames DIR" "$OUTS" $M/loop.map --every 500 $REC
expect_fail "--3d-camera needs --3d" "$OUTS" $M/loop.map --frames $T/fr --3d-camera overview $REC
expect_fail "--3d-camera needs follow or overview, not: above" "$OUTS" $M/loop.map --frames $T/fr --3d \
    --3d-camera above $REC
rm -rf $T/fr
# script times: at most 10^6 s (they are counted in 32-bit milliseconds)
printf 'map right\nwait 1e300\n' > $T/cmd.txt
expect_fail "cmd.txt:2: wait needs SECONDS, 0..1e+06" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
printf '@1e300 end\n' > $T/cmd.txt
expect_fail "cmd.txt:1: '@1e300': the time must be @SECONDS, 0..1e+06" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
printf '@1000000.001 end\n' > $T/cmd.txt
expect_fail "cmd.txt:1: '@1000000.001': the time must be @SECONDS" "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
# an unknown word: the hint names both kinds of command
printf 'fly\n' > $T/cmd.txt
expect_fail "cmd.txt:1: unknown command 'fly' (AI: map, explore, goto, at, stop, set; robot: go, forward, turn, halt, reset, sonar, beep, wait, idle, end)" \
    "$OUTS" $M/loop.map --commands $T/cmd.txt $REC
# a binary file as a map: its bytes are shown as \xNN, never raw
printf 'BKB|\001\377\376\033[2J junk\n' > $T/binary.map
expect_fail 'binary.map:1: unknown statement' "$OUTS" $T/binary.map $REC
grep -qF 'BKB|\x01\xff\xfe\x1b[2J' $T/bad.err || fail "binary bytes not shown as \\xNN: $(od -c $T/bad.err | head -3)"
if LC_ALL=C grep -q '[^ -~]' $T/bad.err; then fail "raw bytes in the error: $(od -c $T/bad.err | head -3)"; fi

# ---- the default robot, from any directory ------------------------------------
# corridor.map has no robot.map beside it here: botsim finds the source
# tree's from where its executable lies, whatever the current directory.
mkdir -p $T/elsewhere
cp $M/test/corridor.map $T/elsewhere/
(cd $T/elsewhere && botsim corridor.map --until 2 --report r.json --quiet) 2> $T/elsewhere.err ||
    fail "botsim run from another directory: $(cat $T/elsewhere.err)"
[ -s $T/elsewhere/r.json ] || fail "no report from the run in another directory"

# ---- the report's strings are JSON-escaped ----------------------------------------
# a map whose path holds a quote and a backslash
q="$T/q\"uo\\te.map"
cp $M/test/corridor.map "$q"
botsim "$q" --robot $M/robot.map --until 1 --report $T/q.json --quiet || fail "run of $q failed"
grep -qF '"map": "'"$T"'/q\"uo\\te.map",' $T/q.json || fail "map not escaped: $(grep '"map"' $T/q.json)"
if $have_python; then
    python3 - $T/q.json "$q" <<'EOF' || fail "the report of $q is not valid JSON, or names another map"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["map"] == sys.argv[2], (r["map"], sys.argv[2])
EOF
fi
rm -f "$q"

# ---- the 3D cameras --------------------------------------------------------------
# the same run from behind the robot and from over the floor: the frames differ
for cam in follow overview; do
    botsim $M/loop.map --ai none --commands /dev/null --until 0.5 --frames $T/cam-$cam --every 1000 --3d \
        --3d-camera $cam --quiet || fail "--3d-camera $cam failed"
    head -c 8 $T/cam-$cam/frame00000-3d.png | od -An -c | grep -q 'P   N   G' || fail "$cam: no 3D frame"
done
cmp -s $T/cam-follow/frame00000.png $T/cam-overview/frame00000.png || fail "the 2D frames should not depend on the camera"
if cmp -s $T/cam-follow/frame00000-3d.png $T/cam-overview/frame00000-3d.png; then
    fail "--3d-camera overview draws the same frame as follow"
fi
botsim $M/loop.map --ai none --commands /dev/null --until 0.5 --frames $T/cam-default --every 1000 --3d --quiet
cmp -s $T/cam-follow/frame00000-3d.png $T/cam-default/frame00000-3d.png || fail "the default camera is not follow"

# ---- progress: only on a terminal ----------------------------------------------
# An idle robot for 3000 simulated seconds (about a second of wall time);
# the progress line is written at most twice a second, and a newline ends
# it, so on a terminal there is always at least the newline.
printf 'wait 3000\n' > $T/idle.txt
# a run that made no node prints no node error and no loop gap (there are none)
botsim $M/loop.map --ai none --commands /dev/null --until 1 > $T/none.out 2>&1 || fail "botsim --ai none failed"
grep -q ' 0 nodes .*0 loops closed$' $T/none.out || fail "no node count line: $(cat $T/none.out)"
! grep -q 'node error\|last gap' $T/none.out || fail "a node error or loop gap without nodes: $(cat $T/none.out)"
botsim $M/loop.map --ai none --commands $T/idle.txt --until 3000 --quiet --report $T/p.json 2> $T/p.err
[ ! -s $T/p.err ] || fail "progress written to a file: $(od -c $T/p.err | head -2)"
if command -v script >/dev/null 2>&1 && script -qc true /dev/null >/dev/null 2>&1; then
    script -qc "botsim $M/loop.map --ai none --commands $T/idle.txt --until 3000 --quiet --report $T/p2.json" /dev/null \
        > $T/tty.txt 2>&1 || fail "botsim under script failed: $(cat $T/tty.txt)"
    [ -s $T/tty.txt ] || fail "no progress on a terminal"
    wall=$(sed -n 's/^  "wall_seconds": \([0-9.]*\),$/\1/p' $T/p2.json)
    if awk -v w="$wall" 'BEGIN { exit !(w >= 0.6) }'; then
        grep -q 'botsim: *[0-9.]* s simulated, *[0-9]*x real time, 0 nodes' $T/tty.txt ||
            fail "no progress line in a ${wall} s run on a terminal: $(od -c $T/tty.txt | head -3)"
    else
        echo "note: the run took only ${wall} s, too short for a progress line; checked its final newline only"
    fi
    # paced by --realtime (3003 s at 2000x: 1.5 s), the progress line is still shown
    script -qc "botsim $M/loop.map --ai none --commands $T/idle.txt --until 3000 --realtime 2000 --quiet" /dev/null \
        > $T/tty2.txt 2>&1 || fail "botsim --realtime under script failed: $(cat $T/tty2.txt)"
    grep -q 'botsim: *[0-9.]* s simulated, *[0-9]*x real time, 0 nodes' $T/tty2.txt ||
        fail "no progress line under --realtime on a terminal: $(od -c $T/tty2.txt | head -3)"
else
    echo "note: no working script(1): the terminal half of the progress check is skipped"
fi
echo "botsim: all checks passed"
