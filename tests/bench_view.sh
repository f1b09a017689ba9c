#!/bin/sh
# bench_view.sh - `make bench`: botsim's real-time factor by CPU time on
# the vansco job (maps/vansco.commands, seed 1, as fast as possible),
# three ways side by side: plain; with --serve and nobody watching; with
# --serve and one client reading /events all along (a Python reader, like
# a browser's EventSource).  The CPU time is the process's own (user and
# system, every thread, the server's included), from getrusage of the
# finished child; the factor is the report's sim_seconds over it.  Each
# way runs RUNS times (default 3) and its best and median are shown.
# Figures only, no verdict: the cores are shared.
set -u
BIN=${NAVBOT_BIN:-build/bin}
RUNS=${RUNS:-3}
command -v python3 >/dev/null 2>&1 || { echo "bench_view: no python3, skipped"; exit 0; }
exec python3 - "$BIN/botsim" "$RUNS" <<'X'
import json, os, resource, statistics, subprocess, sys, tempfile, threading, time, urllib.request
botsim, runs = sys.argv[1], int(sys.argv[2])
tmp = tempfile.mkdtemp(prefix="bench_view.")
base = [botsim, "maps/vansco.map", "--commands", "maps/vansco.commands", "--seed", "1", "--quiet"]

def reader(url, stop, got):
    try:
        with urllib.request.urlopen(url + "events", timeout=30) as r:
            while not stop.is_set():
                line = r.readline()
                if not line:
                    break
                got[0] += len(line)
    except Exception:
        pass

def one(extra, client):
    rep = os.path.join(tmp, "r.json")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.Popen(base + ["--report", rep] + extra, stderr=subprocess.PIPE, text=True)
    stop, got, th = threading.Event(), [0], None
    if extra:
        line = p.stderr.readline()               # botsim: view: URL
        url = line.split("view: ")[1].strip()
        if client:
            th = threading.Thread(target=reader, args=(url, stop, got))
            th.start()
    p.stderr.read()
    p.wait()
    stop.set()
    if th:
        th.join()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    sim = json.load(open(rep))["sim_seconds"]
    return sim / cpu, got[0]

ways = [("plain", [], False), ("--serve, no client", ["--serve", "0", "--realtime", "max"], False),
        ("--serve, one client", ["--serve", "0", "--realtime", "max"], True)]
res = {name: [] for name, _, _ in ways}
streamed = 0
for _ in range(runs):               # interleaved, so a busy spell of the machine hits all three alike
    for name, extra, client in ways:
        f, n = one(extra, client)
        res[name].append(f)
        streamed = max(streamed, n)
plain = statistics.median(res["plain"])
print("botsim vansco job, real-time factor by CPU time (%d runs each; best, median; median against plain)" % runs)
for name, _, _ in ways:
    v = res[name]
    print("  %-22s %7.0fx %7.0fx  %+6.1f%%" % (name, max(v), statistics.median(v), 100 * (statistics.median(v) / plain - 1)))
print("  (the client read %d bytes of events)" % streamed)
X
