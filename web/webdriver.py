"""A minimal W3C WebDriver client (standard library only) for chromedriver,
a static file server for web/dist, and a PNG reader: what web/test.py needs."""

import base64
import functools
import http.server
import json
import os
import shutil
import socket
import struct
import subprocess
import tempfile
import threading
import time
import urllib.request
import zlib


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StaticServer:
    """web/dist over http://127.0.0.1:PORT (with the .wasm MIME type browsers require)."""

    def __init__(self, folder):
        class Handler(http.server.SimpleHTTPRequestHandler):
            extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".wasm": "application/wasm", ".js": "text/javascript", ".toml": "text/plain"}

            def log_message(self, *args):
                pass

        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", free_port()), functools.partial(Handler, directory=folder))
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()


class Browser:
    """One headless Chromium session through chromedriver."""

    def __init__(self, args, chromium=None, chromedriver="chromedriver", window=(1280, 800)):
        chromium = chromium or shutil.which("chromium") or shutil.which("chromium-browser") or "/usr/bin/chromium"
        # The browser's profile and temporary files in a folder of our own,
        # removed on close (Chromium otherwise leaves an org.chromium.* folder
        # in /tmp for every session).
        self.profile = tempfile.mkdtemp(prefix="undersea-chromium-")
        os.mkdir(os.path.join(self.profile, "tmp"))
        args = [f"--user-data-dir={os.path.join(self.profile, 'profile')}", *args]
        env = {**os.environ, "TMPDIR": os.path.join(self.profile, "tmp")}
        self.port = free_port()
        self.driver = subprocess.Popen([chromedriver, f"--port={self.port}", *os.environ.get("CHROMEDRIVER_ARGS", "").split()], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        self.base = f"http://127.0.0.1:{self.port}"
        for _ in range(100):
            try:
                self._call("GET", "/status")
                break
            except OSError:
                time.sleep(0.1)
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:loggingPrefs": {"browser": "ALL"}, "goog:chromeOptions": {"binary": chromium, "args": [*(["--headless=new"] if os.environ.get("UNDERSEA_HEADLESS", "1") == "1" else []), "--no-sandbox", "--disable-gpu-sandbox", "--disable-dev-shm-usage", "--force-device-scale-factor=1", f"--window-size={window[0]},{window[1]}", *args]}}}}
        try:
            self.session = self._call("POST", "/session", caps)["sessionId"]
        except Exception:
            self.driver.kill()
            shutil.rmtree(self.profile, ignore_errors=True)
            raise

    def _call(self, method, path, body=None, timeout=600):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method, headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return json.loads(r.read())["value"]
        except urllib.error.HTTPError as e:
            raise RuntimeError(f"webdriver {method} {path}: {e.read().decode(errors='replace')[:2000]}") from None

    def cmd(self, method, path, body=None):
        return self._call(method, f"/session/{self.session}{path}", body)

    def open(self, url):
        self.cmd("POST", "/url", {"url": url})

    def js(self, script, *args):
        return self.cmd("POST", "/execute/sync", {"script": script, "args": list(args)})

    def js_async(self, script, *args):
        """`script` ends by calling arguments[arguments.length - 1](value)."""
        self.cmd("POST", "/timeouts", {"script": 600_000})
        return self.cmd("POST", "/execute/async", {"script": script, "args": list(args)})

    def console(self):
        """The browser console's messages since the last call."""
        return [e["message"] for e in self.cmd("POST", "/se/log", {"type": "browser"})]

    def element(self, css):
        found = self.cmd("POST", "/element", {"using": "css selector", "value": css})
        return next(iter(found.values()))

    def type_into(self, css, text):
        e = self.element(css)
        self.cmd("POST", f"/element/{e}/clear", {})
        self.cmd("POST", f"/element/{e}/value", {"text": text})

    def click(self, css):
        self.cmd("POST", f"/element/{self.element(css)}/click", {})

    def before_each_page(self, source):
        """Runs the JavaScript `source` in every page before its own scripts (DevTools protocol)."""
        self.cmd("POST", "/goog/cdp/execute", {"cmd": "Page.addScriptToEvaluateOnNewDocument", "params": {"source": source}})

    def wait(self, script, timeout_s, what):
        """Polls `script` (an expression) until it is truthy; returns its value."""
        end = time.time() + timeout_s
        while time.time() < end:
            v = self.js(f"return {script};")
            if v:
                return v
            time.sleep(0.2)
        raise TimeoutError(f"{what}: not within {timeout_s} s")

    def close(self):
        try:
            self.cmd("DELETE", "")
        finally:
            self.driver.kill()
            self.driver.wait()
            shutil.rmtree(self.profile, ignore_errors=True)


def read_png_rgba(data):
    """(width, height, bytes RGBA rows) of an 8-bit RGB or RGBA PNG."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour not in (2, 6):
                raise ValueError(f"PNG of depth {depth}, colour type {colour}: only 8-bit RGB/RGBA read here")
            ch = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * ch
    out = bytearray()
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b = prev[i]
            c = prev[i - ch] if i >= ch else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        prev = line
        if ch == 3:
            for x in range(w):
                out += line[3 * x:3 * x + 3] + b"\xff"
        else:
            out += line
    return w, h, bytes(out)
