"""view_check.py - the live view's acceptance checks, made from the page
itself in headless Chromium (tests/scenarios/view_browser.sh runs them).

  python3 view_check.py botsim URL LOG [SHOT.png]
      the page of `botsim --serve` (no script: it maps, then holds):
      the robot moves, graph nodes appear, pause freezes the simulated
      time the page shows and step advances it, speed max lets it finish
      mapping, a goto typed into the command box reaches the AI (the page
      sees NAVIGATING; LOG, botsim's --log, has the command from the view
      and the status after it), then `end` from the page ends the run
  python3 view_check.py botmon URL [SHOT.png]
      the page of `botmon --serve` replaying a recording: the reported
      pose moves, nodes appear, the plotted values grow, pause freezes
      the time and step advances it
  python3 view_check.py botmon-live URL NODE
      the page of a live `botmon --serve` on botsim's radio pty: once the
      robot has mapped and waits, a `goto NODE` from the command box is
      sent (answered 200) and the robot reports NAVIGATING
  python3 view_check.py shot URL SHOT.png [SECONDS]
      only a screenshot, after the page has drawn for SECONDS (make demo)

Every wait has a timeout so that a broken page fails instead of hanging,
but nothing is asserted on how long anything took.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from webdriver import Browser, wait_for  # noqa: E402


def state(b):
    return b.js("const n = window.navbot; return n ? {t: n.t, paused: n.paused, nodes: n.nodeCount, drawn: n.drawn,"
                " connected: n.connected, frames: n.frames, status: n.status, statuses: n.statuses,"
                " series: Object.keys(n.series).map(k => [k, n.series[k].points.length]), program: n.program,"
                " world: !!n.world, ended: n.ended, reply: n.lastReply} : null")


def moves(b):
    wait_for(b, "return window.navbot && navbot.connected && navbot.world && navbot.drawn", "a drawn robot")
    first = state(b)["drawn"]
    wait_for(b, "const d = navbot.drawn, f = arguments[0]; return d && Math.hypot(d.x - f.x, d.y - f.y) > 5"
             .replace("arguments[0]", json.dumps(first)), "the robot moving")
    print("view_check: the robot moves on the page: from (%.0f, %.0f)" % (first["x"], first["y"]))


def nodes(b, n=3):
    wait_for(b, "return navbot.nodeCount >= %d" % n, "%d graph nodes" % n)
    print("view_check: graph nodes appear: %d" % state(b)["nodes"])


def pause_and_step(b):
    b.js("document.getElementById('pause').click()")
    wait_for(b, "return navbot.paused && navbot.lastReply && navbot.lastReply.text === 'pause'", "the run paused")
    t0 = state(b)["t"]
    time.sleep(1.5)
    t1 = state(b)["t"]
    assert t1 == t0, "paused, but the page's time went on: %s -> %s" % (t0, t1)
    b.js("document.getElementById('step').click()")
    wait_for(b, "return navbot.t > %r && navbot.paused" % t0, "a step advancing the time")
    time.sleep(1.0)
    t2 = state(b)["t"]
    time.sleep(1.0)
    assert state(b)["t"] == t2, "after the step the time did not stop again"
    print("view_check: pause froze the time at %.3f s for 1.5 s; step advanced it to %.3f s and paused again" % (t0, t2))
    return t2


def check_botsim(url, log, shot):
    b = Browser()
    try:
        b.open(url)
        moves(b)
        nodes(b)
        pause_and_step(b)
        b.js("const s = document.getElementById('speed'); s.value = 'max'; s.dispatchEvent(new Event('change'))")
        wait_for(b, "return navbot.speed === 0", "speed: as fast as possible")
        b.js("document.getElementById('resume').click()")
        wait_for(b, "return !navbot.paused", "the run resumed")
        # mapping done: the AI is idle again, after a loop closed
        wait_for(b, "return navbot.statuses.includes(2) && navbot.status === 0", "the loop closed and the AI idle", 300)
        b.js("const s = document.getElementById('speed'); s.value = '5'; s.dispatchEvent(new Event('change'))")
        wait_for(b, "return navbot.speed === 5", "speed 5x")
        if shot:
            b.screenshot(shot)
        b.js("navbot.statuses.length = 0; document.getElementById('cmd').value = 'goto 0';"
             " document.getElementById('send').click()")
        wait_for(b, "return navbot.lastReply && navbot.lastReply.text === 'goto 0'", "the command's answer")
        reply = state(b)["reply"]
        assert reply["status"] == 200, reply
        wait_for(b, "return navbot.statuses.includes(3)", "NAVIGATING after the goto")
        print("view_check: 'goto 0' from the command box: %s; the page shows the AI navigating" % reply["answer"])
        b.js("document.getElementById('cmd').value = 'end'; document.getElementById('send').click()")
        wait_for(b, "return navbot.ended", "the run's end")
    finally:
        b.close()
    # the log, botsim's own record: the command from the view, then NAVIGATING
    seen_cmd = navigating = False
    deadline = time.monotonic() + 60
    while not os.path.exists(log) and time.monotonic() < deadline:
        time.sleep(0.2)
    with open(log) as f:
        for line in f:
            e = json.loads(line)
            if e["event"] == "command" and e.get("from") == "view" and e["text"] == "goto 0":
                seen_cmd = True
            if seen_cmd and e["event"] == "status" and e["status"] == 3:
                navigating = True
    assert seen_cmd, "botsim's log has no command 'goto 0' from the view"
    assert navigating, "botsim's log has no NAVIGATING after the view's goto"
    print("view_check: botsim's log: the view's 'goto 0', then the AI's status NAVIGATING")


def check_botmon(url, shot):
    b = Browser()
    try:
        b.open(url)
        wait_for(b, "return window.navbot && navbot.program === 'botmon'", "botmon's page")
        moves(b)
        nodes(b)
        wait_for(b, "return Object.values(navbot.series).filter(s => s.points.length > 2 && s.drawnPoints > 2).length >= 3",
                 "three plotted value series")
        print("view_check: values plotted: %s" % state(b)["series"])
        pause_and_step(b)
        if shot:
            b.screenshot(shot)
        b.js("document.getElementById('resume').click()")
        wait_for(b, "return !navbot.paused", "resumed")
    finally:
        b.close()


def check_botmon_live(url, node):
    """botmon live on botsim's radio pty: a goto from its page reaches the AI."""
    b = Browser()
    try:
        b.open(url)
        wait_for(b, "return window.navbot && navbot.program === 'botmon' && navbot.replay === false", "botmon's live page")
        assert b.js("return getComputedStyle(document.getElementById('cmdctl')).display") != "none", "no command box"
        # the robot has mapped its loop and waits
        wait_for(b, "return navbot.nodeCount > 20 && navbot.status === 0", "the mapped loop and the AI idle", 300)
        b.js("navbot.statuses.length = 0; document.getElementById('cmd').value = 'goto %d';"
             " document.getElementById('send').click()" % node)
        wait_for(b, "return navbot.lastReply && navbot.lastReply.text === 'goto %d'" % node, "the command's answer")
        reply = state(b)["reply"]
        assert reply["status"] == 200, reply
        wait_for(b, "return navbot.statuses.includes(3)", "NAVIGATING reported by the robot")
        print("view_check: botmon's page sent 'goto %d' (%s); the robot reports navigating" % (node, reply["answer"]))
    finally:
        b.close()


def shot_only(url, shot, seconds):
    b = Browser()
    try:
        b.open(url)
        wait_for(b, "return window.navbot && navbot.world && navbot.frames > 0", "a drawn page")
        time.sleep(seconds)
        b.screenshot(shot)
    finally:
        b.close()


def main(argv):
    if argv[1] == "botsim":
        check_botsim(argv[2], argv[3], argv[4] if len(argv) > 4 else None)
    elif argv[1] == "botmon":
        check_botmon(argv[2], argv[3] if len(argv) > 3 else None)
    elif argv[1] == "botmon-live":
        check_botmon_live(argv[2], int(argv[3]))
    else:
        shot_only(argv[2], argv[3], float(argv[4]) if len(argv) > 4 else 3)
    print("view_check: %s: all checks passed" % argv[1])


if __name__ == "__main__":
    main(sys.argv)
