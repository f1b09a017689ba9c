"""webdriver.py - drive headless Chromium through ChromeDriver's WebDriver
HTTP API, with the Python standard library alone (urllib, json).

The live view's browser tests (tests/browser/view_check.py) and make
demo's screenshot use it.  Chromium runs headless in a fresh profile with
the flags this closed machine needs (no network beyond loopback: without
them Chromium's own background connections are refused and it stalls).
"""
import base64
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-dev-shm-usage", "--window-size=1280,860"]


def find(names):
    for n in names:
        p = shutil.which(n)
        if p:
            return p
    return None


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class WebDriverError(Exception):
    pass


class Browser:
    """One headless Chromium under one ChromeDriver, one session."""

    def __init__(self, timeout=60):
        self.chromium = find(["chromium", "chromium-browser", "google-chrome"])
        self.driver_bin = find(["chromedriver", "chromium-driver"])
        if not self.chromium or not self.driver_bin:
            raise FileNotFoundError("chromium or chromedriver missing (make deps installs chromium and chromium-driver)")
        self.profile = tempfile.mkdtemp(prefix="navbot-chromium.")
        self.port = free_port()
        self.log = open(os.path.join(self.profile, "chromedriver.log"), "w")
        self.proc = subprocess.Popen([self.driver_bin, "--port=%d" % self.port], stdout=self.log, stderr=self.log)
        self.base = "http://127.0.0.1:%d" % self.port
        deadline = time.monotonic() + timeout
        while True:
            try:
                self._call("GET", "/status")
                break
            except (urllib.error.URLError, ConnectionError, WebDriverError):
                if time.monotonic() > deadline or self.proc.poll() is not None:
                    self.close()
                    raise WebDriverError("chromedriver did not come up")
                time.sleep(0.1)
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:chromeOptions": {
            "binary": self.chromium,
            "args": CHROMIUM_FLAGS + ["--user-data-dir=" + os.path.join(self.profile, "profile")]}}}}
        try:
            self.session = self._call("POST", "/session", caps)["sessionId"]
        except Exception:
            self.close()
            raise

    def _call(self, method, path, body=None, timeout=60):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                answer = json.loads(r.read() or b"{}")
        except urllib.error.HTTPError as e:
            raise WebDriverError("%s %s: %s" % (method, path, e.read()[:400]))
        return answer.get("value", answer)

    def _s(self, method, path, body=None):
        return self._call(method, "/session/%s%s" % (self.session, path), body)

    def open(self, url):
        self._s("POST", "/url", {"url": url})

    def js(self, script, *args):
        """Run script in the page (a function body: use return) and give back its value."""
        return self._s("POST", "/execute/sync", {"script": script, "args": list(args)})

    def screenshot(self, path):
        png = base64.b64decode(self._s("GET", "/screenshot"))
        with open(path, "wb") as f:
            f.write(png)

    def close(self):
        try:
            if getattr(self, "session", None):
                self._s("DELETE", "")
        except Exception:
            pass
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


def wait_for(browser, script, what, timeout=60, poll=0.1):
    """Poll the page until script returns something true; give it back.
    The timeout only stops a test that would hang: no check is on time."""
    deadline = time.monotonic() + timeout
    while True:
        v = browser.js(script)
        if v:
            return v
        if time.monotonic() > deadline:
            raise AssertionError("the page never showed " + what)
        time.sleep(poll)
