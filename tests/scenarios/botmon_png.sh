#!/bin/sh
# botmon_png.sh - botmon --graph-png draws the graph it rebuilds with the
# simulator's renderer (src/sim/draw/draw.h): alone, or over a map at the map's
# robot placement or at --start; PNG, SVG and PDF by the extension; and the
# usual refusals - one line, a non-zero exit, no file left behind.
set -u
T=$NAVBOT_TMP
V=$NAVBOT_ROOT/tests/vectors/radio
fail() { echo "FAIL: $*"; exit 1; }
png() { [ "$(od -An -c -N4 "$1" | tr -d ' ')" = '211PNG' ] || fail "$1 is not a PNG"; }

# the committed log's graph alone, in each format
botmon -q --graph-png "$T/g.png" "$V/mapping.rlog" || fail "png exit $?"
png "$T/g.png"
botmon -q --graph-png "$T/g.svg" "$V/mapping.rlog" || fail "svg exit $?"
grep -q '<svg' "$T/g.svg" || fail "not an SVG"
botmon -q --graph-png "$T/g.pdf" "$V/mapping.rlog" || fail "pdf exit $?"
[ "$(head -c 4 "$T/g.pdf")" = '%PDF' ] || fail "not a PDF"

# a mapping run's log over its map, as botsim draws its own graph
botsim maps/loop.map --quiet --radio-log "$T/loop.rlog" --graph-png "$T/botsim.png" || fail "botsim exit $?"
botmon -q --graph "$T/loop.graph" --graph-png "$T/loop.png" --map maps/loop.map "$T/loop.rlog" || fail "--map exit $?"
png "$T/loop.png"
[ -s "$T/loop.graph" ] || fail "--graph not written alongside"
# the same picture size as botsim's: the same view of the same map
size() { od -An -tu1 -j16 -N8 "$1" | tr -s ' '; }
[ "$(size "$T/loop.png")" = "$(size "$T/botsim.png")" ] || fail "botmon's view is not botsim's: $(size "$T/loop.png") / $(size "$T/botsim.png")"
botmon -q --graph-png "$T/start.png" --map maps/loop.map --start 650,1183,0 "$T/loop.rlog" || fail "--start exit $?"
png "$T/start.png"

# refusals
one_line() { [ "$(wc -l <"$T/err.txt")" -eq 1 ] || fail "$1: expected one error line, got: $(cat "$T/err.txt")"; }
botmon -q --map maps/loop.map "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "--map without --graph-png accepted"
one_line "--map alone"
botmon -q --graph-png "$T/x.png" --start 1,2,3 "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "--start without --map accepted"
botmon -q --graph-png "$T/x.png" --map maps/loop.map --start 1,2 "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "bad --start accepted"
one_line "bad --start"
botmon -q --graph-png "$T/x.png" --map "$T/missing.map" "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "missing map: not exit 2"
one_line "missing map"
grep -q 'missing.map' "$T/err.txt" || fail "missing map not named: $(cat "$T/err.txt")"
botmon -q --graph-png "$T/x.bmp" "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "unknown picture format: not exit 2"
one_line "unknown format"
botmon -q --graph-png /nonexistent/dir/x.png "$T/loop.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "unwritable path: not exit 2"
one_line "unwritable path"
ls "$T" | grep -q '^x\.' && fail "a refused picture left a file: $(ls "$T")"
echo "botmon --graph-png scenario passed"
