#!/bin/sh
# botmon against a careless or hostile user (issue 12): a well-formed node
# message with id 0xFFFF (ROBOT_NODE_NONE) is refused by the codec, not a
# heap overflow; outputs that would destroy the input or each other are
# refused (exit 2) with the files untouched; the log is read from stdin
# like a file; numbers obey the one rule and the start pose the world;
# JSON lines stay valid UTF-8 whatever the robot's text holds.
set -u
. tests/scenarios/robust.inc
T=$NAVBOT_TMP
M=maps

# ---- the 0xFFFF node: refused as bad contents, replayed and from stdin ------------
# (the log is made here, every CRC right: rlog_nodes.pl; the corpus keeps one too)
N=$T/none.rlog
perl tests/scenarios/rlog_nodes.pl $N 65535,10,20 || fail "rlog_nodes.pl"
botmon -q tests/corpus/rlog/regress-node-none || fail "the corpus's 0xFFFF node log"
botmon -q --stats --graph $T/none.graph $N > $T/stats.txt 2> $T/err.txt ||
    fail "the 0xFFFF node log: status $?: $(cat $T/err.txt)"
grep -q "(1 with a good CRC but bad contents)" $T/stats.txt || fail "the 0xFFFF node not counted bad: $(cat $T/stats.txt)"
grep -q "^navbot-graph 1 nodes=0" $T/none.graph || fail "a node NONE in the graph: $(head -2 $T/none.graph)"
botmon -q --json --stats - < $N > $T/stats.json || fail "the 0xFFFF node log from stdin"
grep -q '"bad_messages":1' $T/stats.json || fail "stdin: $(cat $T/stats.json)"
botmon --replay 1000 -q $N || fail "the 0xFFFF node log, paced"

# ---- a node at the int16 edge: the picture cannot be drawn, so neither output
# is written (they go together), and the old files stay
perl tests/scenarios/rlog_nodes.pl $T/edge.rlog 3,10,20 4,32767,0 || fail "rlog_nodes.pl"
printf 'previous\n' > $T/edge.graph
rc=0
botmon -q --graph $T/edge.graph --graph-png $T/edge.png $T/edge.rlog 2> $T/err.txt || rc=$?
[ "$rc" -eq 1 ] && grep -q "edge.png: picture of .* is too large" $T/err.txt || fail "edge: rc $rc: $(cat $T/err.txt)"
[ "$(cat $T/edge.graph)" = previous ] && [ ! -e $T/edge.png ] || fail "edge: one output written without the other"
botmon -q --graph $T/edge.graph $T/edge.rlog || fail "edge: the graph alone"
grep -q "^node id=4 .* x=32767 " $T/edge.graph || fail "edge: the node at 32767 is not in the graph"

# ---- a log to work on ---------------------------------------------------------------------
botsim $M/loop.map --until 60 --quiet --radio-log $T/l.rlog || fail "a radio log"
cp $T/l.rlog $T/l.keep
run botmon 2 "l.rlog: the same file as the output" --graph $T/l.rlog $T/l.rlog
ln -s l.rlog $T/alias.png
run botmon 2 "the same file as the output" -q --graph-png $T/alias.png $T/l.rlog
run botmon 2 "g.png: the same file as the output" -q --graph $T/g.png --graph-png $T/./g.png $T/l.rlog
cmp -s $T/l.rlog $T/l.keep || fail "the log was replaced"
no_temps $T "refusals"
# outputs of their own kind: '-' is stdout, a FIFO stays one
botmon -q --graph - $T/l.rlog > $T/g-stdout.txt || fail "--graph -"
[ ! -e $T/- ] && grep -q '^navbot-graph' $T/g-stdout.txt || fail "--graph - did not go to stdout"
mkfifo $T/fifo
cat $T/fifo > $T/fifo.out &
reader=$!
botmon -q --graph $T/fifo $T/l.rlog || fail "--graph into a FIFO"
wait $reader
[ -p $T/fifo ] && cmp -s $T/fifo.out $T/g-stdout.txt || fail "the FIFO was replaced or got another graph"

# ---- unbounded inputs -----------------------------------------------------------------------
run botmon 2 "/dev/zero: larger than 16 MiB, the limit for map text" -q --graph-png $T/z.png --map /dev/zero $T/l.rlog
[ ! -e $T/z.png ] || fail "a picture over a map past its limit"

# ---- numbers ------------------------------------------------------------------------------
run botmon 2 "--replay: the factor must be 0.001..1000000: '0x10' is not a decimal number" --replay=0x10 $T/l.rlog
run botmon 2 "--start X,Y,DEG: '1e308' out of range [0, 12800)" -q --graph-png $T/x.png --map $M/loop.map --start 1e308,0,0 $T/l.rlog
run botmon 2 "--timeout: '1.5' is not a whole number" --timeout 1.5 $T/l.rlog
[ ! -e $T/x.png ] || fail "a picture after a usage error"
no_temps $T "the end"
echo "robust botmon: all checks passed"
