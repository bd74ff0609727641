#!/usr/bin/env python3
"""test_bad_requests.py — more than 40 bad requests against a real server (with --token): bad
numbers, NaN/inf, out-of-range sizes, unknown names, malformed JSON, wrong types, an oversized
body, wrong methods, unknown sessions, bad Accept, a missing token. Each must get the right status
and an application/problem+json body whose invalid_params name the culprit (and the request id).
Afterwards /readyz is 200 and a frame is byte-identical to the one rendered before them.
usage: test_bad_requests.py NOCTURNE_BIN"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP, png_decode  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
TOKEN = "bad-requests-token"
AUTH = {"Authorization": "Bearer " + TOKEN}

LONG = "a" * 300
QUERY_CASES = [  # (query, status, parameter named)
    ("width=abc", 400, "width"),
    ("width=15", 400, "width"),
    ("width=4097", 400, "width"),
    ("height=0", 400, "height"),
    ("width=4096&height=4096", 400, "width"),
    ("width=64.5", 400, "width"),
    ("focus=nan", 400, "focus"),
    ("focus=inf", 400, "focus"),
    ("focus=0.01", 400, "focus"),
    ("fstop=0.5", 400, "fstop"),
    ("fstop=100", 400, "fstop"),
    ("fov=200", 400, "fov"),
    ("fov=abc", 400, "fov"),
    ("focal_length=2", 400, "focal_length"),
    ("bokeh=square", 400, "bokeh"),
    ("bokeh=blades:2", 400, "bokeh"),
    ("bokeh=blades:17", 400, "bokeh"),
    ("ev100=99", 400, "ev100"),
    ("ev100=autox", 400, "ev100"),
    ("effects=%2Bnosuch", 400, "effects"),
    ("scene=forest", 400, "scene"),
    ("preset=nosuch", 400, "preset"),
    ("cam_pos=1,2", 400, "cam_pos"),
    ("cam_pos=1,2,nan", 400, "cam_pos"),
    ("cam_pos=0,0,0&cam_target=0,0,0", 400, "cam_target"),
    ("time=-1", 400, "time"),
    ("time=1e9", 400, "time"),
    ("seed=-1", 400, "seed"),
    ("seed=4294967296", 400, "seed"),
    ("accumulate=0", 400, "accumulate"),
    ("accumulate=257", 400, "accumulate"),
    ("view=xray", 400, "view"),
    ("format=gif", 400, "format"),
    ("quality=0", 400, "quality"),
    ("quality=101", 400, "quality"),
    ("nosuch=1", 400, "nosuch"),
    ("width=64&width=64", 400, "width"),
    ("exr_compression=lzma", 400, "exr_compression"),
    ("layers=rgba,foo", 400, "layers"),
    ("fps=0", 400, "fps"),
    ("animate=maybe", 400, "animate"),
    ("width=%zz", 400, "width"),
    ("preset=" + LONG, 400, "preset"),
]

JSON_CASES = [  # (body bytes, content type, status, name)
    (b'{"width":', "application/json", 400, "body"),
    (b'[1,2]', "application/json", 400, "body"),
    (b'', "application/json", 400, "body"),
    (b'{"width":"64"}', "application/json", 422, "width"),
    (b'{"lens":{"focus_distance":-1}}', "application/json", 422, "lens.focus_distance"),
    (b'{"lens":{"f_stop":1e999}}', "application/json", 422, "lens.f_stop"),
    (b'{"foo":1}', "application/json", 422, "foo"),
    (b'{"effects":{"dof":"yes"}}', "application/json", 422, "effects.dof"),
    (b'{"camera":{"position":[0,0]}}', "application/json", 422, "camera.position"),
    (b'{"width":64}', "text/plain", 415, "Content-Type"),
]


def main():
    T = Checks()
    try:
        s = Server(BIN, "--token", TOKEN).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    count = [0]

    def expect(method, path, status, name, body=None, headers=None, allow=None):
        h = dict(AUTH)
        h.update(headers or {})
        st, rh, b = s.request(method, path, body=body, headers=h)
        count[0] += 1
        what = "%s %s" % (method, path[:80])
        if not T.check(st == status, "%s: status %d, want %d (%r)" % (what, st, status, b[:200])):
            return None
        T.check(rh.get("content-type") == "application/problem+json", "%s: problem+json (%r)" % (what, rh.get("content-type")))
        try:
            doc = json.loads(b)
        except ValueError:
            T.check(False, "%s: body is JSON" % what)
            return None
        T.check(doc.get("status") == status and doc.get("title") and "type" in doc, "%s: RFC 9457 fields %r" % (what, doc))
        T.check(doc.get("request_id") == rh.get("x-request-id"), "%s: request id in body and header" % what)
        names = [p.get("name") for p in doc.get("invalid_params", [])]
        if name is not None:
            T.check(name in names, "%s: invalid_params name %r, got %r" % (what, name, names))
        if allow:
            T.check(rh.get("allow") == allow, "%s: Allow %r" % (what, rh.get("allow")))
        return doc

    def t_all():
        ref_st, _, ref = s.request("GET", "/v1/frame?width=48&height=32&focus=2", headers=AUTH)
        T.check(ref_st == 200, "reference frame")
        for q, st, name in QUERY_CASES:
            expect("GET", "/v1/frame?" + q, st, name)
        for body, ct, st, name in JSON_CASES:
            expect("POST", "/v1/frame", st, name, body=body, headers={"Content-Type": ct})
        big = b'{"seed":1,"pad":"' + b"x" * (70 * 1024) + b'"}'
        expect("POST", "/v1/frame", 413, "body", body=big, headers={"Content-Type": "application/json"})
        expect("PUT", "/v1/frame", 405, "method", allow="GET, HEAD, POST")
        expect("DELETE", "/v1/effects", 405, "method", allow="GET, HEAD")
        expect("GET", "/v1/sessions", 405, "method", allow="POST")
        expect("GET", "/v1/nosuch", 404, "path")
        expect("GET", "/v1/sessions/doesnotexist", 404, "id")
        expect("PATCH", "/v1/sessions/doesnotexist", 404, "id", body=b"{}", headers={"Content-Type": "application/json"})
        expect("DELETE", "/v1/sessions/doesnotexist", 404, "id")
        expect("GET", "/v1/sessions/deadbeef/frame", 404, "id")
        expect("GET", "/v1/sessions/deadbeef/stream", 404, "id")
        expect("GET", "/v1/frame?width=32&height=32", 406, "Accept", headers={"Accept": "text/plain"})
        expect("GET", "/v1/frame?width=32&height=32&format=exr", 406, "Accept", headers={"Accept": "image/png"})
        expect("GET", "/v1/scene?scene=nope", 400, "scene")
        expect("GET", "/v1/scene?camera=1", 400, "camera")
        expect("POST", "/v1/sessions", 400, "body", body=b"{nope", headers={"Content-Type": "application/json"})
        expect("POST", "/v1/sessions", 422, "lens.f_stop", body=b'{"lens":{"f_stop":0.1}}',
               headers={"Content-Type": "application/json"})
        # a real session: bad patches leave it untouched
        st, _, b = s.request("POST", "/v1/sessions", body={"width": 32, "height": 32}, headers=AUTH)
        sid = json.loads(b)["id"]
        expect("PATCH", "/v1/sessions/" + sid, 422, "lens.f_stop", body=b'{"lens":{"f_stop":200}}',
               headers={"Content-Type": "application/merge-patch+json"})
        expect("PATCH", "/v1/sessions/" + sid, 400, "body", body=b'{"lens":', headers={"Content-Type": "application/merge-patch+json"})
        expect("PATCH", "/v1/sessions/" + sid, 415, "Content-Type", body=b"{}", headers={"Content-Type": "text/plain"})
        expect("GET", "/v1/sessions/%s/frame?width=2" % sid, 400, "width")
        expect("GET", "/v1/sessions/%s/stream?fstop=0" % sid, 400, "fstop")
        expect("POST", "/v1/sessions/" + sid, 405, "method", allow="GET, HEAD, PATCH, DELETE")
        st, _, b = s.request("GET", "/v1/sessions/" + sid, headers=AUTH)
        T.check(json.loads(b)["version"] == 1, "failed patches did not bump the version")
        # missing and wrong tokens
        for path in ("/v1/frame?width=16&height=16", "/readyz", "/metrics", "/v1/sessions/" + sid):
            st, rh, b = s.request("GET", path)
            count[0] += 1
            T.check(st == 401 and "Authorization" in [p["name"] for p in json.loads(b)["invalid_params"]],
                    "missing token on %s -> 401 naming Authorization (%d)" % (path, st))
        st, rh, b = s.request("GET", "/v1/effects", headers={"Authorization": "Bearer nope"})
        count[0] += 1
        T.check(st == 401 and rh.get("www-authenticate", "").startswith("Bearer"), "wrong token -> 401 with WWW-Authenticate")
        T.check(count[0] >= 40, "at least 40 bad requests (%d)" % count[0])
        sys.stderr.write("%d bad requests sent\n" % count[0])
        # the server is unharmed
        st, _, _ = s.request("GET", "/readyz", headers=AUTH)
        T.check(st == 200, "readyz 200 after the bad requests (%d)" % st)
        st, _, after = s.request("GET", "/v1/frame?width=48&height=32&focus=2", headers=AUTH)
        T.check(st == 200 and after == ref, "a frame is still correct (byte-identical to before)")
        T.check(png_decode(after)[:2] == (48, 32), "and decodes at the asked size")
        _, _, m = s.request("GET", "/metrics", headers=AUTH)
        T.check(b'status="500"' not in m, "no 500 among them")

    try:
        T.run(t_all)
        s.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
