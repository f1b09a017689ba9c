#!/usr/bin/perl
# rlog_nodes.pl OUT ID,X,Y ... - write a radio log (docs/protocol.md) in
# which the robot answers each of the PC's blank packets with one node
# message: a decision node of that id at (X, Y), no links, version 1.
# Every CRC is right (the log's records and each frame's CRC-16), so what
# botmon makes of the log is its decoders' and trace's doing: the tests
# build hostile contents behind valid framing with it (an id of 65535,
# a node at the int16 edge).
use strict;
use warnings;

sub crc16 {
    my $c = 0xFFFF;
    for my $b (unpack('C*', shift)) {
        $c ^= $b << 8;
        for (1 .. 8) { $c = $c & 0x8000 ? (($c << 1) ^ 0x1021) & 0xFFFF : ($c << 1) & 0xFFFF; }
    }
    return $c;
}
sub stuff { my $s = shift; $s =~ s/([\xC0\xC1\xDB])/"\xDB" . chr(ord($1) ^ 0x20)/ge; return $s; }
sub hdr { my $q = shift() & 15; return chr($q | ((~$q & 15) << 4)); }
sub rec { my ($t, $dir, $data) = @_; my $r = 'P' . pack('VCCC', $t, $dir, 0, length $data) . $data; return $r . pack('n', crc16($r)); }

my $out = shift or die "usage: rlog_nodes.pl OUT ID,X,Y ...\n";
my $note = 'sim rlog_nodes.pl';
my $log = 'NAVBOTRL' . pack('vv', 1, length $note) . $note;
$log .= pack('n', crc16($log));
my ($t, $n, $seq) = (0, 0, 0);
for my $spec (@ARGV) {
    my ($id, $x, $y) = split /,/, $spec;
    # TYPE ver | id, type|heading|side|event, x, y, links[4], loop, size, path, parent
    my $body = pack('CC', 0x04, 1) . pack('vCvvvvvvvvvv', $id, 2, $x & 0xFFFF, $y & 0xFFFF,
                                         (0xFFFF) x 4, 0, 0, 0, 0xFFFF);
    my $frame = "\xC0" . stuff($body . pack('n', crc16($body))) . "\xC1";
    length($frame) <= 31 or die "frame too long\n";
    $log .= rec($t, 0, hdr($seq));
    $log .= rec($t + 5, 1, hdr($seq) . $frame);
    ($t, $n, $seq) = ($t + 100, $n + 2, $seq + 1);
}
my $end = 'E' . pack('V', $n);
$log .= $end . pack('n', crc16($end));
open(my $fh, '>:raw', $out) or die "$out: $!\n";
print $fh $log;
close $fh;
