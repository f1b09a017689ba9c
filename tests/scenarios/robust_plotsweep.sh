#!/bin/sh
# plotsweep against a careless or hostile user (issue 12): a table without
# end hits its limit, a comment of any length stays a comment, numbers obey
# the one rule, a NUL is named, the picture must be a .png, and an output
# that is the table is refused with the table untouched.
set -u
. tests/scenarios/robust.inc
T=$NAVBOT_TMP
tab=$(printf '\t')
row() { printf '%s\t%s\t%s\t%s\t%s\n' "$@"; }
{ echo "# a sweep"; row loop noise 0 100 10; row loop noise "1 (default)" 90 10; row loop noise 2 40 10; } > $T/p.tsv

plotsweep $T/p.tsv -o $T/p.png || fail "a good table"
[ -s $T/p.png ] || fail "no picture"
# a comment longer than any line buffer, holding what looks like data
long=$(printf '%0700d' 0)
{ printf '# %s%sloop%snoise%s5%s0%s10\n' "$long" "$tab" "$tab" "$tab" "$tab" "$tab"; cat $T/p.tsv; } > $T/long.tsv
plotsweep $T/long.tsv -o $T/long.png || fail "a long comment: $(cat $T/err.txt 2>/dev/null)"
cmp -s $T/long.png $T/p.png || fail "a long comment changed the plot"
run plotsweep 2 "/dev/zero: larger than 16 MiB, the limit for a sweep table" /dev/zero -o $T/z.png
{ cat $T/p.tsv; printf 'loop\tnoise\t3\t0x10\t10\n'; } > $T/hex.tsv
run plotsweep 2 "hex.tsv:5: '0x10' is not a decimal number" $T/hex.tsv -o $T/z.png
{ cat $T/p.tsv; printf 'loop\tnoise\t3\t50\t1.5\n'; } > $T/frac.tsv
run plotsweep 2 "frac.tsv:5: '1.5' is not a whole number" $T/frac.tsv -o $T/z.png
printf 'loop\tnoise\t0\t10\0\t10\n' > $T/nul.tsv
run plotsweep 2 "nul.tsv:1: a NUL byte" $T/nul.tsv -o $T/z.png
run plotsweep 2 "x.bmp: the picture is a PNG" $T/p.tsv -o $T/x.bmp
[ ! -e $T/x.bmp ] && [ ! -e $T/z.png ] || fail "a picture after a refusal"
cp $T/p.tsv $T/t.png
cp $T/p.tsv $T/keep.tsv
run plotsweep 2 "t.png: the same file as the input" $T/t.png -o $T/t.png
cmp -s $T/t.png $T/keep.tsv || fail "the table was replaced"
no_temps $T "the end"
echo "robust plotsweep: all checks passed"
