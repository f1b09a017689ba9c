#!/bin/sh
# mapedit end to end on the project's maps: build, info, query, ray,
# flatten round trip, piped edits, render, and bad input (one-line errors,
# non-zero exit, no output file left behind).
set -eu
T=$NAVBOT_TMP
M=maps
fail() { echo "FAIL: $*" >&2; exit 1; }

mapedit build $M/vansco.map -o $T/vansco.qt
[ -s $T/vansco.qt ] || fail "no .qt written"
mapedit info $T/vansco.qt > $T/info.txt
grep -q '^segments: 952$' $T/info.txt || fail "info segment count: $(sed -n 2p $T/info.txt)"
grep -q 'surface cabinet *128' $T/info.txt || fail "info cabinets"
grep -q '^tree: extent 12800 cm, depth 7, leaf 100 cm' $T/info.txt || fail "info tree line"

# query: the segments touching a rectangle, against a brute-force awk
# filter over the flattened map (segments inside the rectangle only, so a
# bounding-box test is exact)
mapedit flatten $M/vansco.map > $T/flat.map
mapedit query $T/vansco.qt 500 500 1200 1000 | sort > $T/q.txt
awk '$1 == "line" { x1=$2; y1=$3; x2=$4; y2=$5; sub("surface=", "", $6);
       if (x1 >= 500 && x2 >= 500 && x1 <= 1200 && x2 <= 1200 && y1 >= 500 && y2 >= 500 && y1 <= 1000 && y2 <= 1000)
         print x1, y1, x2, y2, $6 }' $T/flat.map | sort > $T/inside.txt
[ -s $T/inside.txt ] || fail "awk found nothing"
# every segment wholly inside is reported
missing=$(comm -13 $T/q.txt $T/inside.txt | wc -l)
[ "$missing" -eq 0 ] || fail "query misses $missing segments"
# and the .map and .qt forms answer alike
mapedit query $M/vansco.map 500 500 1200 1000 | sort | cmp -s - $T/q.txt || fail "query differs between .map and .qt"

# ray: from the start pose east along the hallway to the east outer wall
r=$(mapedit ray $T/vansco.qt 650 1183 0)
[ "$r" = "2150 drywall" ] || fail "ray east: '$r'"
r=$(mapedit ray $T/vansco.qt 650 1183 -90 30)
[ "$r" = "none" ] || fail "short ray: '$r'"
r=$(mapedit ray $M/vansco.map 1532 1183 -90)
[ "$r" = "48 partition" ] || fail "ray south onto block A: '$r'"

# flatten round trip: building the flattened map gives the same segments
mapedit flatten $T/vansco.qt | sed 1d > $T/flat2.map
sed 1d $T/flat.map | cmp -s - $T/flat2.map || fail "flatten of .map and .qt differ"
mapedit build $T/flat.map -o $T/flat.qt
mapedit flatten $T/flat.qt | sed 1d | cmp -s - $T/flat2.map || fail "flatten round trip differs"

# edits: a base map, then a file of edits (as a second input, or piped on
# stdin as '-'); the base's include still resolves beside the base
printf 'move A 0 -30\ndelete D\n' > $T/edits.map
mapedit build $M/vansco.map $T/edits.map -o $T/edited.qt
mapedit info $T/edited.qt | grep -q '^segments: 716$' || fail "edited map: $(mapedit info $T/edited.qt | sed -n 2p)"
r=$(mapedit ray $T/edited.qt 1532 1183 -90)
[ "$r" = "78 partition" ] || fail "block A not moved: '$r'"
printf 'move A 0 -30\ndelete D\n' | mapedit build $M/vansco.map - -o $T/edited2.qt
cmp -s $T/edited.qt $T/edited2.qt || fail "edits from stdin differ from edits from a file"
mapedit flatten $M/vansco.map $T/edits.map | sed 1d > $T/edflat.map
mapedit build $T/edflat.map -o $T/edflat.qt
mapedit query $T/edflat.qt 0 0 12799 12799 | sort > $T/q1.txt
mapedit query $T/edited.qt 0 0 12799 12799 | sort | cmp -s - $T/q1.txt || fail "flattened edits differ"
# and the whole text piped in, from the maps directory so the include resolves
A=$(cd $T && pwd)
(cd $M && cat vansco.map $A/edits.map | mapedit build - -o $A/edited3.qt)
cmp -s $T/edited.qt $T/edited3.qt || fail "piped base and edits differ"
printf 'move nothing 1 1\n' > $T/badedit.map
if mapedit build $M/vansco.map $T/badedit.map -o $T/be.qt 2> $T/err.txt; then fail "bad edit accepted"; fi
grep -q "badedit.map:1: move: no group or template called 'nothing'" $T/err.txt || fail "edit error: $(cat $T/err.txt)"
[ ! -e $T/be.qt ] || fail "output written for a bad edit"

# render: PNG, SVG and PDF
mapedit render $M/vansco.map -o $T/v.png --grid --robot $M/robot.map
mapedit render $T/vansco.qt -o $T/v.svg --view 400,400,1600,1200 --scale 100
mapedit render $M/loop.map -o $T/v.pdf
head -c 8 $T/v.png | od -An -c | grep -q 'P   N   G' || fail "not a PNG"
grep -q '<svg' $T/v.svg || fail "not an SVG"
head -c 4 $T/v.pdf | grep -q '%PDF' || fail "not a PDF"

# bad input: one line on stderr naming the place, non-zero, nothing written
printf 'line 0 0 10 10\nrect 5 5 0 3\n' > $T/bad.map
if mapedit build $T/bad.map -o $T/bad.qt 2> $T/err.txt; then fail "bad map accepted"; fi
[ "$(wc -l < $T/err.txt)" -eq 1 ] || fail "error is not one line"
grep -q "bad.map:2: rect: width and height must not be zero" $T/err.txt || fail "error text: $(cat $T/err.txt)"
[ ! -e $T/bad.qt ] || fail "output written for a bad map"
ls -A $T | grep -q "tmp\|^\." && fail "temporary file left behind"
head -c 300 $T/vansco.qt > $T/trunc.qt
if mapedit info $T/trunc.qt 2> $T/err.txt; then fail "truncated .qt accepted"; fi
grep -q "trunc.qt: length 300 does not match" $T/err.txt || fail "truncated error: $(cat $T/err.txt)"
if mapedit ray $T/vansco.qt 1 2 x 2> $T/err.txt; then fail "bad number accepted"; fi
# usage errors: one line naming the argument at fault, status 2
usage_fail() {
    want=$1
    shift
    rc=0
    mapedit "$@" > $T/out.txt 2> $T/err.txt || rc=$?
    [ "$rc" -eq 2 ] || fail "mapedit $*: status $rc, not 2"
    [ "$(wc -l < $T/err.txt)" -eq 1 ] || fail "mapedit $*: error is not one line: $(cat $T/err.txt)"
    grep -qF -- "$want" $T/err.txt || fail "mapedit $*: error '$(cat $T/err.txt)' does not say '$want'"
    [ ! -s $T/out.txt ] || fail "mapedit $*: wrote to stdout"
}
usage_fail "unknown command: frobnicate" frobnicate
usage_fail "missing value for: --depth" build $M/loop.map -o $T/u.qt --depth
usage_fail "missing command"
usage_fail "build: unexpected argument: --fast" build $M/loop.map -o $T/u.qt --fast
usage_fail "--depth: '7.5' is not a whole number" build $M/loop.map -o $T/u.qt --depth 7.5
usage_fail "--view: '100x' is not a decimal number" render $M/loop.map -o $T/u.png --view 0,0,100,100x
usage_fail "DEG: 'x' is not a decimal number" ray $M/loop.map 1 2 x
[ ! -e $T/u.qt ] && [ ! -e $T/u.png ] || fail "output written after a usage error"
if mapedit render $M/loop.map -o $T/x.gif 2> $T/err.txt; then fail "unknown picture type accepted"; fi
[ ! -e $T/x.gif ] || fail "gif written"
if mapedit build /nonexistent.map -o $T/n.qt 2> $T/err.txt; then fail "missing file accepted"; fi
grep -q "/nonexistent.map: cannot open" $T/err.txt || fail "missing file error: $(cat $T/err.txt)"
# an emptied or cut .qt is refused as one, not read as an empty text map
: > $T/empty.qt
if mapedit info $T/empty.qt 2> $T/err.txt; then fail "empty .qt accepted"; fi
grep -q "empty.qt: too short to be a .qt file" $T/err.txt || fail "empty .qt error: $(cat $T/err.txt)"
head -c 3 $T/vansco.qt > $T/cut3
if mapedit info $T/cut3 2> $T/err.txt; then fail "3-byte .qt accepted"; fi
grep -q "too short to be a .qt file" $T/err.txt || fail "3-byte .qt error: $(cat $T/err.txt)"
# decimal numbers only
printf 'line 0x10 0 1 1\n' > $T/hex.map
if mapedit build $T/hex.map -o $T/hex.qt 2> $T/err.txt; then fail "hex number accepted"; fi
grep -q "hex.map:1: line: X1 '0x10' is not a number" $T/err.txt || fail "hex error: $(cat $T/err.txt)"
# a full disk is an error, not a success
if [ -w /dev/full ]; then
    if mapedit info $T/vansco.qt > /dev/full 2> $T/err.txt; then fail "write to a full disk passed"; fi
    grep -q "cannot write to standard output" $T/err.txt || fail "full disk error: $(cat $T/err.txt)"
fi
echo "mapedit: all checks passed"
