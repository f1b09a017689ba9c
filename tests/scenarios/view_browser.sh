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
#     nodes appear, the sensors' values are plotted, pause and step.
# Skipped, saying so, only when chromium or chromedriver is missing (make
# deps installs both).
set -u
T=${NAVBOT_TMP:-$(mktemp -d)}
fail() { echo "view_browser: FAIL: $*"; [ -f "$T/botsim.err" ] && sed 's/^/    botsim: /' "$T/botsim.err" | tail -5; exit 1; }
if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
    echo "view_browser: SKIP: chromium or chromedriver is missing (make deps installs chromium and chromium-driver)"
    exit 0
fi

# url_of FILE PROG: the URL the program printed (it prints it before it runs)
url_of() {
    i=0
    while [ $i -lt 300 ]; do
        u=$(sed -n "s/^$2: view: //p" "$1")
        [ -n "$u" ] && { echo "$u"; return 0; }
        sleep 0.1
        i=$((i + 1))
    done
    return 1
}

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
echo "view_browser: botsim's and botmon's pages pass"
