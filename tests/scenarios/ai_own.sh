#!/bin/sh
# ai_own.sh - an AI of one's own, run by botsim without editing navbot
# (docs/your-ai.md):
#   - each example AI (src/ai/examples/NAME) runs by name, in botsim and
#     on the simulated C167 (--firmware), two simulated minutes on an
#     office floor: no collision, and the two bodies travel alike (within
#     10%); it also passes `make portcheck AI=DIR`;
#   - copied out of the tree, the same source runs as --ai FILE.c (built by
#     the system's compiler, cached: the second run does not compile) and
#     as --ai FILE.so built by hand, and the report names it (kind, path,
#     content hash) with its step cost;
#   - SendValue reaches the event log and, over the radio, botmon's JSON
#     lines, from both bodies;
#   - a script's command lasts until the AI says idle, not only until it
#     says lost (explore all goes on after a loop it gave up);
#   - what goes wrong gets one line and a non-zero exit before anything
#     runs: a missing file, a compile error (with the compiler's own
#     messages), a source without the robot_ai table, an unknown name;
#   - a misbehaving AI never takes botsim down silently: a crash in a step
#     (a bad pointer) and a step that never returns end the run at that
#     simulated time with exit status 1, saying so, and the report written
#     is complete JSON saying the same; an overrun is warned of, and with
#     --ai-strict ends the run.
set -eu
T=$NAVBOT_TMP
export NAVBOT_CACHE="$T/cache"
fail() { echo "FAIL: $*" >&2; exit 1; }
MAP=maps/floors/lring.map
json_ok() { # FILE: valid JSON, if python3 is there to say so
    if command -v python3 >/dev/null 2>&1; then
        python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$1" || fail "$1 is not valid JSON"
    fi
}
field() { sed -n "s/.*\"$2\": \\([-0-9.]*\\).*/\\1/p" "$1" | head -1; }

# ---- the examples, by name, in both bodies --------------------------------
for ai in wallfollow bounce; do
    for body in direct firmware; do
        fw=""
        [ $body = firmware ] && fw=--firmware
        botsim $MAP --ai $ai $fw --until 120 --quiet --report $T/$ai-$body.json ||
            fail "$ai ($body) failed"
        c=$(field $T/$ai-$body.json collisions)
        [ "$c" = 0 ] || fail "$ai ($body) collided $c times"
        grep -q "\"ai\": \"$ai\"" $T/$ai-$body.json || fail "$ai ($body): the report does not name it"
        grep -q '"ai_source": {"kind": "builtin"' $T/$ai-$body.json || fail "$ai ($body): no ai_source"
    done
    d1=$(field $T/$ai-direct.json distance_cm)
    d2=$(field $T/$ai-firmware.json distance_cm)
    awk -v a="$d1" -v b="$d2" 'BEGIN { exit !(a > 1000 && b > 0.9 * a && b < 1.1 * a) }' ||
        fail "$ai: $d1 cm direct against $d2 cm on the firmware (not within 10%, or under 10 m)"
    echo "$ai: $d1 cm direct, $d2 cm on the firmware, no collision"
done
if [ -n "${NAVBOT_BIN##*/san/*}" ]; then # once, in the plain pass: it compiles the firmware for avr
    for ai in wallfollow bounce; do
        MAKEFLAGS= MAKELEVEL= make -s --no-print-directory portcheck AI=src/ai/examples/$ai > $T/pc-$ai.txt 2>&1 ||
            { cat $T/pc-$ai.txt; fail "make portcheck AI=src/ai/examples/$ai"; }
        grep -q "portcheck: AI src/ai/examples/$ai" $T/pc-$ai.txt || fail "portcheck printed no size for $ai"
    done
fi

# ---- out of the tree: FILE.c, cached; FILE.so by hand ---------------------
mkdir -p $T/mine
cp src/ai/examples/wallfollow/wallfollow.c $T/mine/
botsim $MAP --ai $T/mine/wallfollow.c --until 30 --report $T/src1.json > $T/src1.out 2> $T/src1.err ||
    { cat $T/src1.err; fail "--ai FILE.c"; }
grep -q 'compiling the AI' $T/src1.err || fail "the first run did not say it compiled"
grep -q '"kind": "source"' $T/src1.json || fail "the report does not say the AI came from source"
grep -q '"hash": "[0-9a-f]\{16\}"' $T/src1.json || fail "no content hash in the report"
grep -q '"ai_cost": {"steps": [1-9]' $T/src1.json || fail "no step cost in the report"
botsim $MAP --ai $T/mine/wallfollow.c --until 30 --report $T/src2.json > $T/src2.out 2> $T/src2.err || fail "second run"
! grep -q 'compiling' $T/src2.err || fail "an unchanged AI was compiled again"
cmp -s $T/src1.json $T/src2.json && fail "two reports identical to the wall clock (impossible)"
[ "$(grep -o '"hash": "[0-9a-f]*"' $T/src1.json)" = "$(grep -o '"hash": "[0-9a-f]*"' $T/src2.json)" ] ||
    fail "the same source hashed differently"
echo '/* a change */' >> $T/mine/wallfollow.c
botsim $MAP --ai $T/mine --until 5 > $T/src3.out 2> $T/src3.err || fail "--ai DIR"
grep -q 'compiling' $T/src3.err || fail "a changed AI was not compiled again"
${CC:-cc} -std=c99 -shared -fPIC -Iinclude $T/mine/wallfollow.c -o $T/mine/wf.so
botsim $MAP --ai $T/mine/wf.so --until 30 --quiet --report $T/so.json || fail "--ai FILE.so"
grep -q '"kind": "object"' $T/so.json || fail "the report does not say the AI came as an object"
botsim $MAP --ai $T/mine/wf.so --firmware --until 30 --quiet --report $T/sofw.json || fail "--ai FILE.so --firmware"

# ---- telemetry for any AI: SendValue, in the log and over the radio -------
cat > $T/values.c <<'EOF'
#include "robot_ai.h"
static int32_t n;
static void i(void) { n = 0; }
static void s(void)
{
    if (++n % 28 == 0) SendValue("steps", n); /* once a simulated second */
    MVGoFoward(2);
}
ROBOT_AI("values", i, s, NULL, NULL);
EOF
for fw in "" --firmware; do
    botsim $MAP --ai $T/values.c $fw --until 10 --quiet --log $T/v.jsonl --radio-log $T/v.rlog || fail "values AI $fw"
    grep -q '"event":"value",.*"key":"steps","value":280}' $T/v.jsonl || fail "no value event in the log $fw"
    botmon --json $T/v.rlog > $T/v.mon || fail "botmon on the values run $fw"
    n=$(grep -c '"type":"value","key":"steps"' $T/v.mon)
    [ "$n" -ge 9 ] || fail "botmon saw $n values over the radio $fw, not 9 or more"
    grep -q '"value":280}' $T/v.mon || fail "botmon did not get the 10th second's value $fw"
done

# ---- a command is over when the AI says idle, not when it says lost -------
# (explore all says lost for a loop it gives up, and maps on)
cat > $T/lostthen.c <<'EOF'
#include "robot_ai.h"
static int32_t n = -1;
static void i(void) { n = -1; }
static void c(const RobotCommand *cmd) { if (cmd->op == ROBOT_CMD_MAP) n = 0; }
static void s(void)
{
    if (n < 0) return;
    n++;
    if (n == 1) SendStatus(ROBOT_STATUS_MAPPING, 0);
    if (n == 100) SendStatus(ROBOT_STATUS_LOST, 0); /* a part given up, about 3.5 s in */
    if (n == 101) SendStatus(ROBOT_STATUS_MAPPING, 0); /* ... and on */
    if (n == 400) { SendStatus(ROBOT_STATUS_IDLE, 0); n = -1; } /* done, 14 s in */
}
ROBOT_AI("lostthen", i, s, c, NULL);
EOF
echo "map right" > $T/lostthen.commands
botsim $MAP --ai $T/lostthen.c --commands $T/lostthen.commands --quiet --report $T/lostthen.json || fail "lostthen AI"
secs=$(field $T/lostthen.json sim_seconds)
awk -v s="$secs" 'BEGIN { exit !(s >= 14) }' || fail "the run ended at $secs s, at the lost status, not at idle (14 s)"

# ---- refused before anything runs ----------------------------------------
expect_usage() { # WHAT MESSAGE ARGS...
    what=$1 msg=$2
    shift 2
    if botsim "$@" > $T/u.out 2> $T/u.err; then fail "$what: exit 0"; fi
    rc=0
    botsim "$@" > /dev/null 2>&1 || rc=$?
    [ $rc = 2 ] || fail "$what: exit $rc, not 2"
    grep -q "$msg" $T/u.err || { cat $T/u.err; fail "$what: no '$msg'"; }
    [ ! -e $T/never.json ] || fail "$what: an output was written"
}
expect_usage "a missing file" "no such AI source" $MAP --ai $T/nothere.c --report $T/never.json
expect_usage "an unknown name" "unknown AI" $MAP --ai nosuchai --report $T/never.json
printf '#include "robot_ai.h"\nstatic void i(void) { }\nstatic void s(void) { MVGoFoward(3) }\nROBOT_AI("x", i, s, NULL, NULL);\n' > $T/broken.c
expect_usage "a compile error" "the compiler failed" $MAP --ai $T/broken.c --report $T/never.json
grep -q "error" $T/u.err || fail "the compiler's own messages were not shown"
printf '#include "robot_ai.h"\nvoid f(void);\nvoid f(void) { }\n' > $T/notable.c
expect_usage "no table" "no robot_ai table" $MAP --ai $T/notable.c --report $T/never.json

# ---- a misbehaving AI -------------------------------------------------------
cat > $T/crash.c <<'EOF'
#include "robot_ai.h"
static int n;
static void i(void) { n = 0; }
static void s(void)
{
    volatile int *p = 0;
    MVGoFoward(3);
    if (++n == 300) *p = 1; /* a bad pointer, 10.5 s in */
}
ROBOT_AI("crash", i, s, NULL, NULL);
EOF
rc=0
botsim $MAP --ai $T/crash.c --until 60 --report $T/crash.json --log $T/crash.jsonl > $T/c.out 2> $T/c.err || rc=$?
[ $rc = 1 ] || { cat $T/c.err; fail "a crashing AI: exit $rc, not 1"; }
grep -q 'crashed in its step: a bad memory access (SIGSEGV) at 10\.[0-9]* s simulated' $T/c.err ||
    { cat $T/c.err; fail "the crash was not reported with its time"; }
json_ok $T/crash.json
grep -q '"ai_fault": {"message": "the AI crashed in its step' $T/crash.json || fail "no ai_fault in the report"
t=$(field $T/crash.json sim_seconds)
awk -v t="$t" 'BEGIN { exit !(t > 10 && t < 12) }' || fail "the run went on to $t s after the crash"
[ ! -s $T/crash.jsonl ] || tail -1 $T/crash.jsonl | grep -q '^{.*}$' || fail "the log's last line is not whole"

cat > $T/hang.c <<'EOF'
#include "robot_ai.h"
static int n;
static void i(void) { n = 0; }
static void s(void)
{
    if (++n == 100)
        for (;;) { }
}
ROBOT_AI("hang", i, s, NULL, NULL);
EOF
rc=0
botsim $MAP --ai $T/hang.c --ai-hang 0.5 --until 60 --report $T/hang.json > /dev/null 2> $T/h.err || rc=$?
[ $rc = 1 ] || { cat $T/h.err; fail "a hanging AI: exit $rc, not 1"; }
grep -q 'did not return within 0.5 s' $T/h.err || { cat $T/h.err; fail "the hang was not reported"; }
json_ok $T/hang.json

cat > $T/slow.c <<'EOF'
#include "robot_ai.h"
static int n;
static void i(void) { n = 0; }
static void s(void)
{
    uint32_t t0 = KRNLGetTicksL(); /* simulated time stands still in a step: burn host time instead */
    volatile uint32_t k;
    (void)t0;
    if (++n % 50 == 0)
        for (k = 0; k < 200000000u; k++) { }
}
ROBOT_AI("slow", i, s, NULL, NULL);
EOF
botsim $MAP --ai $T/slow.c --until 5 --quiet --report $T/slow.json 2> $T/s.err || fail "a slow AI failed without --ai-strict"
grep -q 'warning: .* took longer than the robot.s 35 ms step' $T/s.err || { cat $T/s.err; fail "no overrun warning"; }
grep -q '"overruns": [1-9]' $T/slow.json || fail "no overruns in the report"
rc=0
botsim $MAP --ai $T/slow.c --ai-strict --until 5 --quiet --report $T/strict.json 2> $T/st.err || rc=$?
[ $rc = 1 ] || fail "--ai-strict: exit $rc, not 1"
grep -q 'over the robot.s 35 ms step' $T/st.err || { cat $T/st.err; fail "--ai-strict did not say why"; }
echo "ai_own: all checks passed"
