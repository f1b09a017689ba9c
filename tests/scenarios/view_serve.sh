#!/bin/sh
# view_serve.sh - the live view's server, from outside (python3, standard
# library): what a bad or greedy client gets, and that it costs the run
# nothing; and mapedit view following a map as it is saved.
#   - botsim --serve as fast as possible, with a script, while clients
#     send malformed requests, oversized bodies, unknown paths, wrong
#     methods, posts without the token header, and a hundred clients open
#     and close streams (some without reading): each gets a clean HTTP
#     error or its answer, and the run's event log is byte for byte the
#     log of the same run without --serve;
#   - beyond loopback (0.0.0.0) a command needs the printed token, viewing
#     does not;
#   - a bad --serve is a usage error;
#   - mapedit view: the page's world changes when an included file is
#     saved, a parse error is shown with its file and line, and fixing it
#     clears it.
set -u
T=${NAVBOT_TMP:-$(mktemp -d)}
fail() { echo "view_serve: FAIL: $*"; exit 1; }
command -v python3 >/dev/null 2>&1 || { echo "view_serve: SKIP: no python3"; exit 0; }
. tests/scenarios/view.inc

# usage errors
botsim maps/loop.map --serve 70000 2>$T/e.txt; [ $? -eq 2 ] || fail "--serve 70000 is not a usage error"
grep -q "port must be 0..65535" $T/e.txt || fail "--serve 70000: $(cat $T/e.txt)"
botsim maps/loop.map --serve localhost:80 2>$T/e.txt; [ $? -eq 2 ] || fail "--serve localhost:80 is not a usage error"
botsim maps/loop.map --serve-paused 2>$T/e.txt; [ $? -eq 2 ] || fail "--serve-paused without --serve"
botmon --serve x $T/none 2>$T/e.txt; [ $? -eq 2 ] || fail "botmon --serve x is not a usage error"

# the same run, plain and served while being hammered
cat >$T/s.commands <<'X'
map right
X
botsim maps/loop.map --seed 2 --commands $T/s.commands --log $T/plain.jsonl --quiet || fail "plain run"
botsim maps/loop.map --seed 2 --commands $T/s.commands --log $T/served.jsonl --quiet \
    --serve 127.0.0.1:0 --realtime 40 2>$T/botsim.err &
pid=$!
url=$(url_of $T/botsim.err botsim) || { kill $pid; fail "no URL"; }
python3 - "$url" <<'X' || { kill $pid 2>/dev/null; fail "the abuse"; }
import http.client, socket, sys, threading, urllib.parse
u = urllib.parse.urlparse(sys.argv[1])
host, port = u.hostname, u.port

def raw(data, read=True):
    s = socket.create_connection((host, port), timeout=20)
    s.sendall(data)
    out = b""
    if read:
        try:
            while True:
                b = s.recv(65536)
                if not b:
                    break
                out += b
        except socket.timeout:
            out += b"<timeout>"
    s.close()
    return out

def status(data):
    out = raw(data)
    return int(out.split()[1]) if out.startswith(b"HTTP/1.") else None

checks = [
    (b"GET /nope HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", {404}),
    (b"GET /../../etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", {404}),
    (b"PUT /world HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n", {405}),
    (b"GET / FOO/9\r\nHost: x\r\n\r\n", {400}),
    (b"GARBAGE\r\n\r\n", {400, None}),
    (b"GET / HTTP/1.1\r\nHost: x\r\nX-Huge: " + b"h" * 40000 + b"\r\n\r\n", {400, 413, 431, None}),
    (b"POST /command HTTP/1.1\r\nHost: x\r\nContent-Length: 6\r\nConnection: close\r\n\r\ngoto 1", {403}),
    (b"POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 5000\r\nConnection: close\r\n\r\n" + b"a" * 5000, {413}),
    (b"POST /control HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 5\r\nConnection: close\r\n\r\nwhirl", {422}),
    (b"POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 9\r\nConnection: close\r\n\r\n@5 goto 1", {422}),
]
for data, want in checks:
    got = status(data)
    assert got in want, (data[:60], got, want)
# a hundred clients opening and closing streams, half of them never reading
errs = []
def client(i):
    try:
        s = socket.create_connection((host, port), timeout=20)
        s.sendall(b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n")
        if i % 2:
            head = s.recv(4096)
            if not (head.startswith(b"HTTP/1.1 200") or head.startswith(b"HTTP/1.1 503") or head == b""):
                errs.append(head[:40])
        s.close()
    except OSError as e:
        errs.append(str(e))
ts = [threading.Thread(target=client, args=(i,)) for i in range(100)]
for t in ts: t.start()
for t in ts: t.join()
assert not errs, errs[:5]
# the server still answers
c = http.client.HTTPConnection(host, port, timeout=20)
c.request("GET", "/state")
r = c.getresponse()
assert r.status == 200 and b'"event":"hello"' in r.read()
print("view_serve: %d bad requests answered cleanly, 100 streams opened and closed" % len(checks))
X
wait $pid || fail "the served run failed: $(cat $T/botsim.err)"
cmp -s $T/plain.jsonl $T/served.jsonl || fail "the served run's log differs from the plain run's"
echo "view_serve: the served, hammered run logged exactly what the plain run did"

# beyond loopback: the token
botsim maps/loop.map --serve 0.0.0.0:0 --serve-paused --quiet 2>$T/b.err &
pid=$!
url=$(url_of $T/b.err botsim) || { kill $pid; fail "no URL beyond loopback"; }
python3 - "$url" <<'X' || { kill $pid 2>/dev/null; fail "the token"; }
import sys, urllib.parse, urllib.request, urllib.error
u = urllib.parse.urlparse(sys.argv[1])
tok = urllib.parse.parse_qs(u.query)["token"][0]
base = "http://127.0.0.1:%d" % u.port
assert len(tok) == 32
assert urllib.request.urlopen(base + "/state", timeout=20).status == 200   # viewing needs no token
def post(token, body):
    req = urllib.request.Request(base + "/command", data=body.encode(), headers={"X-View-Token": token}, method="POST")
    try:
        return urllib.request.urlopen(req, timeout=20).status
    except urllib.error.HTTPError as e:
        return e.code
assert post("", "end") == 403 and post("0" * 32, "end") == 403
assert post(tok, "end") == 200
print("view_serve: beyond loopback a command needs the token; viewing does not")
X
# paused, `end` ends it (a paused run still takes commands)
post_ok=$?
kill -0 $pid 2>/dev/null && sleep 1
wait $pid || fail "the run ended by the token's 'end' exited $?"

# mapedit view: reload on save, errors in place
mkdir -p $T/m
cp maps/loop.map maps/cubicles.map $T/m/
mapedit view $T/m/loop.map --serve 0 2>$T/m.err &
pid=$!
url=$(url_of $T/m.err mapedit) || { kill $pid; fail "mapedit printed no URL"; }
python3 - "$url" "$T/m" <<'X' || { kill $pid 2>/dev/null; fail "mapedit view"; }
import json, sys, time, urllib.request
base, d = sys.argv[1], sys.argv[2]
def state():
    lines = urllib.request.urlopen(base + "state", timeout=20).read().decode().splitlines()
    return {e["event"]: e for e in map(json.loads, lines)}
def until(cond, what):
    for _ in range(200):   # a bound, not a timing assertion
        s = state()
        if cond(s):
            return s
        time.sleep(0.1)
    raise AssertionError("never: " + what)
s = until(lambda s: "world" in s, "a world")
v = s["world"]["version"]
n = len(json.loads(urllib.request.urlopen(base + "world", timeout=20).read())["segments"])
with open(d + "/cubicles.map", "a") as f:    # an included file
    f.write("line 0 0 100 100\n")
until(lambda s: s["world"]["version"] > v, "the world again after saving an include")
n2 = len(json.loads(urllib.request.urlopen(base + "world", timeout=20).read())["segments"])
assert n2 > n, (n, n2)
text = open(d + "/loop.map").read()
open(d + "/loop.map", "w").write(text + "bogus 1 2\n")
s = until(lambda s: s.get("error", {}).get("message"), "the parse error")
e = s["error"]
assert e["file"].endswith("loop.map") and e["line"] == len(text.splitlines()) + 1 and "bogus" in e["message"], e
open(d + "/loop.map", "w").write(text)
until(lambda s: s["error"].get("message") is None, "the error cleared")
print("view_serve: mapedit view reloads on save (includes too), shows %s:%d and clears it" % (e["file"], e["line"]))
X
kill $pid
wait $pid || fail "mapedit view did not end cleanly on SIGTERM"
echo "view_serve: all checks passed"
