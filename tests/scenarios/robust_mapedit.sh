#!/bin/sh
# mapedit against a careless or hostile user (issue 12): inputs without
# end hit their limit, an output that is an input (or the same as another,
# by inode) is refused and the input stays byte for byte, outputs follow
# symlinks, FIFOs are written straight through, '-' is stdout, stdin is
# read once, far-off moves are refused, and nothing leaves a temporary.
# Every hostile input is made here.
set -u
. tests/scenarios/robust.inc
T=$NAVBOT_TMP
M=maps

# ---- unbounded inputs hit their limit, at once ---------------------------------
start=$(date +%s)
run mapedit 2 "/dev/zero: larger than 16 MiB, the limit for map text" build /dev/zero -o $T/z.qt
printf 'include /dev/zero\n' > $T/inc.map
run mapedit 2 "include: /dev/zero: larger than 16 MiB" build $T/inc.map -o $T/z.qt
head -c 20000000 /dev/zero | tr '\0' '\n' > $T/big.map
run mapedit 2 "big.map: larger than 16 MiB" info $T/big.map
# includes share the one limit: two 9 MiB halves are too much together
head -c 9000000 /dev/zero | tr '\0' '\n' > $T/half.map
printf 'include half.map\ninclude half.map\n' > $T/halves.map
run mapedit 2 "include: $T/half.map: larger than 16 MiB" build $T/halves.map -o $T/z.qt
[ $(( $(date +%s) - start )) -lt 30 ] || fail "the limits took more than 30 s"
[ ! -e $T/z.qt ] || fail "output written for an input over the limit"

# ---- outputs that would destroy an input ----------------------------------------
cp $M/test/corridor.map $T/a.map
cp $T/a.map $T/a.keep
run mapedit 2 "a.map: the same file as the input" build $T/a.map -o $T/a.map
run mapedit 2 "the same file as the input" flatten $T/a.map -o $T/a.map
ln -s a.map $T/alias.map
run mapedit 2 "the same file as the input" flatten $T/a.map -o $T/alias.map
ln $T/a.map $T/hard.map
run mapedit 2 "the same file as the input" flatten $T/hard.map -o $T/a.map
cmp -s $T/a.map $T/a.keep || fail "an input was replaced"
run mapedit 2 "standard input is read once" build - - -o $T/s.qt < $T/a.map
no_temps $T "refusals"

# ---- where an output goes ----------------------------------------------------------
# a symlink is followed: its target is replaced, the link stays
printf 'old\n' > $T/target.map
ln -s target.map $T/link.map
mapedit flatten $M/loop.map -o $T/link.map || fail "flatten through a symlink"
[ -L $T/link.map ] || fail "the symlink was replaced by a file"
grep -q '^line' $T/target.map || fail "the symlink's target was not written"
# '-' is standard output, not a file named '-'
(cd $T && mapedit flatten ../$(basename $T)/a.map -o - > flat.txt) || fail "flatten -o -"
[ ! -e $T/- ] || fail "a file named '-' was written"
grep -q '^line' $T/flat.txt || fail "-o - wrote nothing to stdout"
# a FIFO is written straight through, and stays a FIFO
mkfifo $T/fifo
cat $T/fifo > $T/fifo.out &
reader=$!
mapedit flatten $M/loop.map -o $T/fifo || fail "flatten into a FIFO"
wait $reader
[ -p $T/fifo ] || fail "the FIFO was replaced"
mapedit flatten $M/loop.map > $T/loopflat.txt
cmp -s $T/fifo.out $T/loopflat.txt || fail "the FIFO's reader did not get the map"
no_temps $T "outputs"

# ---- numbers and poses -----------------------------------------------------------------
run mapedit 2 "--extent: '0x100' is not a decimal number" build $M/loop.map -o $T/x.qt --extent 0x100
run mapedit 2 "X: 'inf' is not a decimal number" ray $M/loop.map inf 2 0
run mapedit 2 "--view: '1e308' out of range" render $M/loop.map -o $T/x.png --view 0,0,1e308,10
printf 'group g {\nrect 100 100 50 50\n}\nmove g 1e308 1e308\nmove g -1e308 -1e308\nrobot 500 500 0\n' > $T/far.map
run mapedit 2 "far.map:4: move: DX '1e308' out of range [-12800, 12800]" build $T/far.map -o $T/x.qt
printf 'robot -1 5 0\n' > $T/out.map
run mapedit 2 "out.map:1: robot: -1 5 lies outside the world" build $T/out.map -o $T/x.qt
# a NUL byte in a map is refused with its line
printf 'line 0 0 10 10\nline 0 0\0 1 1\n' > $T/nul.map
rc=0
mapedit build $T/nul.map -o $T/x.qt 2> $T/err.txt || rc=$?
[ "$rc" -ne 0 ] || fail "a NUL byte accepted"
grep -q "nul.map:2" $T/err.txt || fail "NUL not named by line: $(cat $T/err.txt)"
[ ! -e $T/x.qt ] || fail "output written after a refusal"
no_temps $T "the end"
echo "robust mapedit: all checks passed"
