#!/usr/bin/env python3
"""test_faults.py — whose fault an error is, over HTTP, with faults injected into the real
renderer (renderer/rn_fault.h; the server arms NOCTURNE_FAULT after its startup test render and
NOCTURNE_FAULT_OPEN before it creates the renderer).

- A frame graph that does not compile (graph:1) is the server's fault: 500 "Internal error",
  application/problem+json carrying the request id (the X-Request-Id of the answer), logged at
  error level with that id; never a 422. The next frame renders (200).
- A fence wait that times out (fence:1) is a hung device: 503 with Retry-After at once, and every
  later frame 503 with Retry-After too, answered at once (no render thread stuck on it); /readyz
  503, /livez 200.
- Scene textures that cannot be built (textures:1-6: the street's at creation, at the startup's
  /v1/scene cache, the calibration and mirror scenes' there, the startup test render, the first
  request: each tries them again) give a frame without them: 200 with X-Nocturne-Effects-Missing
  naming wet, textures and ibl (no reflection probes are built from stand-ins), no ETag,
  Cache-Control no-store; the next request builds them and gets the full frame
  with its ETag (a different image), and If-None-Match with that ETag answers 304.
usage: test_faults.py NOCTURNE_BIN"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
FRAME = "/v1/frame?width=64&height=48"
C = Checks()


def server(**env):
    e = dict(os.environ)
    e.pop("NOCTURNE_TOKEN", None)
    e.update(env)
    return Server(BIN, env=e).start()


def test_internal_error():
    with server(NOCTURNE_FAULT="graph:1") as s:
        st, h, body = s.request("GET", FRAME)
        C.check(st == 500, "graph compile failure: %d, want 500" % st)
        C.check(h.get("content-type") == "application/problem+json", "type %r" % h.get("content-type"))
        doc = json.loads(body or b"{}")
        rid = h.get("x-request-id", "")
        C.check(doc.get("title") == "Internal error", "title %r" % doc.get("title"))
        C.check(doc.get("status") == 500, "status member %r" % doc.get("status"))
        C.check(rid and doc.get("request_id") == rid, "request_id %r, X-Request-Id %r" %
                (doc.get("request_id"), rid))
        C.check(rid in doc.get("detail", ""), "detail %r does not name the request id" % doc.get("detail"))
        C.check(not doc.get("invalid_params"), "blames parameters: %r" % doc.get("invalid_params"))
        time.sleep(0.2)
        C.check(any(rid in ln and "error" in ln for ln in s.lines), "no error log line with %s" % rid)
        st, h, _ = s.request("GET", FRAME)
        C.check(st == 200 and h.get("etag"), "the frame after: %d" % st)


def test_hung_device():
    with server(NOCTURNE_FAULT="fence:1") as s:
        for i in range(3):
            t0 = time.time()
            st, h, _ = s.request("GET", FRAME + "&seed=%d" % i, timeout=30)
            C.check(st == 503, "hung frame %d: %d, want 503" % (i, st))
            C.check(h.get("retry-after"), "hung frame %d: no Retry-After" % i)
            C.check(time.time() - t0 < 10, "hung frame %d took %.1f s" % (i, time.time() - t0))
        st, _, _ = s.request("GET", "/readyz")
        C.check(st == 503, "/readyz after device loss: %d" % st)
        st, _, _ = s.request("GET", "/livez")
        C.check(st == 200, "/livez after device loss: %d" % st)


def test_missing_textures():
    with server(NOCTURNE_FAULT_OPEN="textures:1-6") as s:
        st, h, degraded = s.request("GET", FRAME)
        C.check(st == 200 and h.get("content-type") == "image/png", "degraded frame: %d" % st)
        missing = [m.strip() for m in h.get("x-nocturne-effects-missing", "").split(",")]
        C.check("wet" in missing and "textures" in missing and "ibl" in missing,
                "X-Nocturne-Effects-Missing %r" % h.get("x-nocturne-effects-missing"))
        C.check("etag" not in h, "degraded frame sent with the ETag %r" % h.get("etag"))
        C.check(h.get("cache-control") == "no-store", "Cache-Control %r" % h.get("cache-control"))
        st, h, full = s.request("GET", FRAME)
        C.check(st == 200 and "x-nocturne-effects-missing" not in h and h.get("etag"),
                "the next frame: %d, missing %r, etag %r" % (st, h.get("x-nocturne-effects-missing"),
                                                              h.get("etag")))
        C.check(full != degraded, "the full frame is the degraded one")
        st, _, _ = s.request("GET", FRAME, headers={"If-None-Match": h.get("etag", "")})
        C.check(st == 304, "If-None-Match with the full frame's ETag: %d" % st)


def main():
    try:
        C.run(test_internal_error)
        C.run(test_hung_device)
        C.run(test_missing_textures)
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    return C.finish()


if __name__ == "__main__":
    sys.exit(main())
