#!/bin/sh
# tests/sweep.sh in miniature: two seeds of the loop at the default level
# and one at a fault level, run in parallel, summarized and plotted; the
# emitted command lines; and a summary where a trial's report is missing.
set -eu
T=$NAVBOT_TMP
fail() { echo "FAIL: $*" >&2; exit 1; }

sh tests/sweep.sh --bin "$NAVBOT_BIN" --types loop --seeds 2 --fault default=- --fault sonar-loss=0.9 \
    --out $T/sw --jobs 2 --quiet > $T/out.txt
cat $T/out.txt
[ "$(wc -l < $T/sw/trials.tsv)" -eq 4 ] || fail "trials.tsv"
grep -Eq '^sweep: 4 trials in [0-9]+\.[0-9] s wall, [0-9]+\.[0-9] s CPU \(2 at a time\)$' $T/out.txt || fail "no time line: $(tail -n 1 $T/out.txt)"
[ "$(ls $T/sw/reports | wc -l)" -eq 4 ] || fail "reports: $(ls $T/sw/reports)"
grep -q '^loop	default	-	2	' $T/sw/summary.tsv || fail "summary default row"
grep -q '^loop	sonar-loss	0.9	2	' $T/sw/summary.tsv || fail "summary fault row"
awk -F'\t' 'NR > 1 && $11 != "n/a" { exit 1 }' $T/sw/summary.tsv || fail "nav column"
[ "$(awk -F'\t' '$5 == "error"' $T/sw/results.tsv | wc -l)" -eq 0 ] || fail "errors"
grep -q '^loop	sonar-loss	' $T/sw/fifty.tsv || fail "fifty.tsv"
[ -s $T/sw/sweep.png ] || fail "no plot"
head -c 8 $T/sw/sweep.png | od -c | grep -q 'P   N   G' || fail "not a PNG"

# --emit: one botsim command line per trial, runnable as it is
sh tests/sweep.sh --bin "$NAVBOT_BIN" --types loop --seeds 3-4 --fault slip=2 --out $T/em --emit > $T/cmds.txt
[ "$(wc -l < $T/cmds.txt)" -eq 2 ] || fail "emit: $(cat $T/cmds.txt)"
grep -q -- '--seed 3 --until 1500 --quiet --slip 2 --report .*/em/reports/loop+slip+2+3.json$' $T/cmds.txt || fail "emit line"
sed -n 1p $T/cmds.txt | sh
sh tests/sweep.sh --bin "$NAVBOT_BIN" --summarize --out $T/em > $T/sum.txt
grep -q '1 trial(s) without a report' $T/sum.txt || fail "missing report not counted: $(cat $T/sum.txt)"
awk -F'\t' '$4 == 3 && $5 != "error" { ok = 1 } $4 == 4 && $5 == "error" { bad = 1 } END { exit !(ok && bad) }' \
    $T/em/results.tsv || fail "results of the emitted run"

# bad input is refused
if sh tests/sweep.sh --types nowhere --out $T/x 2>/dev/null; then fail "unknown type accepted"; fi
if sh tests/sweep.sh --fault warp=1 --out $T/x 2>/dev/null; then fail "unknown fault accepted"; fi
# a navigation type: one mapping run, then three navigations on its graph
NAV_PAIRS=3 sh tests/sweep.sh --types loopnav --seeds 1 --jobs 2 --quiet --out $T/nav >$T/nav.txt 2>&1 ||
    fail "loopnav sweep: $(tail -n 3 $T/nav.txt)"
grep -q '^loopnav  *default  *-  *1  *100% .* 100%  *0  *100%  *[0-9.]*  *[0-9]*$' $T/nav.txt || fail "loopnav row: $(grep loopnav $T/nav.txt)"
grep -q '"navigations": 3,' $T/nav/reports/loopnav+default+-+1.json || fail "loopnav: not 3 navigations"
echo ok
