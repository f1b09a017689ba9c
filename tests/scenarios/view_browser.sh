#!/bin/sh
# view_browser.sh - the live view's acceptance test, from the page itself
# in headless Chromium (tests/browser/view_check.py, driven through
# ChromeDriver's WebDriver API by tests/browser/webdriver.py):
#   botsim --serve on a free loopback port, no script (it maps, then holds):
#     the robot moves, nodes appear, pause freezes the page's simulated
#     time and step advances it, a goto typed into the page's command box
#     reaches the AI (the page shows NAVIGATING; botsim's --log holds the
#     view's command and the status), and `end` from the page ends the run
#     with status 0;
#   botmon --serve replaying a recorded stream: the reported pose moves,
#     nodes appear, the sensors' values are plotted, pause and step;
#   botmon --serve live on botsim's radio (--radio-pty): a goto typed into
#     botmon's page goes over the radio to botsim's AI (botsim's --log
#     holds it, from the radio, and NAVIGATING after it).
# Skipped, saying so, only when chromium or chromedriver is missing (make
# deps installs both).
set -u
T=${NAVBOT_TMP:-$(mktemp -d)}
fail() { echo "view_browser: FAIL: $*"; [ -f "$T/botsim.err" ] && sed 's/^/    botsim: /' "$T/botsim.err" | tail -5; exit 1; }
if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
    echo "view_browser: SKIP: chromium or chromedriver is missing (make deps installs chromium and chromium-driver)"
    exit 0
fi

. tests/scenarios/view.inc

botsim maps/loop.map --serve 0 --realtime 20 --quiet --log "$T/live.jsonl" 2>"$T/botsim.err" &
pid=$!
url=$(url_of "$T/botsim.err" botsim) || { kill $pid; fail "botsim printed no view URL"; }
case $url in http://127.0.0.1:*) ;; *) kill $pid; fail "not on loopback by default: $url" ;; esac
python3 tests/browser/view_check.py botsim "$url" "$T/live.jsonl" || { kill $pid 2>/dev/null; fail "the botsim page"; }
wait $pid || fail "botsim, ended from the page, exited $?"

botsim maps/loop.map --radio-log "$T/run.rlog" --quiet || fail "recording a run"
botmon "$T/run.rlog" --serve 0 --replay 10 -q 2>"$T/botmon.err" &
pid=$!
url=$(url_of "$T/botmon.err" botmon) || { kill $pid; fail "botmon printed no view URL"; }
python3 tests/browser/view_check.py botmon "$url" || { kill $pid 2>/dev/null; fail "the botmon page"; }
kill $pid 2>/dev/null
wait $pid 2>/dev/null

# live: botmon is botsim's radio master, and its page the operator
printf 'map right\nwait 900\n' >"$T/live.commands"
botsim maps/loop.map --radio-pty --commands "$T/live.commands" --realtime 50 --quiet --log "$T/radio.jsonl" 2>"$T/pty.err" &
sim=$!
i=0
pts=""
while [ -z "$pts" ] && [ $i -lt 300 ]; do sleep 0.1; pts=$(sed -n 's/^botsim: radio on \([^ ]*\).*/\1/p' "$T/pty.err"); i=$((i + 1)); done
[ -n "$pts" ] || { kill $sim; fail "botsim printed no pty"; }
botmon "$pts" --serve 0 -q 2>"$T/botmon-live.err" &
mon=$!
url=$(url_of "$T/botmon-live.err" botmon) || { kill $sim $mon; fail "live botmon printed no view URL"; }
python3 tests/browser/view_check.py botmon-live "$url" 26 || { kill $sim $mon 2>/dev/null; fail "botmon's live page"; }
kill -INT $sim
wait $sim  # interrupted: its outputs written whole, exit 1
kill $mon 2>/dev/null
wait $mon 2>/dev/null
awk '/"event":"command"/ && /"text":"goto 26"/ && /"from":"radio"/ { c = 1 } c && /"event":"status"/ && /"status":3,/ { n = 1 }
     END { exit !n }' "$T/radio.jsonl" || fail "botsim's log has no 'goto 26' from the radio followed by NAVIGATING"
echo "view_browser: botsim's log: botmon's page's 'goto 26' came over the radio, then NAVIGATING"
echo "view_browser: botsim's and botmon's pages pass"
