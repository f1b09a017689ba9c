#!/usr/bin/perl
# png_dark.pl FILE.png - print "WIDTH HEIGHT DARK": the picture's size and
# how many of its pixels are dark (each of R, G, B below 0x40).  Only for
# 8-bit RGB or RGBA PNGs without interlace, which is what cairo writes.
use strict;
use warnings;
use Compress::Zlib;

my $f = shift or die "usage: png_dark.pl FILE.png\n";
open(my $fh, '<:raw', $f) or die "$f: cannot open: $!\n";
local $/;
my $png = <$fh>;
close $fh;
substr($png, 0, 8) eq "\x89PNG\r\n\x1a\n" or die "$f: not a PNG\n";
my ($w, $h, $depth, $type, $interlace, $idat) = (0, 0, 0, 0, 0, '');
my $pos = 8;
while ($pos + 8 <= length $png) {
    my ($len, $tag) = unpack('Na4', substr($png, $pos, 8));
    my $data = substr($png, $pos + 8, $len);
    if ($tag eq 'IHDR') { ($w, $h, $depth, $type, undef, undef, $interlace) = unpack('NNCCCCC', $data); }
    $idat .= $data if $tag eq 'IDAT';
    $pos += 12 + $len;
}
($depth == 8 && ($type == 2 || $type == 6) && !$interlace) or die "$f: not 8-bit RGB(A) without interlace\n";
my $bpp = $type == 6 ? 4 : 3;
my $raw = uncompress($idat);
defined $raw or die "$f: bad image data\n";
my $stride = $w * $bpp;
my @prev = (0) x $stride;
my $dark = 0;
for my $y (0 .. $h - 1) {
    my $off = $y * ($stride + 1);
    my $filter = ord(substr($raw, $off, 1));
    my @cur = unpack('C*', substr($raw, $off + 1, $stride));
    for my $i (0 .. $stride - 1) {
        my $a = $i >= $bpp ? $cur[$i - $bpp] : 0;
        my $b = $prev[$i];
        my $c = $i >= $bpp ? $prev[$i - $bpp] : 0;
        my $p;
        if    ($filter == 0) { $p = 0; }
        elsif ($filter == 1) { $p = $a; }
        elsif ($filter == 2) { $p = $b; }
        elsif ($filter == 3) { $p = int(($a + $b) / 2); }
        else {
            my $e = $a + $b - $c;
            my ($pa, $pb, $pc) = (abs($e - $a), abs($e - $b), abs($e - $c));
            $p = ($pa <= $pb && $pa <= $pc) ? $a : ($pb <= $pc ? $b : $c);
        }
        $cur[$i] = ($cur[$i] + $p) & 255;
    }
    for (my $i = 0; $i < $stride; $i += $bpp) {
        $dark++ if $cur[$i] < 0x40 && $cur[$i + 1] < 0x40 && $cur[$i + 2] < 0x40;
    }
    @prev = @cur;
}
print "$w $h $dark\n";
