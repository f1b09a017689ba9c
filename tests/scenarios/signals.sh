#!/bin/sh
# SIGINT and SIGTERM at pseudo-random moments of botsim, mapedit and botmon
# runs, 20 times each (issue 12).  After every run: no temporary is left;
# every output is either the previous file byte for byte or complete and
# valid (botsim's frames too: each one whole or absent), and the run's outputs are all old or all new; a run that did not
# finish exits non-zero; botsim's SIGINT run writes complete outputs whose
# report says it was interrupted and when, botmon's writes the graph of
# what it received; SIGTERM (and any signal to mapedit) leaves the old
# files.  A run that finished before its signal must be complete and exit
# 0; enough runs must really be cut short for the test to mean anything.
# The three tools' trials run side by side to keep the scenario short.
set -u
T=$NAVBOT_TMP
M=maps
N=${SIGNAL_TRIALS:-20}
fail() { echo "FAIL: $*" >&2; exit 1; }
# a pause in seconds for trial K, spread over [LO, HI)
pause() { awk -v k="$1" -v lo="$2" -v hi="$3" 'BEGIN { srand(k * 7919 + 17); printf "%.3f", lo + rand() * (hi - lo) }'; }
no_temps() { if ls -A "$1" | grep -q '^\.\|tmp'; then echo "temporary left in $1: $(ls -A "$1")"; return 1; fi; }
prev() { for f in "$@"; do printf 'previous %s\n' "$f" > "$f"; done; }
is_prev() { [ "$(cat "$1")" = "previous $1" ]; }
# signalled K SIG LO HI CMD...: CMD in the background (output to out.txt,
# err.txt), SIG after trial K's pause in [LO, HI); its status in rc
signalled() {
    k=$1 sig=$2 lo=$3 hi=$4
    shift 4
    "$@" > out.txt 2> err.txt &
    pid=$!
    sleep $(pause $k $lo $hi)
    kill -$sig $pid 2>/dev/null
    wait $pid
    rc=$?
}
png_ok() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; }
graph_ok() { # the header's count of nodes is the number of node lines
    n=$(sed -n '1s/.*nodes=\([0-9]*\).*/\1/p' "$1")
    [ -n "$n" ] && [ "$(grep -c '^node ' "$1")" -eq "$n" ]
}

# trial TOOL SIG K: one run, its verdict on stdout ("finished", "cut" or "FAIL: ...")
botsim_trial() {
    sig=$1 k=$2 d=$T/botsim.$sig.$k
    mkdir -p $d && cd $d || return
    prev r.json g.txt l.jsonl x.rlog
    signalled $k $sig 0.05 0.9 botsim $OLDPWD/$M/loop.map --until 40 --realtime 60 --quiet --report r.json \
        --graph g.txt --log l.jsonl --radio-log x.rlog --frames fr --every 4000
    no_temps . || return
    if [ -d fr ]; then
        no_temps fr || return
        for f in fr/*.png; do [ ! -e "$f" ] || png_ok "$f" || { echo "FAIL: botsim $sig $k: a partial frame $f"; return; }; done
    fi
    olds=0
    for f in r.json g.txt l.jsonl x.rlog; do is_prev $f && olds=$((olds + 1)); done
    if [ $olds -eq 4 ] && [ $rc -ne 0 ] && [ $sig = TERM ]; then echo cut; return; fi
    [ $olds -eq 0 ] || { echo "FAIL: botsim $sig $k: $olds of 4 outputs old, rc $rc: $(cat err.txt)"; return; }
    graph_ok g.txt && tail -1 r.json | grep -q '^}$' && botmon -q x.rlog 2>/dev/null &&
        ! grep -qv '}$' l.jsonl || { echo "FAIL: botsim $sig $k: an output is not complete, rc $rc"; return; }
    if [ $rc -eq 0 ]; then
        grep -q '"interrupted"' r.json && { echo "FAIL: botsim $sig $k: exit 0 for an interrupted run"; return; }
        echo finished
    elif [ $sig = INT ]; then
        [ $rc -eq 1 ] && grep -q '"interrupted": {"signal": "SIGINT", "sim_seconds": [0-9.]*}' r.json &&
            grep -q 'interrupted by SIGINT at' err.txt || { echo "FAIL: botsim INT $k: rc $rc, no interrupted marker"; return; }
        echo cut
    else
        echo cut # the signal came while the complete outputs were being renamed: all new, exit 1
    fi
}

mapedit_trial() {
    sig=$1 k=$2 d=$T/mapedit.$sig.$k
    mkdir -p $d && cd $d || return
    prev v.png
    signalled $k $sig 0.01 $MAPEDIT_HI mapedit render $T/tiled.map -o v.png --scale 40 --grid
    no_temps . || return
    if [ $rc -eq 0 ]; then
        cmp -s v.png $T/ref.png || { echo "FAIL: mapedit $sig $k: exit 0 but not the whole picture"; return; }
        echo finished
    else
        is_prev v.png || cmp -s v.png $T/ref.png || { echo "FAIL: mapedit $sig $k: a half-written picture, rc $rc"; return; }
        grep -q "interrupted by SIG$sig: abandoned" err.txt || { echo "FAIL: mapedit $sig $k: $(cat err.txt)"; return; }
        echo cut
    fi
}

botmon_trial() {
    sig=$1 k=$2 d=$T/botmon.$sig.$k
    mkdir -p $d && cd $d || return
    prev g.txt g.png
    signalled $k $sig 0.05 0.9 botmon $T/l.rlog --replay 60 -q --graph g.txt --graph-png g.png
    no_temps . || return
    if is_prev g.txt && is_prev g.png && [ $rc -ne 0 ] && [ $sig = TERM ]; then echo cut; return; fi
    graph_ok g.txt && png_ok g.png || { echo "FAIL: botmon $sig $k: outputs neither old nor complete, rc $rc"; return; }
    if [ $rc -eq 0 ]; then
        cmp -s g.txt $T/ref.graph || { echo "FAIL: botmon $sig $k: exit 0 but not the whole graph"; return; }
        echo finished
    elif [ $sig = INT ]; then
        [ $rc -eq 1 ] && grep -q 'interrupted by SIGINT' err.txt || { echo "FAIL: botmon INT $k: rc $rc: $(cat err.txt)"; return; }
        echo cut
    else
        echo cut
    fi
}

# references: the whole outputs
botsim $M/loop.map --until 40 --quiet --radio-log $T/l.rlog || fail "the radio log"
botmon $T/l.rlog -q --graph $T/ref.graph || fail "the reference graph"
# mapedit's picture: vansco.map tiled 5 x 7 (33,320 segments) at 40 px/m,
# a picture of some 5,000 x 4,800 pixels, and the signals spread over
# four fifths of the time the reference took (PNG is written fast: a
# fixed window would miss it)
{ echo "include $PWD/$M/vansco.map"
  for i in 0 1 2 3 4; do for j in 0 1 2 3 4 5 6; do
    [ $i$j = 00 ] || echo "use floor as t$i$j at $((400 + 2450 * i)) $((400 + 1700 * j))"
  done; done; } > $T/tiled.map
t0=$(date +%s%N)
mapedit render $T/tiled.map -o $T/ref.png --scale 40 --grid || fail "the reference picture"
MAPEDIT_HI=$(awk -v a="$t0" -v b="$(date +%s%N)" 'BEGIN { h = (b - a) / 1e9 * 0.8; printf "%.3f", (h > 0.03 ? h : 0.03) }')
echo "signals: mapedit's reference took $(awk -v h="$MAPEDIT_HI" 'BEGIN { printf "%.2f", h / 0.8 }') s; its signals within $MAPEDIT_HI s"

for tool in botsim mapedit botmon; do
    (
        for sig in INT TERM; do
            k=1
            while [ $k -le $N ]; do
                echo "$sig $($tool'_trial' $sig $k)"
                k=$((k + 1))
            done
        done
    ) > $T/$tool.verdicts 2>&1 &
done
wait
for tool in botsim mapedit botmon; do
    if grep -q FAIL $T/$tool.verdicts; then fail "$(grep FAIL $T/$tool.verdicts | head -3)"; fi
    for sig in INT TERM; do
        cut=$(grep -c "^$sig cut$" $T/$tool.verdicts)
        done_=$(grep -c "^$sig finished$" $T/$tool.verdicts)
        [ $((cut + done_)) -eq $N ] || fail "$tool $sig: $(grep "^$sig" $T/$tool.verdicts | grep -v 'cut$\|finished$' | head -3)"
        [ $cut -ge $((N / 4)) ] || fail "$tool $sig: only $cut of $N runs were cut short"
        echo "signals: $tool SIG$sig: $cut of $N runs cut short, $done_ finished first"
    done
done
echo "signals: all checks passed"
