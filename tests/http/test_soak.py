#!/usr/bin/env python3
"""test_soak.py — 10,000 mixed requests against one server, its RSS sampled throughout (issue 14):
tiny frames (32x18 and a few other small sizes) as PNG, JPEG and EXR, GET and POSTed, with the
presets, views, effects, lens and time varied; sessions created, patched, rendered and deleted;
/readyz, /livez, /v1/effects, /v1/scene; and answers that must be 4xx (out-of-range and unknown
parameters, bad JSON, unknown paths and sessions). CLIENTS threads each keep one connection
alive (a new one when the server closes it).

Every answer is checked against what its request asked (status, and the image format's magic
for frames). A warm-up of WARMUP requests meets every kind first; the RSS sampled right after
it is the start, and the RSS right after the last request (taken the same way, before the
idle trim's 2 s) must be within 10% of it; the peak sampled is printed. Then /readyz is 200
and the server stops cleanly. About 50 s on 2 cores here.
usage: test_soak.py NOCTURNE_BIN [REQUESTS]"""
import http.client
import json
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
TOTAL = int(sys.argv[2]) if len(sys.argv) > 2 else 10000
WARMUP = 1000
CLIENTS = 6
LIMIT_S = 240  # the whole run; a wedged server fails here instead of at ctest's timeout
C = Checks()

PNG, JPEG, EXR = b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"\x76\x2f\x31\x01"
SIZES = [(32, 18), (32, 18), (32, 18), (48, 27), (16, 16), (64, 36)]
VIEWS = ["final", "final", "final", "depth", "normal", "albedo"]


class Client:
    def __init__(self, port, rng):
        self.port, self.rng = port, rng
        self.conn = None
        self.sessions = []  # ids this client created and has not deleted
        self.counts = {}
        self.errors = []

    def req(self, method, path, body=None, headers=None):
        h = dict(headers or {})
        if isinstance(body, (dict, list)):
            body = json.dumps(body).encode()
            h["Content-Type"] = "application/json"
        for attempt in range(2):  # once more on a fresh connection if the server closed this one
            if self.conn is None:
                self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
            try:
                self.conn.request(method, path, body=body, headers=h)
                r = self.conn.getresponse()
                data = r.read()
                if r.getheader("connection", "").lower() == "close":
                    self.conn.close()
                    self.conn = None
                return r.status, {k.lower(): v for k, v in r.getheaders()}, data
            except (http.client.HTTPException, ConnectionError, OSError):
                self.conn.close()
                self.conn = None
                if attempt:
                    raise

    def expect(self, kind, got, want, what=""):
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if got not in (want if isinstance(want, tuple) else (want,)):
            self.errors.append("%s: %r, want %r %s" % (kind, got, want, what))
            return False
        return True

    def frame_query(self):
        w, h = self.rng.choice(SIZES)
        q = "width=%d&height=%d&preset=%s&view=%s&fov=%d&time=%.2f&seed=%d" % (
            w, h, self.rng.choice(self.presets), self.rng.choice(VIEWS),
            self.rng.randint(20, 90), self.rng.random() * 10, self.rng.randint(0, 3))
        if self.rng.random() < 0.3:
            q += "&effects=" + self.rng.choice(["-dof", "-shadows,-dof", "none", "all", "-msaa"])
        if self.rng.random() < 0.3:
            q += "&fstop=%.1f" % self.rng.uniform(1, 16)
        return q

    def check_image(self, kind, st, h, body, magic):
        if self.expect(kind, st, 200, body[:200] if st != 200 else ""):
            if not body.startswith(magic):
                self.errors.append("%s: not the format asked (%r)" % (kind, body[:8]))

    def one(self):
        x = self.rng.random()
        if x < 0.16:
            st, h, b = self.req("GET", "/v1/frame?format=png&" + self.frame_query())
            self.check_image("png", st, h, b, PNG)
        elif x < 0.23:
            st, h, b = self.req("GET", "/v1/frame?format=jpeg&quality=%d&%s" % (
                self.rng.randint(10, 95), self.frame_query()))
            self.check_image("jpeg", st, h, b, JPEG)
        elif x < 0.29:
            st, h, b = self.req("GET", "/v1/frame?format=exr&" + self.frame_query())
            self.check_image("exr", st, h, b, EXR)
        elif x < 0.33:
            w, hh = self.rng.choice(SIZES)
            body = {"width": w, "height": hh, "camera": {"preset": self.rng.choice(self.presets)},
                    "lens": {"f_stop": self.rng.choice([2.0, 4.0, 8.0])},
                    "output": {"format": "png"}}
            st, h, b = self.req("POST", "/v1/frame", body)
            self.check_image("post", st, h, b, PNG)
        elif x < 0.45:
            self.session_step()
        elif x < 0.62:
            st, _, _ = self.req("GET", "/readyz")
            self.expect("readyz", st, 200)
        elif x < 0.70:
            st, _, _ = self.req("GET", "/livez")
            self.expect("livez", st, 200)
        elif x < 0.78:
            st, _, b = self.req("GET", "/v1/effects")
            self.expect("effects", st, 200)
        elif x < 0.82:
            st, _, b = self.req("GET", "/v1/scene")
            self.expect("scene", st, 200)
        else:
            self.bad_request()

    def session_step(self):
        y = self.rng.random()
        if not self.sessions or (y < 0.25 and len(self.sessions) < 4):
            w, h = self.rng.choice(SIZES)
            st, hd, b = self.req("POST", "/v1/sessions", {"width": w, "height": h})
            if self.expect("session-create", st, 201, b[:200]):
                self.sessions.append(json.loads(b)["id"])
            return
        sid = self.rng.choice(self.sessions)
        if y < 0.5:
            st, _, b = self.req("PATCH", "/v1/sessions/" + sid,
                                {"camera": {"fov": self.rng.randint(20, 90)},
                                 "time": round(self.rng.random() * 5, 2)},
                                {"Content-Type": "application/merge-patch+json"})
            self.expect("session-patch", st, 200, b[:200])
        elif y < 0.8:
            st, h, b = self.req("GET", "/v1/sessions/%s/frame" % sid)
            self.check_image("session-frame", st, h, b, PNG)
        elif y < 0.9:
            st, _, b = self.req("GET", "/v1/sessions/" + sid)
            self.expect("session-get", st, 200, b[:200])
        else:
            st, _, _ = self.req("DELETE", "/v1/sessions/" + sid)
            if self.expect("session-delete", st, 204):
                self.sessions.remove(sid)

    def bad_request(self):
        y = self.rng.randint(0, 6)
        if y == 0:
            st, _, _ = self.req("GET", "/v1/frame?width=5&height=18")
            self.expect("4xx-range", st, (400, 422))
        elif y == 1:
            st, _, _ = self.req("GET", "/v1/frame?width=32&height=18&bogus=1")
            self.expect("4xx-unknown", st, (400, 422))
        elif y == 2:
            st, _, _ = self.req("POST", "/v1/frame", b"{not json", {"Content-Type": "application/json"})
            self.expect("4xx-json", st, 400)
        elif y == 3:
            st, _, _ = self.req("GET", "/v1/nothing-here")
            self.expect("4xx-path", st, 404)
        elif y == 4:
            st, _, _ = self.req("GET", "/v1/sessions/%032x" % self.rng.getrandbits(128))
            self.expect("4xx-session", st, 404)
        elif y == 5:
            st, _, _ = self.req("GET", "/v1/frame?width=32&height=18&preset=no-such-camera")
            self.expect("4xx-preset", st, (400, 422))
        else:
            st, _, _ = self.req("GET", "/v1/frame?width=32&height=18&format=gif")
            self.expect("4xx-format", st, (400, 406, 415, 422))

    def close(self):
        for sid in list(self.sessions):
            st, _, _ = self.req("DELETE", "/v1/sessions/" + sid)
            self.expect("session-delete", st, 204)
        self.sessions = []
        if self.conn:
            self.conn.close()


def run_phase(clients, n, deadline):
    """n requests spread over the clients, each on its own thread."""
    left = [n]
    lock = threading.Lock()

    def work(c):
        while time.time() < deadline:
            with lock:
                if left[0] <= 0:
                    return
                left[0] -= 1
            try:
                c.one()
            except Exception as e:  # a lost answer or a dropped connection
                c.errors.append("raised %r" % e)
                if len(c.errors) > 50:
                    return
    ts = [threading.Thread(target=work, args=(c,)) for c in clients]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return n - max(left[0], 0)


def test_soak():
    e = dict(os.environ)
    e.pop("NOCTURNE_TOKEN", None)
    with Server(BIN, env=e) as s:
        st, _, b = s.request("GET", "/v1/scene")
        presets = [p["name"] for p in json.loads(b).get("presets", [])] or ["closeup"]
        clients = []
        for i in range(CLIENTS):
            c = Client(s.port, random.Random(1400 + i))
            c.presets = presets
            clients.append(c)
        peak = [0]
        stop = threading.Event()

        def sample():
            while not stop.is_set():
                peak[0] = max(peak[0], s.rss_kb())
                stop.wait(0.5)
        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        t0 = time.time()
        deadline = t0 + LIMIT_S
        done = run_phase(clients, WARMUP, deadline)
        start = s.rss_kb()
        t1 = time.time()
        done += run_phase(clients, TOTAL - WARMUP, deadline)
        end = s.rss_kb()
        t2 = time.time()
        stop.set()
        for c in clients:
            c.close()
        counts = {}
        errors = []
        for c in clients:
            for k, v in c.counts.items():
                counts[k] = counts.get(k, 0) + v
            errors += c.errors
        print("%d requests in %.1f s (warm-up %.1f s, %.0f/s): %s" % (
            done, t2 - t0, t1 - t0, done / max(t2 - t0, 1e-3),
            ", ".join("%s %d" % kv for kv in sorted(counts.items()))))
        print("RSS: %.1f MB after warm-up, %.1f MB at the end (%+.1f%%), peak %.1f MB" % (
            start / 1024.0, end / 1024.0, 100.0 * (end - start) / start, peak[0] / 1024.0))
        C.check(done == TOTAL, "%d of %d requests made within %d s" % (done, TOTAL, LIMIT_S))
        C.check(not errors, "%d wrong answers, first: %s" % (len(errors), errors[:5]))
        C.check(abs(end - start) <= 0.10 * start,
                "RSS %.1f MB at the end, %.1f MB after warm-up: more than 10%% apart" %
                (end / 1024.0, start / 1024.0))
        st, _, _ = s.request("GET", "/readyz")
        C.check(st == 200, "/readyz after the soak: %d" % st)
        print("the server's log: %d lines, last: %s" % (len(s.lines), s.lines[-1:] or ""))


def main():
    try:
        C.run(test_soak)
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    return C.finish()


if __name__ == "__main__":
    sys.exit(main())
