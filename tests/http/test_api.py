#!/usr/bin/env python3
"""test_api.py — every endpoint of ../../shared/API.md against a real `nocturne serve` with the
real renderer: frames by GET and POST, content negotiation, ETag/304, Server-Timing passes, EXR
captures, scene/effects/openapi/metrics/viewer, the session flow with merge patch and streams,
CORS, the bearer token, slow-header clients and the connection timeout.
usage: test_api.py NOCTURNE_BIN"""
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))
from nocturne import iter_parts  # noqa: E402
from harness import Checks, Server, Skip, SKIP, exr_channels, exr_header, exr_size, jpeg_size, png_decode  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
T = Checks()
S = None  # the shared server


def get(path, headers=None):
    return S.request("GET", path, headers=headers)


def t_livez_readyz():
    st, h, b = get("/livez")
    T.check(st == 200, "livez %d" % st)
    st, h, b = get("/readyz")
    T.check(st == 200, "readyz %d" % st)
    doc = json.loads(b)
    T.check(doc.get("status") == "ready" and doc.get("device"), "readyz body %r" % doc)
    T.check(h.get("x-request-id"), "X-Request-Id on every answer")


def t_frame_png():
    st, h, b = get("/v1/frame?width=64&height=48&preset=closeup")
    T.check(st == 200, "frame status %d %r" % (st, b[:200]))
    T.check(h.get("content-type") == "image/png", "content-type %r" % h.get("content-type"))
    w, hh, ch, px = png_decode(b)
    T.check((w, hh) == (64, 48), "png size %dx%d" % (w, hh))
    T.check(len(set(px)) > 4, "the frame is not a flat colour")
    T.check(h.get("etag", "").startswith('"') and h["etag"].endswith('"'), "strong ETag %r" % h.get("etag"))
    T.check(h.get("cache-control"), "Cache-Control present")
    T.check(h.get("x-nocturne-device"), "X-Nocturne-Device present")
    timing = [e.strip().split(";")[0] for e in h.get("server-timing", "").split(",")]
    T.check("queue" in timing and "encode" in timing, "Server-Timing has queue and encode: %r" % timing)
    passes = [n for n in timing if n not in ("queue", "encode", "gpu", "render")]
    T.check(len(passes) >= 1, "Server-Timing lists the render passes: %r" % timing)
    for e in h.get("server-timing", "").split(","):
        T.check(";dur=" in e, "Server-Timing entry with dur: %r" % e)
    # determinism: same request, same bytes and ETag
    st2, h2, b2 = get("/v1/frame?width=64&height=48&preset=closeup")
    T.check(st2 == 200 and b2 == b and h2.get("etag") == h.get("etag"), "same request gives the same bytes/ETag")


def t_unsupported_view():
    # a valid view the renderer cannot produce: 422 naming `view`, and the server goes on
    for q, word in (("view=sss", "sss"), ("view=edges&effects=-msaa", "msaa")):
        st, h, b = get("/v1/frame?width=32&height=32&" + q)
        T.check(st == 422, "%s: status %d" % (q, st))
        doc = json.loads(b)
        names = [p["name"] for p in doc.get("invalid_params", [])]
        T.check(names == ["view"], "%s: invalid_params %r" % (q, names))
        T.check(word in doc.get("detail", ""), "%s: detail %r" % (q, doc.get("detail")))
    st, _, _ = get("/v1/frame?width=32&height=32&view=depth")
    T.check(st == 200, "a supported view still renders: %d" % st)


def implemented(name):
    _, _, b = get("/v1/effects")
    return any(e["name"] == name and e.get("implemented") for e in json.loads(b)["effects"])


def t_frame_differs_with_params():
    _, h1, b1 = get("/v1/frame?width=64&height=48&ev100=8")
    _, h2, b2 = get("/v1/frame?width=64&height=48&ev100=12")
    T.check(h1.get("etag") != h2.get("etag"), "different params -> different ETag")
    T.check(b1 != b2, "different exposure -> different pixels")
    # The renderer implements depth of field: a renderer that stopped listing it fails here
    # rather than passing with the focus check left out.
    T.check(implemented("dof"), "/v1/effects lists dof as implemented")
    _, h1, b1 = get("/v1/frame?width=64&height=48&focus=0.5&fstop=1.4")
    _, h2, b2 = get("/v1/frame?width=64&height=48&focus=8&fstop=1.4")
    T.check(b1 != b2, "different focus -> different pixels (dof)")


def t_bokeh_rotation():
    # the rotation is part of the canonical params: its own ETag, the same for the same angle
    # however it is spelled or sent, the default's for 0; bad values name the parameter
    q = "/v1/frame?width=64&height=48&fstop=1.4&focus=0.5"
    _, h0, _ = get(q)
    _, hz, _ = get(q + "&bokeh_rotation=0")
    _, h30, b30 = get(q + "&bokeh_rotation=30")
    _, h30b, b30b = get(q + "&bokeh_rotation=3e1")
    T.check(hz.get("etag") == h0.get("etag"), "bokeh_rotation=0 shares the default's ETag")
    T.check(h30.get("etag") not in (None, h0.get("etag")), "bokeh_rotation=30 has its own ETag")
    T.check(h30b.get("etag") == h30.get("etag") and b30b == b30, "30 and 3e1: same ETag and bytes")
    body = {"width": 64, "height": 48, "lens": {"f_stop": 1.4, "focus_distance": 0.5, "bokeh_rotation": 30}}
    st, hp, _ = S.request("POST", "/v1/frame", body=body)
    T.check(st == 200 and hp.get("etag") == h30.get("etag"), "POST lens.bokeh_rotation shares the GET ETag (%d)" % st)
    for bad in ("361", "-1", "nan"):
        st, h, b = get("/v1/frame?width=32&height=32&bokeh_rotation=" + bad)
        names = [p["name"] for p in json.loads(b).get("invalid_params", [])] if b else []
        T.check(st == 400 and h.get("content-type") == "application/problem+json" and names == ["bokeh_rotation"],
                "bokeh_rotation=%s: %d %r" % (bad, st, names))
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 48, "height": 32})
    sid = json.loads(b)["id"]
    patch = {"Content-Type": "application/merge-patch+json"}
    st, h, b = S.request("PATCH", "/v1/sessions/" + sid, body=json.dumps({"lens": {"bokeh_rotation": 22.5}}).encode(),
                         headers=patch)
    doc = json.loads(b)
    T.check(st == 200 and doc["params"]["lens"]["bokeh_rotation"] == 22.5, "PATCH lens.bokeh_rotation %d %r" % (st, doc))
    st, h, b = S.request("PATCH", "/v1/sessions/" + sid, body=json.dumps({"lens": {"bokeh_rotation": "22.5"}}).encode(),
                         headers=patch)
    names = [p["name"] for p in json.loads(b).get("invalid_params", [])]
    T.check(st == 422 and names == ["lens.bokeh_rotation"], "PATCH with a string: %d %r" % (st, names))
    S.request("DELETE", "/v1/sessions/" + sid)


def t_etag_304():
    st, h, b = get("/v1/frame?width=32&height=32&seed=7")
    et = h.get("etag")
    rendered = metric("nocturne_frames_rendered_total")
    st, h2, b2 = get("/v1/frame?width=32&height=32&seed=7", {"If-None-Match": et})
    T.check(st == 304 and b2 == b"", "If-None-Match -> 304 without body (%d)" % st)
    T.check(h2.get("etag") == et, "304 carries the ETag")
    T.check(metric("nocturne_frames_rendered_total") == rendered, "304 rendered nothing")
    st, _, _ = get("/v1/frame?width=32&height=32&seed=7", {"If-None-Match": '"0000000000000000", ' + et})
    T.check(st == 304, "ETag in a list matches (%d)" % st)
    st, _, _ = get("/v1/frame?width=32&height=32&seed=7", {"If-None-Match": '"0000000000000000"'})
    T.check(st == 200, "another ETag renders (%d)" % st)


def metric(name, labels=None):
    _, _, b = get("/metrics")
    total = 0.0
    for line in b.decode().splitlines():
        if line.startswith(name + " ") or line.startswith(name + "{"):
            if labels and labels not in line:
                continue
            total += float(line.rsplit(" ", 1)[1])
    return total


def t_negotiation():
    st, h, b = get("/v1/frame?width=32&height=32", {"Accept": "image/jpeg"})
    T.check(st == 200 and h.get("content-type") == "image/jpeg", "Accept: image/jpeg -> jpeg (%d %r)" % (st, h.get("content-type")))
    T.check(jpeg_size(b) == (32, 32), "jpeg size")
    st, h, b = get("/v1/frame?width=32&height=32", {"Accept": "image/webp, image/png;q=0.5, */*;q=0.1"})
    T.check(st == 200 and h.get("content-type") == "image/png", "q-values pick png (%r)" % h.get("content-type"))
    st, h, b = get("/v1/frame?width=32&height=32&format=jpeg&quality=50")
    T.check(st == 200 and h.get("content-type") == "image/jpeg", "format=jpeg")
    st, h, b = get("/v1/frame?width=32&height=32&format=jpeg", {"Accept": "image/png"})
    T.check(st == 406, "format=jpeg with Accept: image/png -> 406 (%d)" % st)
    st, h, b = get("/v1/frame?width=32&height=32", {"Accept": "text/html"})
    T.check(st == 406 and h.get("content-type") == "application/problem+json", "Accept text/html -> 406 (%d)" % st)


def t_frame_post():
    body = {"width": 48, "height": 32, "lens": {"focus_distance": 1.5, "f_stop": 2}, "output": {"format": "jpeg"}}
    st, h, b = S.request("POST", "/v1/frame", body=body)
    T.check(st == 200 and h.get("content-type") == "image/jpeg", "POST frame (%d %r)" % (st, b[:200]))
    T.check(jpeg_size(b) == (48, 32), "POST jpeg size")
    # the same parameters by query give the same ETag (canonical form)
    _, hq, _ = get("/v1/frame?width=48&height=32&focus=1.5&fstop=2&format=jpeg")
    T.check(hq.get("etag") == h.get("etag"), "POST and GET of the same params share the ETag")


def t_exr_capture():
    st, h, b = get("/v1/frame?width=32&height=24&format=exr&exr_compression=zip")
    T.check(st == 200 and h.get("content-type") == "image/x-exr", "exr status %d %r" % (st, b[:200]))
    attrs = exr_header(b)
    T.check(exr_size(attrs) == (32, 24), "exr dataWindow %r" % (exr_size(attrs),))
    ch = exr_channels(attrs)
    for want in ("R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "coc.Y"):
        T.check(want in ch, "exr channel %s in %r" % (want, ch))
    for want in ("focus", "aperture", "worldToCamera", "worldToNDC", "capDate", "nocturne:params", "nocturne:build"):
        T.check(want in attrs, "exr attribute %s" % want)
    if "nocturne:params" in attrs:
        params = attrs["nocturne:params"][1].decode()
        T.check("width=32" in params and "format=exr" in params, "nocturne:params is canonical: %r" % params)
    st, h, b = get("/v1/frame?width=32&height=24&format=exr&layers=rgba,z&exr_compression=none")
    T.check(st == 200, "exr layers subset %d %r" % (st, b[:200]))
    if st == 200:
        ch = exr_channels(exr_header(b))
        T.check(sorted(ch) == sorted(["R", "G", "B", "A", "Z"]), "layers=rgba,z gives %r" % ch)


def t_scene_effects_openapi():
    st, h, b = get("/v1/scene")
    T.check(st == 200 and h.get("content-type") == "application/json", "scene %d" % st)
    doc = json.loads(b)
    T.check("closeup" in json.dumps(doc), "scene lists the closeup preset")
    st, h, b = get("/v1/scene?scene=calibration")
    T.check(st == 200, "calibration scene %d" % st)
    st, h, b = get("/v1/effects")
    eff = json.loads(b)["effects"]
    names = [e["name"] for e in eff]
    for n in ("tessellation", "hair", "msaa", "sss", "shadows", "ibl", "planar_reflections", "billboard_reflections",
              "reflection_shadows", "wet", "rain", "dof", "tonemap"):
        T.check(n in names, "effect %s listed" % n)
    T.check(all(isinstance(e.get("default"), bool) and e.get("description") for e in eff), "effects have default/description")
    st, h, b = get("/openapi.json")
    doc = json.loads(b)
    T.check(st == 200 and str(doc.get("openapi", "")).startswith("3.1"), "openapi 3.1")
    T.check("/v1/frame" in doc.get("paths", {}), "openapi documents /v1/frame")
    st, h, b = get("/")
    T.check(st == 200 and h.get("content-type", "").startswith("text/html") and b"<img" in b, "viewer page")


def t_metrics():
    get("/v1/frame?width=16&height=16&seed=99")
    st, h, b = get("/metrics")
    T.check(st == 200 and h.get("content-type", "").startswith("text/plain"), "metrics %d" % st)
    text = b.decode()
    for name in ("nocturne_render_seconds_bucket", "nocturne_encode_seconds_bucket", "nocturne_queue_wait_seconds_bucket",
                 "nocturne_pass_gpu_seconds_sum", "nocturne_frames_total", "nocturne_queue_depth", "nocturne_sessions",
                 "nocturne_streams", "nocturne_http_requests_total"):
        T.check(name in text, "metric %s" % name)


def read_parts(path, n, timeout=60):
    """Read n JPEG parts from a stream; returns the list of bytes (raw socket, so the test sees
    exactly what a browser sees)."""
    import http.client
    c = http.client.HTTPConnection("127.0.0.1", S.port, timeout=timeout)
    c.request("GET", path)
    r = c.getresponse()
    T.check(r.status == 200, "stream status %d" % r.status)
    ct = r.getheader("Content-Type", "")
    T.check(ct.startswith("multipart/x-mixed-replace") and "boundary=" in ct, "stream content-type %r" % ct)
    it = iter_parts(r, ct.split("boundary=", 1)[1].encode())
    parts = []
    for p in it:
        parts.append(p)
        if len(parts) >= n:
            break
    return c, it, parts


def t_sessions():
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 64, "height": 36, "lens": {"focus_distance": 1.0}})
    T.check(st == 201, "create %d %r" % (st, b[:200]))
    doc = json.loads(b)
    sid = doc["id"]
    T.check(h.get("location") == "/v1/sessions/" + sid, "Location %r" % h.get("location"))
    T.check(doc.get("version") == 1, "version 1")
    st, h, b = get("/v1/sessions/" + sid)
    doc = json.loads(b)
    T.check(st == 200 and doc["params"]["width"] == 64 and doc["params"]["lens"]["focus_distance"] == 1.0, "get %r" % doc)
    st, h, f1 = get("/v1/sessions/%s/frame" % sid)
    T.check(st == 200 and png_decode(f1)[:2] == (64, 36), "session frame")
    et1 = h.get("etag")
    st, h, _ = get("/v1/sessions/%s/frame" % sid, {"If-None-Match": et1})
    T.check(st == 304, "session frame 304 (%d)" % st)
    st, h, b = S.request("PATCH", "/v1/sessions/" + sid, body=json.dumps({"lens": {"focus_distance": 6.0, "f_stop": 1.4}, "exposure": {"ev100": 7}}).encode(),
                         headers={"Content-Type": "application/merge-patch+json"})
    doc = json.loads(b)
    T.check(st == 200 and doc["version"] == 2 and doc["params"]["lens"]["focus_distance"] == 6.0, "patch %d %r" % (st, doc))
    T.check(doc["params"]["width"] == 64, "patch keeps the other params")
    st, h, f2 = get("/v1/sessions/%s/frame" % sid, {"If-None-Match": et1})
    T.check(st == 200 and h.get("etag") != et1, "after patch the old ETag renders anew (%d)" % st)
    T.check(f2 != f1, "after patch the frame changed")
    st, h, j = get("/v1/sessions/%s/frame?format=jpeg" % sid)
    T.check(st == 200 and h.get("content-type") == "image/jpeg" and jpeg_size(j) == (64, 36), "session frame any format")
    # stream: one part now, a new part after a patch
    c, r, parts = read_parts("/v1/sessions/%s/stream" % sid, 1)
    T.check(len(parts) == 1 and jpeg_size(parts[0]) == (64, 36), "first stream part")
    S.request("PATCH", "/v1/sessions/" + sid, body={"lens": {"focus_distance": 0.4}, "exposure": {"ev100": 11}})
    more = [next(r, None)]
    more = [m for m in more if m]
    T.check(len(more) == 1 and more[0] != parts[0], "a patch produces a new, different stream part")
    c.close()
    st, h, b = S.request("DELETE", "/v1/sessions/" + sid)
    T.check(st == 204 and b == b"", "delete %d" % st)
    st, h, b = get("/v1/sessions/" + sid)
    T.check(st == 404 and json.loads(b)["status"] == 404, "deleted session is gone (%d)" % st)


def t_stream_animate():
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 32, "height": 32, "animate": True, "fps": 10})
    sid = json.loads(b)["id"]
    t0 = time.time()
    c, r, parts = read_parts("/v1/sessions/%s/stream" % sid, 4)
    dt = time.time() - t0
    T.check(len(parts) == 4, "4 animated parts (%d)" % len(parts))
    T.check(all(jpeg_size(p) == (32, 32) for p in parts), "animated parts decode")
    T.check(dt > 0.25, "parts are paced by fps (%.2fs for 4 at 10 fps)" % dt)
    c.close()
    # deleting the session ends its stream
    c, it, parts = read_parts("/v1/sessions/%s/stream" % sid, 1)
    S.request("DELETE", "/v1/sessions/" + sid)
    t0 = time.time()
    rest = list(it)  # ends when the server ends the stream
    T.check(time.time() - t0 < 15 and len(rest) < 200, "the stream ends when its session is deleted")
    c.close()


def t_stream_nobody_reads():
    """A stream whose reader stops reading costs at most a couple of renders, never stalls others."""
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 96, "height": 64, "animate": True, "fps": 30})
    sid = json.loads(b)["id"]
    s = socket.create_connection(("127.0.0.1", S.port))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(("GET /v1/sessions/%s/stream HTTP/1.1\r\nHost: x\r\n\r\n" % sid).encode())
    time.sleep(3.0)
    r0 = metric("nocturne_frames_rendered_total")
    time.sleep(2.0)
    r1 = metric("nocturne_frames_rendered_total")
    t0 = time.time()
    st, _, _ = get("/v1/frame?width=16&height=16&seed=5")
    T.check(st == 200 and time.time() - t0 < 30, "other clients are served while a stream is stalled")
    T.check(r1 - r0 <= 3, "a stalled stream stops rendering (%d frames in 2 s at 30 fps)" % (r1 - r0))
    s.close()
    S.request("DELETE", "/v1/sessions/" + sid)


def t_cors_off():
    st, h, _ = get("/livez", {"Origin": "http://example.test"})
    T.check("access-control-allow-origin" not in h, "no CORS headers without --allow-origin")


def t_cors_and_token():
    with Server(BIN, "--token", "s3cret", "--allow-origin", "http://viewer.test") as s2:
        st, h, b = s2.request("GET", "/v1/effects")
        T.check(st == 401 and json.loads(b)["invalid_params"][0]["name"] == "Authorization", "no token -> 401 (%d)" % st)
        st, h, b = s2.request("GET", "/v1/effects", headers={"Authorization": "Bearer wrong!"})
        T.check(st == 401, "wrong token -> 401")
        st, h, b = s2.request("GET", "/v1/effects", headers={"Authorization": "Bearer s3cre"})
        T.check(st == 401, "prefix of the token -> 401")
        st, h, b = s2.request("GET", "/livez")
        T.check(st == 200, "livez needs no token")
        st, h, b = s2.request("GET", "/readyz")
        doc = json.loads(b) if st == 200 else {}
        T.check(st == 200 and doc.get("status") == "ready", "readyz needs no token (%d)" % st)
        T.check("device" not in doc and "build" not in doc,
                "readyz without the token names no device or build (%r)" % doc)
        st, h, b = s2.request("GET", "/v1/effects", headers={"Authorization": "Bearer s3cret", "Origin": "http://viewer.test"})
        T.check(st == 200 and h.get("access-control-allow-origin") == "http://viewer.test", "CORS for a listed origin")
        st, h, b = s2.request("GET", "/v1/effects", headers={"Authorization": "Bearer s3cret", "Origin": "http://evil.test"})
        T.check(st == 200 and "access-control-allow-origin" not in h, "no CORS for other origins")
        st, h, b = s2.request("OPTIONS", "/v1/sessions", headers={"Origin": "http://viewer.test",
                                                                 "Access-Control-Request-Method": "PATCH"})
        T.check(st == 204 and "PATCH" in h.get("access-control-allow-methods", ""), "preflight (%d)" % st)
        st, h, b = s2.request("GET", "/?token=s3cret")
        T.check(st == 200 and "nocturne_token=" in h.get("set-cookie", ""), "viewer sets the token cookie")
        st, h, b = s2.request("GET", "/v1/effects", headers={"Cookie": "nocturne_token=s3cret"})
        T.check(st == 200, "the viewer cookie authorizes")
        st, h, b = s2.request("GET", "/v1/frame?width=16&height=16", headers={"Authorization": "Bearer s3cret"})
        T.check(st == 200, "frame with token")


def t_slow_headers_timeout():
    with Server(BIN, "--timeout", "2", "--max-connections", "8") as s3:
        socks = []
        for _ in range(6):  # slow-header clients that never finish their request
            k = socket.create_connection(("127.0.0.1", s3.port))
            k.sendall(b"GET /v1/frame?width=16&height=16 HTTP/1.1\r\nHost: x\r\n")
            socks.append(k)
        t0 = time.time()
        closed = 0
        for k in socks:
            k.settimeout(10)
            try:
                if k.recv(1) == b"":
                    closed += 1
            except (socket.timeout, ConnectionResetError):
                closed += 1 if not isinstance(sys.exc_info()[1], socket.timeout) else 0
            k.close()
        T.check(closed == 6, "slow-header clients are dropped by the timeout (%d of 6)" % closed)
        T.check(time.time() - t0 < 9, "within the timeout")
        st, _, _ = s3.request("GET", "/readyz")
        T.check(st == 200, "server still serves after slow clients")


def t_sigterm_finishes_inflight():
    """SIGTERM while frames are queued: each accepted frame is answered in full, the streams end,
    new work is refused, and the process exits 0 (Server.stop checks the status)."""
    import threading
    s4 = Server(BIN).start()
    results = []
    lock = threading.Lock()

    def one(i):
        st, h, b = s4.request("GET", "/v1/frame?width=96&height=64&seed=%d" % i)
        with lock:
            results.append((st, b))

    st, _, b = s4.request("POST", "/v1/sessions", body={"width": 32, "height": 32})
    sid = json.loads(b)["id"]
    import http.client
    sc = http.client.HTTPConnection("127.0.0.1", s4.port, timeout=60)
    sc.request("GET", "/v1/sessions/%s/stream" % sid)
    sr = sc.getresponse()
    ths = [threading.Thread(target=one, args=(i,)) for i in range(6)]
    for t in ths:
        t.start()
    time.sleep(0.3)
    s4.stop()  # SIGTERM; requires exit status 0
    for t in ths:
        t.join(60)
    ok = [r for r in results if r[0] == 200]
    T.check(len(results) == 6, "every in-flight request was answered (%d of 6)" % len(results))
    T.check(all(r[0] in (200, 503) for r in results), "answers are 200 or 503: %r" % [r[0] for r in results])
    T.check(all(png_decode(b)[:2] == (96, 64) for _, b in ok), "the finished frames are complete")
    T.check(len(ok) >= 1, "accepted frames finish during shutdown (%d)" % len(ok))
    rest = sr.read()  # the stream ended with the server
    T.check(isinstance(rest, bytes), "the stream ended")
    sc.close()


def main():
    global S
    try:
        S = Server(BIN).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        for fn in (t_livez_readyz, t_frame_png, t_frame_differs_with_params, t_bokeh_rotation, t_etag_304,
                   t_negotiation, t_frame_post, t_exr_capture, t_scene_effects_openapi, t_metrics, t_sessions,
                   t_stream_animate, t_stream_nobody_reads, t_cors_off, t_unsupported_view):
            T.run(fn)
        T.check(S.alive(), "server alive after the endpoint tests")
        T.run(t_cors_and_token)
        T.run(t_slow_headers_timeout)
        T.run(t_sigterm_finishes_inflight)
        S.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + S.log() + "\n")
        S.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
