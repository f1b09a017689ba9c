#!/bin/sh
# botmon on the committed radio log (tests/vectors/radio/mapping.rlog, made
# by test_run_radio with loss 0.2 and corruption 0.002): the graph it
# rebuilds is exactly the robot's, no corrupted message was accepted, the
# text and JSON outputs agree, and every kind of bad input is refused with
# one clear line and a non-zero exit, leaving no output file behind.
set -u
T=$NAVBOT_TMP
V=$NAVBOT_ROOT/tests/vectors/radio
fail() { echo "FAIL: $*"; exit 1; }

botmon -q --stats --graph "$T/g.txt" "$V/mapping.rlog" >"$T/stats.txt" || fail "botmon exit $?"
diff "$V/mapping.graph" "$T/g.txt" || fail "rebuilt graph differs from the robot's"
[ ! -e "$T/g.txt.tmp" ] || fail "temporary file left behind"
grep -q '^corrupted accepted 0$' "$T/stats.txt" || fail "corrupted messages accepted: $(cat "$T/stats.txt")"
crc=$(sed -n 's/^crc errors *\([0-9]*\).*/\1/p' "$T/stats.txt")
[ "$crc" -ge 1 ] || fail "expected the log's corruption to be caught by the CRC"
retx=$(sed -n 's/^retransmissions *\([0-9]*\).*/\1/p' "$T/stats.txt")
[ "$retx" -ge 1 ] || fail "expected retransmissions in a lossy log"

# stdin gives the same as the file; text and JSON list the same messages
botmon "$V/mapping.rlog" >"$T/a.txt" || fail "text run"
botmon - <"$V/mapping.rlog" >"$T/b.txt" || fail "stdin run"
cmp "$T/a.txt" "$T/b.txt" || fail "stdin output differs from file output"
botmon --json "$V/mapping.rlog" >"$T/j.txt" || fail "json run"
[ "$(wc -l <"$T/a.txt")" -eq "$(wc -l <"$T/j.txt")" ] || fail "text and JSON line counts differ"
nodes=$(grep -c '"type":"node"' "$T/j.txt")
[ "$nodes" -eq "$(grep -c ' robot node ' "$T/a.txt")" ] || fail "node counts differ"
grep -q '^{"t":[0-9]*,"from":"robot","type":"node","ver":' "$T/j.txt" || fail "JSON node lines look wrong"
# a pipeline: the last version of node 3 by jq-free means
grep ' robot node ' "$T/a.txt" | grep -q ' id=3 ' || fail "node 3 not printed"

# replay at 100x: the same output, paced
botmon --replay 100 "$V/mapping.rlog" >"$T/r.txt" || fail "replay run"
cmp "$T/a.txt" "$T/r.txt" || fail "replay output differs"

# bad input: truncated, bit-flipped, garbage, empty, missing, bad options
size=$(wc -c <"$V/mapping.rlog")
head -c $((size - 3)) "$V/mapping.rlog" >"$T/trunc.rlog"
head -c $((size / 2)) "$V/mapping.rlog" >"$T/half.rlog"
cp "$V/mapping.rlog" "$T/flip.rlog"
at=$((size / 3))
byte=$(od -An -tu1 -j "$at" -N1 "$V/mapping.rlog" | tr -d ' ')
if [ "$byte" -eq 0 ]; then new='\377'; else new='\000'; fi
printf "$new" | dd of="$T/flip.rlog" bs=1 seek="$at" conv=notrunc 2>/dev/null
cmp -s "$V/mapping.rlog" "$T/flip.rlog" && fail "could not corrupt the copy"
printf 'this is not a radio log\n' >"$T/text.rlog"
: >"$T/empty.rlog"
for bad in trunc half flip text empty; do
    rm -f "$T/out.txt"
    botmon -q --graph "$T/out.txt" "$T/$bad.rlog" 2>"$T/err.txt" >/dev/null
    rc=$?
    [ "$rc" -ne 0 ] || fail "$bad.rlog accepted"
    [ "$rc" -lt 128 ] || fail "$bad.rlog crashed botmon (exit $rc)"
    [ "$(wc -l <"$T/err.txt")" -eq 1 ] || fail "$bad.rlog: expected one error line, got: $(cat "$T/err.txt")"
    grep -q "^botmon: .*$bad.rlog" "$T/err.txt" || fail "$bad.rlog: error does not name the file: $(cat "$T/err.txt")"
    [ ! -e "$T/out.txt" ] && [ ! -e "$T/out.txt.tmp" ] || fail "$bad.rlog: output file written"
    echo "refused $bad.rlog: $(cat "$T/err.txt")"
done
botmon "$T/missing.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "missing file: not exit 2"
grep -q 'missing.rlog' "$T/err.txt" || fail "missing file not named"
botmon --frobnicate "$V/mapping.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "bad option accepted"
grep -q "unknown option '--frobnicate'" "$T/err.txt" || fail "bad option message"
botmon 2>/dev/null; [ $? -eq 2 ] || fail "no input accepted"
botmon --send 'goto 3' "$V/mapping.rlog" 2>/dev/null; [ $? -eq 2 ] || fail "--send on a log accepted"
botmon --graph 2>/dev/null; [ $? -eq 2 ] || fail "--graph without argument accepted"
botmon --graph /nonexistent/dir/g.txt -q "$V/mapping.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "unwritable graph path: not exit 2"
grep -q 'nonexistent' "$T/err.txt" || fail "unwritable graph path not named"
# a garbage file's error names offset 0, where its magic should be
botmon "$T/text.rlog" 2>"$T/err.txt"; [ $? -eq 2 ] || fail "a text file: not exit 2 (an input error)"
grep -q "text.rlog: offset 0: not a radio log" "$T/err.txt" || fail "garbage offset: $(cat "$T/err.txt")"

# --replay 0 is a usage error about the factor, not a file called 0
botmon --replay 0 "$V/mapping.rlog" 2>"$T/err.txt" >/dev/null; [ $? -eq 2 ] || fail "--replay 0 accepted"
[ "$(wc -l <"$T/err.txt")" -eq 1 ] && grep -q -- "--replay: the factor must be" "$T/err.txt" ||
    fail "--replay 0: $(cat "$T/err.txt")"
botmon --replay=-1 "$V/mapping.rlog" 2>"$T/err.txt" >/dev/null; [ $? -eq 2 ] || fail "--replay=-1 accepted"

# stats after a failure say so; a good log's say it is complete, with no UART
botmon -q --stats "$T/trunc.rlog" >"$T/s.txt" 2>/dev/null; [ $? -eq 2 ] || fail "truncated log: not exit 2 (an input error)"
grep -q '^INCOMPLETE ' "$T/s.txt" || fail "stats of a failed read look complete: $(cat "$T/s.txt")"
botmon -q --stats --json "$T/trunc.rlog" 2>/dev/null | grep -q '"complete":false}$' || fail "JSON stats of a failed read"
grep -q '^INCOMPLETE' "$T/stats.txt" && fail "a good log's stats say INCOMPLETE"
grep -q '^uart *not in a log$' "$T/stats.txt" || fail "no uart line: $(cat "$T/stats.txt")"
botmon -q --stats --json "$V/mapping.rlog" | grep -q '"uart_frames":null,.*"complete":true}$' || fail "JSON stats of a good log"
echo "botmon log scenario passed"
