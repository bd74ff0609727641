"""harness.py — starts a real `nocturne serve --port 0` on 127.0.0.1 for the http tests, and
small decoders (PNG, JPEG size, EXR header) that need only the standard library.

As a module:   with Server(binary, "--token", "t") as s: s.url, s.get(...), s.rss_kb()
As a command:  harness.py NOCTURNE_BIN [server args...] -- CMD ARGS...
               runs CMD with NOCTURNE_URL and NOCTURNE_PID set, then stops the server with SIGTERM
               and requires a clean exit. Exit 77 (skip) only when no Vulkan device exists.
"""
import http.client
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import zlib

SKIP = 77


class Skip(Exception):
    pass


class Server:
    def __init__(self, binary, *args, env=None, ready=True, startup_s=180):
        self.binary = binary
        self.args = list(args)
        self.env = dict(os.environ) if env is None else dict(env)
        if env is None:
            self.env.pop("NOCTURNE_TOKEN", None)  # a token only where the test asks for one
        self.wait_ready = ready
        self.startup_s = startup_s
        self.proc = None
        self.lines = []
        self.port = None
        self._lock = threading.Lock()
        self._port_evt = threading.Event()

    # -- lifecycle --

    def start(self):
        cmd = [self.binary, "serve", "--listen", "127.0.0.1", "--port", "0"] + self.args
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, env=self.env)
        threading.Thread(target=self._pump, daemon=True).start()
        if not self._port_evt.wait(self.startup_s) or self.port is None:
            self.kill()
            raise AssertionError("server did not log its port:\n" + self.log())
        if self.wait_ready:
            deadline = time.time() + self.startup_s
            while True:
                st, _, body = self.request("GET", "/readyz", headers=self.auth())
                if st == 200:
                    break
                if b"no Vulkan device" in body:
                    self.kill()
                    raise Skip("no Vulkan device")
                if time.time() > deadline or self.proc.poll() is not None:
                    self.kill()
                    raise AssertionError("server never became ready (%d %r)\n%s" % (st, body, self.log()))
                time.sleep(0.2)
        return self

    def _pump(self):
        for raw in self.proc.stderr:
            line = raw.decode("utf-8", "replace").rstrip("\n")
            with self._lock:
                self.lines.append(line)
            if os.environ.get("NC_TEST_VERBOSE"):
                sys.stderr.write("server: " + line + "\n")
            m = re.search(r"listening on http://127\.0\.0\.1:(\d+)/", line)
            if m and self.port is None:
                self.port = int(m.group(1))
                self._port_evt.set()
        self._port_evt.set()

    def log(self):
        with self._lock:
            return "\n".join(self.lines[-200:])

    def stop(self, timeout=60):
        """SIGTERM and require a clean exit (status 0)."""
        if self.proc is None or self.proc.poll() is not None:
            rc = None if self.proc is None else self.proc.returncode
            raise AssertionError("server was not running at stop (exit %r)\n%s" % (rc, self.log()))
        self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError("server did not stop within %ds of SIGTERM\n%s" % (timeout, self.log()))
        if rc != 0:
            raise AssertionError("server exited %d after SIGTERM\n%s" % (rc, self.log()))

    def kill(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()

    def alive(self):
        return self.proc is not None and self.proc.poll() is None

    def __enter__(self):
        return self.start()

    def __exit__(self, et, ev, tb):
        if et is None:
            self.stop()
        else:
            self.kill()
            sys.stderr.write("--- server log ---\n" + self.log() + "\n")

    @property
    def url(self):
        return "http://127.0.0.1:%d" % self.port

    def rss_kb(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def auth(self):
        if "--token" in self.args:
            return {"Authorization": "Bearer " + self.args[self.args.index("--token") + 1]}
        return {}

    # -- one-shot requests --

    def request(self, method, path, body=None, headers=None, timeout=120):
        """(status, headers dict lower-case, body bytes) on a fresh connection."""
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            h = dict(headers or {})
            if isinstance(body, (dict, list)):
                body = json.dumps(body).encode()
                h.setdefault("Content-Type", "application/json")
            c.request(method, path, body=body, headers=h)
            r = c.getresponse()
            data = r.read()
            return r.status, {k.lower(): v for k, v in r.getheaders()}, data
        finally:
            c.close()


# ---- decoders ----

STREAM_BOUNDARY = b"--nocturneframe"


class StreamReader:
    """Reads a session's MJPEG stream on its own thread: parts as (arrival time, headers with
    lower-case names, body). A part is complete at the next delimiter (each part's headers come
    with its data)."""

    def __init__(self, port, path):
        self.parts = []
        self.lock = threading.Lock()
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        self.conn.request("GET", path)
        self.resp = self.conn.getresponse()
        self.status = self.resp.status
        self.done = False
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        buf = b""
        B = STREAM_BOUNDARY
        try:
            while True:
                c = self.resp.read1(65536)
                if not c:
                    break
                buf += c
                while True:  # complete parts: headers, body, and the next delimiter
                    i = buf.find(B + b"\r\n")
                    h_end = buf.find(b"\r\n\r\n", i) if i >= 0 else -1
                    nxt = buf.find(b"\r\n" + B, h_end + 4) if h_end >= 0 else -1
                    if nxt < 0:
                        break
                    hd = {}
                    for line in buf[i + len(B) + 2:h_end].decode("latin-1").split("\r\n"):
                        if ":" in line:
                            k, v = line.split(":", 1)
                            hd[k.strip().lower()] = v.strip()
                    with self.lock:
                        self.parts.append((time.time(), hd, buf[h_end + 4:nxt]))
                    buf = buf[nxt + 2:]
        except Exception:
            pass
        self.done = True

    def snapshot(self):
        with self.lock:
            return list(self.parts)

    def wait(self, pred, timeout):
        """The parts once pred(parts) holds, or when timeout seconds have passed."""
        t0 = time.time()
        while time.time() - t0 < timeout:
            ps = self.snapshot()
            if pred(ps):
                return ps
            time.sleep(0.02)
        return self.snapshot()

    def close(self):
        # shut the socket first: a plain close waits for the reading thread's read1, which
        # returns only with the next part (a keep-alive comes every 5 s)
        try:
            self.conn.sock.shutdown(socket.SHUT_RDWR)
        except (OSError, AttributeError):
            pass
        self.conn.close()


def png_decode(data):
    """(width, height, channels, rows as bytes) of an 8-bit non-interlaced PNG; raises on bad data."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + chunk) & 0xffffffff != crc:
            raise ValueError("bad CRC in " + kind.decode("latin-1"))
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat.append(chunk)
        elif kind == b"IEND":
            break
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or interlace or ctype not in (2, 6):
        raise ValueError("unsupported PNG layout")
    ch = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * ch
    if len(raw) != h * (stride + 1):
        raise ValueError("PNG data size mismatch")
    out = bytearray(h * stride)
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
                line[i] = (line[i] + ((a + b) >> 1)) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
            elif f != 0:
                raise ValueError("bad PNG filter")
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return w, h, ch, bytes(out)


def jpeg_size(data):
    """(width, height) from a baseline/progressive JPEG; raises unless SOI..SOF..EOI are there."""
    if data[:2] != b"\xff\xd8" or data[-2:] != b"\xff\xd9":
        raise ValueError("not a complete JPEG")
    pos = 2
    while pos + 4 <= len(data):
        if data[pos] != 0xFF:
            raise ValueError("bad JPEG marker")
        marker = data[pos + 1]
        n = struct.unpack(">H", data[pos + 2:pos + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2):
            h, w = struct.unpack(">HH", data[pos + 5:pos + 9])
            return w, h
        pos += 2 + n
    raise ValueError("no SOF in JPEG")


def exr_header(data):
    """{name: (type, raw bytes)} of a single-part EXR header; raises on bad data."""
    if struct.unpack("<I", data[:4])[0] != 20000630:
        raise ValueError("not an OpenEXR file")
    pos, attrs = 8, {}
    while True:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode("latin-1")
        if not name:
            return attrs
        tend = data.index(b"\0", end + 1)
        typ = data[end + 1:tend].decode("latin-1")
        size = struct.unpack("<i", data[tend + 1:tend + 5])[0]
        attrs[name] = (typ, data[tend + 5:tend + 5 + size])
        pos = tend + 5 + size


def exr_channels(attrs):
    raw = attrs["channels"][1]
    names, pos = [], 0
    while raw[pos:pos + 1] not in (b"\0", b""):
        end = raw.index(b"\0", pos)
        names.append(raw[pos:end].decode())
        pos = end + 1 + 16
    return names


def exr_size(attrs):
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"][1])
    return x1 - x0 + 1, y1 - y0 + 1


class Checks:
    """A tiny assert harness matching tests/common/nc_test.h's closing line."""

    def __init__(self):
        self.passed = self.failed = 0
        self.cur = []

    def check(self, cond, msg):
        if not cond:
            self.cur.append(msg)
            sys.stderr.write("check failed: %s\n" % msg)
        return cond

    def run(self, fn, *args):
        self.cur = []
        try:
            fn(*args)
        except Skip:
            raise
        except Exception as e:  # a test that raises has failed, with its reason
            import traceback
            traceback.print_exc()
            self.cur.append("raised %r" % e)
        if self.cur:
            self.failed += 1
            sys.stderr.write("FAIL %s\n" % fn.__name__)
        else:
            self.passed += 1
            sys.stderr.write("ok   %s\n" % fn.__name__)

    def finish(self):
        print("%d passed, %d failed" % (self.passed, self.failed))
        return 1 if self.failed else 0


WEBTEST = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "web", "test")


def run_viewer(binary, script, env=None, timeout=90):
    """Start a server and run the node browser test clients/web/test/SCRIPT against it; returns its
    exit status (SKIP without a Vulkan device). A hung run is ended by SIGTERM to node, on which the
    driver closes the browser it launched, then SIGKILL to node's process group; the server's log
    is printed whenever the run fails."""
    try:
        s = Server(binary).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    node = subprocess.Popen(["node", os.path.join(WEBTEST, script), s.url], cwd=WEBTEST,
                            env=dict(os.environ, **(env or {})), start_new_session=True)
    try:
        rc = node.wait(timeout=timeout)
    except BaseException:
        node.terminate()
        try:
            node.wait(10)
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(node.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        node.wait()
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    if rc != 0:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
    s.stop()
    return rc


def main(argv):
    if "--" not in argv or len(argv) < 4:
        sys.stderr.write(__doc__)
        return 2
    sep = argv.index("--")
    binary, server_args, cmd = argv[1], argv[2:sep], argv[sep + 1:]
    try:
        s = Server(binary, *server_args).start()
    except Skip as e:
        sys.stderr.write("skip: %s\n" % e)
        return SKIP
    env = dict(os.environ, NOCTURNE_URL=s.url, NOCTURNE_PID=str(s.proc.pid))
    try:
        rc = subprocess.call(cmd, env=env)
    except BaseException:
        s.kill()
        raise
    # After a failed test the server may hold an answer that will never come (a lost frame):
    # it is given a few seconds, not the full minute, so the failure is reported promptly.
    try:
        s.stop(timeout=60 if rc == 0 else 5)
    except AssertionError as e:
        sys.stderr.write("%s\n" % e)
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv))
