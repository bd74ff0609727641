#!/usr/bin/env python3
"""test_queue.py — the render queue under heavy requests, over HTTP against the real renderer
(issue 14, defects 1, 7 and 8). Sizes are small (320x180 with many sub-frames, about 40 ms each
here) so each case runs in seconds; bounds are generous for 2 shared cores.

- Shutdown: SIGTERM while a long render runs and another waits: both clients get a 503
  problem+json answer, and the process exits 0, all within a few seconds (not after the renders);
  again with no grace for the cancelled frames (NOCTURNE_SHUTDOWN_GRACE_MS=0), so that shutdown
  answers the waiting clients itself before it stops libmicrohttpd.
- Cancellation: clients that hang up on a running and a queued heavy frame cost the next client
  nothing: its small frame answers at once, and the log says the frames were cancelled.
- Cost bound: `--max-cost` answers 422 problem+json naming width, height (and accumulate when
  above 1); a frame within the bound renders; a bad `--max-cost` is a usage error.
- Fairness: a small frame submitted behind several heavy ones waits for the running one only,
  and the heavy ones all still render (no starvation).
usage: test_queue.py NOCTURNE_BIN"""
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
HEAVY = "/v1/frame?width=320&height=180&accumulate=256&seed=%d"  # about 10 s here
SMALL = "/v1/frame?width=64&height=48"
C = Checks()


def request_async(s, path, out, key, timeout=120):
    """Run s.request in a thread; out[key] = (status, headers, body, seconds) or the exception."""
    def run():
        t0 = time.time()
        try:
            st, h, body = s.request("GET", path, timeout=timeout)
            out[key] = (st, h, body, time.time() - t0)
        except Exception as e:  # noqa: a dropped answer is what the test looks for
            out[key] = (None, {}, repr(e).encode(), time.time() - t0)
    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def drop_after(s, path, seconds):
    """Send a request, then hang up without reading the answer."""
    sk = socket.create_connection(("127.0.0.1", s.port))
    sk.sendall(("GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n" % path).encode())
    time.sleep(seconds)
    sk.close()


def test_sigterm_during_long_render(grace_ms=None):
    env = dict(os.environ)
    env.pop("NOCTURNE_TOKEN", None)
    if grace_ms is not None:  # no time for cancelled frames to answer: shutdown answers them
        env["NOCTURNE_SHUTDOWN_GRACE_MS"] = str(grace_ms)
    s = Server(BIN, env=env).start()
    try:
        out = {}
        threads = [request_async(s, HEAVY % 1, out, "running")]
        time.sleep(0.3)
        threads.append(request_async(s, HEAVY % 2, out, "queued"))
        time.sleep(1.2)
        t0 = time.time()
        s.proc.send_signal(signal.SIGTERM)
        try:
            rc = s.proc.wait(20)
        except subprocess.TimeoutExpired:
            rc = None
        dt = time.time() - t0
        for t in threads:
            t.join(5)
        print("SIGTERM to exit: %.2f s (exit %r)" % (dt, rc))
        C.check(rc == 0, "exit status %r after SIGTERM, want 0" % rc)
        C.check(dt < 6.0, "exit took %.1f s after SIGTERM with a long render running" % dt)
        for k in ("running", "queued"):
            st, h, body, _ = out.get(k, (None, {}, b"no answer", 0))
            C.check(st == 503, "%s frame at shutdown: %r %r, want 503" % (k, st, body[:120]))
            if st == 503:
                C.check(h.get("content-type") == "application/problem+json",
                        "%s: type %r" % (k, h.get("content-type")))
                C.check(h.get("retry-after"), "%s: no Retry-After" % k)
        if grace_ms is not None:
            C.check(any("answered 503 at shutdown" in ln for ln in s.lines),
                    "shutdown did not answer the waiting clients itself")
        if C.cur:
            print(s.log())
    finally:
        s.kill()


def test_dropped_heavy_request_is_cancelled():
    with Server(BIN) as s:
        drop_after(s, HEAVY % 3, 0.8)      # running when it is dropped
        sk = socket.create_connection(("127.0.0.1", s.port))  # one more, queued, dropped too
        sk.sendall(("GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n" % (HEAVY % 4)).encode())
        drop_after(s, HEAVY % 5, 0.2)
        sk.close()
        time.sleep(0.3)  # the watcher looks every 100 ms
        t0 = time.time()
        st, _, _ = s.request("GET", SMALL)
        dt = time.time() - t0
        print("next client's wait after dropped heavy requests: %.2f s" % dt)
        C.check(st == 200, "next frame: %d" % st)
        C.check(dt < 3.0, "the next client waited %.1f s behind frames nobody waits for" % dt)
        time.sleep(0.3)
        n = sum(1 for ln in s.lines if "client hung up: frame cancelled" in ln)
        C.check(n == 3, "%d frames logged as cancelled for a hung-up client, want 3" % n)


def test_max_cost():
    with Server(BIN, "--max-cost", "100000") as s:
        st, h, body = s.request("GET", "/v1/frame?width=320&height=180&accumulate=2")
        C.check(st == 422, "over the cost bound: %d, want 422" % st)
        C.check(h.get("content-type") == "application/problem+json", "type %r" % h.get("content-type"))
        doc = json.loads(body or b"{}")
        names = sorted(p.get("name") for p in doc.get("invalid_params", []))
        C.check(names == ["accumulate", "height", "width"], "invalid_params %r" % names)
        C.check("--max-cost" in doc.get("detail", ""), "detail %r" % doc.get("detail"))
        st, _, body = s.request("GET", "/v1/frame?width=400&height=300")
        names = sorted(p.get("name") for p in json.loads(body or b"{}").get("invalid_params", []))
        C.check(st == 422 and names == ["height", "width"], "one sub-frame over: %d %r" % (st, names))
        st, _, _ = s.request("GET", "/v1/frame?width=320&height=180")
        C.check(st == 200, "within the bound: %d" % st)
        st, _, _ = s.request("POST", "/v1/frame", body={"width": 320, "height": 180, "accumulate": 4})
        C.check(st == 422, "POST over the bound: %d, want 422" % st)
        st, _, body = s.request("POST", "/v1/sessions", body={"width": 320, "height": 180,
                                                              "accumulate": 4})
        C.check(st == 422, "a session over the bound: %d, want 422" % st)
    with Server(BIN) as s:  # the default admits a 1080p frame with 16 sub-frames, not 17
        st, _, body = s.request("GET", "/v1/frame?width=1920&height=1080&accumulate=17")
        C.check(st == 422, "1920x1080x17 under the default bound: %d, want 422" % st)
    r = subprocess.run([BIN, "serve", "--port", "0", "--max-cost", "-5"], capture_output=True,
                       timeout=30)
    C.check(r.returncode == 2 and b"--max-cost" in r.stderr, "--max-cost -5: exit %d %r" %
            (r.returncode, r.stderr[-200:]))


def test_small_frame_not_starved():
    with Server(BIN) as s:
        out = {}
        heavy = "/v1/frame?width=320&height=180&accumulate=40&seed=%d"  # about 1.7 s each
        threads = []
        for i in range(3):
            threads.append(request_async(s, heavy % (10 + i), out, "heavy%d" % i))
            time.sleep(0.15)
        threads.append(request_async(s, SMALL, out, "small"))
        for t in threads:
            t.join(120)
        small = out.get("small", (None, {}, b"", 0))
        print("small frame behind 3 heavy ones: %.2f s" % small[3])
        C.check(small[0] == 200, "small frame: %r" % (small[0],))
        for i in range(3):
            C.check(out.get("heavy%d" % i, (None,))[0] == 200, "heavy %d: %r (starved?)" %
                    (i, out.get("heavy%d" % i, (None,))[0]))
        # which frames did the render thread take before the small one: its queue time says
        timing = small[1].get("server-timing", "")
        q = [float(x.split("=")[1]) for x in timing.split(", ") if x.startswith("queue;dur=")]
        heavy_ms = [float(x.split("=")[1]) for k in ("heavy0", "heavy1", "heavy2")
                    for x in out.get(k, (0, {}))[1].get("server-timing", "").split(", ")
                    if x.startswith("render;dur=")]
        one = max(heavy_ms) if heavy_ms else 0
        C.check(q and one and q[0] < 1.5 * one,
                "small frame queued %.0f ms behind heavy frames of %.0f ms each: it waited for more "
                "than the running one" % (q[0] if q else -1, one))


def main():
    try:
        C.run(test_max_cost)
        C.run(test_dropped_heavy_request_is_cancelled)
        C.run(test_small_frame_not_starved)
        C.run(test_sigterm_during_long_render)
        C.run(test_sigterm_during_long_render, 0)
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    return C.finish()


if __name__ == "__main__":
    sys.exit(main())
