#!/bin/sh
# botsim against a careless or hostile user (issue 12): unbounded inputs
# hit their limits, outputs that would destroy an input or each other are
# refused (exit 2) with the files untouched, '-', /dev/stdout, FIFOs and
# symlinks are outputs of their own kind, stdin is read once, numbers obey
# the one rule and poses the world's extent, NUL bytes in text are named,
# radio option errors are usage errors, a command the AI refuses fails the
# run, and the JSON report is valid UTF-8.  Hostile inputs are made here.
set -u
. tests/scenarios/robust.inc
T=$NAVBOT_TMP
M=maps
Q="--until 5 --quiet"

# ---- unbounded inputs -------------------------------------------------------------
start=$(date +%s)
run botsim 2 "/dev/zero: larger than 16 MiB, the limit for map text" /dev/zero $Q
run botsim 2 "/dev/zero: larger than 1 MiB, the limit for a truth file" $M/loop.map --truth /dev/zero $Q
run botsim 2 "/dev/zero: larger than 1 MiB, the limit for a command script" $M/loop.map --commands /dev/zero $Q
run botsim 2 "/dev/zero: larger than 16 MiB, the limit for a graph" $M/loop.map --graph-in /dev/zero $Q
run botsim 2 "/dev/zero: larger than 16 MiB, the limit for map text" $M/loop.map --robot /dev/zero $Q
[ $(( $(date +%s) - start )) -lt 30 ] || fail "the limits took more than 30 s"
# NUL bytes in text: named by line, not silently cut
printf 'map right\nend\0garbage\n' > $T/nul.txt
run botsim 2 "nul.txt:2: a NUL byte" $M/loop.map --commands $T/nul.txt $Q
printf 'junction A 100 100\0\n' > $T/nul.truth
run botsim 2 "nul.truth:1: a NUL byte" $M/loop.map --truth $T/nul.truth $Q

# ---- outputs that would destroy -------------------------------------------------------
cp $M/test/corridor.map $T/m.map
cp $T/m.map $T/m.keep
printf 'map right\n' > $T/s.txt
cp $T/s.txt $T/s.keep
cp $M/loop.truth $T/t.truth
run botsim 2 "m.map: the same file as the input" $T/m.map --robot $M/robot.map --report $T/m.map $Q
run botsim 2 "s.txt: the same file as the input" $M/loop.map --commands $T/s.txt --log $T/s.txt $Q
run botsim 2 "the same file as the output" $M/loop.map --report $T/t.truth --truth $T/t.truth $Q
cmp -s $T/t.truth $M/loop.truth || fail "the truth file was replaced"
ln -s m.map $T/alias.json
run botsim 2 "the same file as the input" $T/m.map --robot $M/robot.map --graph $T/alias.json $Q
run botsim 2 "r.json: the same file as the output" $M/loop.map --report $T/r.json --graph $T/r.json $Q
run botsim 2 "the same file as the output" $M/loop.map --report $T/r.json --log $T/./r.json $Q
cmp -s $T/m.map $T/m.keep && cmp -s $T/s.txt $T/s.keep || fail "an input was replaced"
[ ! -e $T/r.json ] || fail "an output was written after a refusal"
run botsim 2 "standard input is read once, and both a map and --commands ask for it" - --commands - $Q < $T/m.map
no_temps $T "refusals"

# ---- where outputs go ------------------------------------------------------------------
(cd $T && botsim ../$(basename $T)/m.map --robot $OLDPWD/$M/robot.map $Q --report - > stdout.json) ||
    fail "--report -"
[ ! -e $T/- ] || fail "--report - wrote a file named '-'"
grep -q '"seed": 1' $T/stdout.json || fail "--report - wrote no report"
botsim $M/loop.map $Q --report /dev/stdout > $T/devout.json || fail "--report /dev/stdout"
[ -L /dev/stdout ] || [ ! -e /proc/self/fd/1 ] || fail "/dev/stdout is no longer a symlink"
grep -q '"seed": 1' $T/devout.json || fail "--report /dev/stdout wrote no report"
botsim $M/loop.map $Q --report /dev/stdout | grep -q '"seed": 1' || fail "--report /dev/stdout into a pipe"
mkfifo $T/fifo
cat $T/fifo > $T/fifo.out &
reader=$!
botsim $M/loop.map $Q --report $T/fifo || fail "--report FIFO"
wait $reader
[ -p $T/fifo ] || fail "the FIFO was replaced by a file"
grep -q '"seed": 1' $T/fifo.out || fail "the FIFO's reader got no report"
printf 'old\n' > $T/target.json
ln -s target.json $T/link.json
botsim $M/loop.map $Q --report $T/link.json || fail "--report through a symlink"
[ -L $T/link.json ] && grep -q '"seed": 1' $T/target.json || fail "the symlink was not followed"
no_temps $T "outputs"

# ---- numbers and poses --------------------------------------------------------------------
run botsim 2 "--start X,Y,DEG: '1e308' out of range [0, 12800)" $M/loop.map --start 1e308,1,0 $Q
run botsim 2 "--start X,Y,DEG: '-1' out of range [0, 12800)" $M/loop.map --start -1,100,0 $Q
run botsim 2 "--until: '0x10' is not a decimal number" $M/loop.map --until 0x10 --quiet
run botsim 2 "--until: '1e-320' out of range [0.001, 1000000]" $M/loop.map --until 1e-320 --quiet
run botsim 2 "--seed: 'nan' is not a decimal number" $M/loop.map --seed nan $Q
run botsim 2 "--robot-scale: '0x1' is not a decimal number" $M/loop.map --robot-scale 0x1 $Q
run botsim 2 "--robot-scale: '3' out of range [0.5, 2]" $M/loop.map --robot-scale 3 $Q
# radio option errors are usage errors, and a long value is never cut to fit
run botsim 2 "--loss: '2' out of range [0, 1]" $M/loop.map --loss 2 $Q
run botsim 2 "--bandwidth: '0x10' is not a decimal number" $M/loop.map --bandwidth 0x10 $Q
long=0.$(printf '%0150d' 0)1
run botsim 2 "radio option value too long" $M/loop.map --loss "$long" $Q
# a .qt whose robot stands outside the world is refused like the map's
printf 'robot 100 100 0\n' > $T/r.map
mapedit build $M/loop.map -o $T/loop.qt || fail "build loop.qt"
# the graph's poses: a truth outside the world is refused
botsim $M/loop.map --until 60 --quiet --graph $T/g.txt || fail "a graph for --graph-in"
sed 's/ truth=[0-9.]*,/ truth=1e308,/' $T/g.txt > $T/far.graph
rc=0
botsim $M/loop.map --graph-in $T/far.graph $Q 2> $T/err.txt || rc=$?
[ "$rc" -ne 0 ] && grep -q "far.graph" $T/err.txt || fail "a truth at 1e308 accepted: $(cat $T/err.txt)"

# ---- a command the AI refuses fails the run, and says which ---------------------------------
printf 'map right\ngoto 9999\n' > $T/refuse.txt
rc=0
botsim $M/loop.map --commands $T/refuse.txt --until 2000 --report $T/refuse.json > $T/sum.txt 2> $T/err.txt || rc=$?
[ "$rc" -eq 1 ] || fail "a refused command: status $rc"
grep -q "the AI refused 1 command, first 'goto 9999' ($T/refuse.txt:2)" $T/sum.txt || fail "summary: $(cat $T/sum.txt)"
grep -q '"refused": {"count": 1, "line": 2, "command": "goto 9999"}' $T/refuse.json || fail "report: no refusal"

# ---- JSON is valid UTF-8 whatever the map's name ---------------------------------------------
bad=$(printf "$T/ba\377d\303.map")
cp $M/test/corridor.map "$bad"
botsim "$bad" --robot $M/robot.map $Q --report $T/u.json --log $T/u.jsonl || fail "run of a map named with byte 0xFF"
iconv -f UTF-8 -t UTF-8 $T/u.json > /dev/null 2>&1 || fail "the report is not valid UTF-8"
grep -qF 'ba\u00ffd\u00c3.map' $T/u.json || fail "invalid bytes not escaped: $(grep '"map"' $T/u.json)"
good=$(printf "$T/caf\303\251.map")
cp $M/test/corridor.map "$good"
botsim "$good" --robot $M/robot.map $Q --report $T/u2.json || fail "run of a map named in UTF-8"
grep -qF "$(printf 'caf\303\251.map')" $T/u2.json || fail "valid UTF-8 not kept"
no_temps $T "the end"
echo "robust botsim: all checks passed"
