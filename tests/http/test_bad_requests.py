#!/usr/bin/env python3
"""test_bad_requests.py — more than 40 bad requests against a real server (with --token): bad
numbers, NaN/inf, out-of-range sizes, unknown names, malformed JSON, wrong types, an oversized
body, wrong methods, unknown sessions, bad Accept, a missing token. Each must get the right status
and an application/problem+json body whose invalid_params name the culprit (and the request id).

Then every parameter api/api_params.c accepts (RANGES below: the range rows of API.md and the
ones the README adds, limits as in api/api_limits.h) at both ends of its range and one step past
each end (the next double for numbers, +-1 for integers, an unlisted name for names): the ends
are accepted in the query (GET /v1/frame, rendered at 16x16 and checked to be an image of the
asked size and format) and in JSON (POST /v1/frame rendered the same way, and POST
/v1/sessions); one past is 400 naming the query parameter, and 422 naming the JSON member for
POST /v1/frame and for a PATCH of a session, whose version must stay 1. Ends too costly to
render (256 sub-frames, 8,388,608 pixels, a camera 1.8e308 m away) are validated without a
render: the query with If-None-Match: * answers 304 only once the parameters validated, and a
session create validates the JSON.

Then the contract, ../shared/API.md (a missing one fails): each name of its frame-parameter table
has a RANGES row with API.md's JSON member and range ends, or is in NOT_IMPLEMENTED / COMPARE_ONLY
and refused by name (400 in the query, 422 in JSON for POST /v1/frame and /v1/sessions); each
view of its view row is rendered by a RANGES row, or refused by the renderer (422 naming view and
the view) or by the parser (400 / 422 naming view); each of its effect names is in EFFECT_NAMES or
refused by name. The README's parameter list must have RANGES rows too.

Afterwards /readyz is 200 and a frame is byte-identical to the one rendered before any of them
(the range table's requests included).
usage: test_bad_requests.py NOCTURNE_BIN"""
import json
import math
import os
import re
import struct
import sys
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP, exr_header, exr_size, jpeg_size, png_decode  # noqa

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


class Raw(str):
    """A JSON value written as it stands (1e999, which json.dumps cannot write)."""


def below(v):
    return v - 1 if isinstance(v, int) else math.nextafter(v, -math.inf)


def above(v):
    return v + 1 if isinstance(v, int) else math.nextafter(v, math.inf)


# The contract: ../shared/API.md from the repository root (CI keeps a copy of shared/ beside the
# clone; tools/mutate.sh links it beside its scratch copy). t_contract requires every name of its
# frame-parameter table, of its view row and of its effect list to have a RANGES row (below) or to
# sit in one of these lists, where each is asserted to be refused by name: the day one is
# implemented, its refusal check fails and asks for its RANGES rows.
API_MD = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                       "..", "shared", "API.md"))
# API.md parameters the server does not implement: a value inside API.md's range for each, so the
# refusal is of the name (400 naming it in the query; 422 naming its JSON member or the member's
# unknown section in JSON)
NOT_IMPLEMENTED = {"focus_point": [0.5, 0.5], "wetness": 1.0}
# /v1/compare's parameter: never a frame parameter, so /v1/frame refuses it the same way
COMPARE_ONLY = {"tolerance": "abs:0.01"}
# views the parser lists but the renderer answers 422 naming view, with the view in the reason
VIEWS_NOT_RENDERED = ("sss",)
# API.md views the parser does not list: 400 naming view (422 naming output.view in JSON)
VIEWS_NOT_IMPLEMENTED = ("hair", "tessellation")
# API.md effects /v1/effects does not list (not even as implemented: false): 400 naming effects
EFFECTS_NOT_IMPLEMENTED = ("fog",)

BIG = 1.7976931348623157e308  # the largest finite double
# One row per parameter: (query name, JSON member, accepted values, rejected values, extra query
# and JSON members for the accepted renders, validate-only). Numeric rows list the two ends, then
# one past each; name rows the first and last listed name (or all), then unlisted ones.
RANGES = [
    ("width", "width", [16, 4096], [15, 4097], {"height": 16}, False),
    ("height", "height", [16, 4096], [15, 4097], {"width": 16}, False),
    ("scene", "scene", ["street", "calibration", "mirror"], ["forest", "Street"], {}, False),
    ("preset", "camera.preset", ["closeup", "street", "puddle", "overview"], ["nosuch", ""], {},
     False),
    ("cam_pos", "camera.position", [[-BIG, 0, 0], [BIG, 0, 0]],
     [Raw("[-1e999,0,0]"), Raw("[1e999,0,0]")], {}, True),
    ("cam_target", "camera.target", [[-BIG, 0, 0], [BIG, 0, 0]],
     [Raw("[0,-1e999,0]"), Raw("[0,0,1e999]")], {}, True),
    ("fov", "camera.fov", [5.0, 120.0], [below(5.0), above(120.0)], {}, False),
    ("focus", "lens.focus_distance", [0.05, 10000.0], [below(0.05), above(10000.0)], {}, False),
    ("fstop", "lens.f_stop", [0.7, 64.0], [below(0.7), above(64.0)], {}, False),
    ("focal_length", "lens.focal_length_mm", [4.0, 600.0], [below(4.0), above(600.0)], {}, False),
    ("bokeh", "lens.bokeh", ["blades:3", "blades:16", "circle", "hexagon", "octagon"],
     ["blades:2", "blades:17", "square"], {}, False),
    ("bokeh_rotation", "lens.bokeh_rotation", [0.0, 360.0], [below(0.0), above(360.0)], {}, False),
    ("ev100", "exposure.ev100", [-10.0, 20.0, "auto"], [below(-10.0), above(20.0), "manual"], {},
     False),
    ("effects", "effects", ["all", "none"], ["+nosuch"], {}, False),
    ("time", "time", [0.0, 86400.0], [below(0.0), above(86400.0)], {}, False),
    ("seed", "seed", [0, 4294967295], [-1, 4294967296], {}, False),
    ("accumulate", "accumulate", [1, 256], [0, 257], {}, True),
    ("view", "output.view", ["final", "albedo", "normal", "depth", "edges", "coc", "shadow",
                             "reflections", "distance_field", "reflection_shadows"],
     ["xray", "Final"], {}, False),
    # sss validates but the renderer answers 422 (not implemented): not rendered
    ("view", "output.view", list(VIEWS_NOT_RENDERED), [], {}, True),
    ("format", "output.format", ["png", "jpeg", "exr"], ["gif"], {}, False),
    ("quality", "output.quality", [1, 100], [0, 101], {"format": "jpeg"}, False),
    ("exr_compression", "output.exr_compression", ["zip", "none", "piz", "rle", "zips"], ["lzma"],
     {"format": "exr"}, False),
    ("layers", "output.layers", [["rgba"], ["coc"], ["rgba", "z", "n", "albedo", "coc"]],
     [["rgba", "foo"], []], {"format": "exr"}, False),
    ("animate", "animate", [False, True], ["maybe"], {}, False),
    ("fps", "fps", [1, 60], [0, 61], {}, False),
    ("refine", "stream.refine", [1, 256], [0, 257], {}, False),
    ("min_scale", "stream.min_scale", [0.25, 1.0], [below(0.25), above(1.0)], {}, False),
]
# effects is an object of booleans in JSON: its rows there
EFFECT_NAMES = ("tessellation", "hair", "msaa", "sss", "shadows", "ibl", "planar_reflections",
                "billboard_reflections", "reflection_shadows", "wet", "rain", "dof", "tonemap")
EFFECTS_JSON = ([{"dof": False}, {n: False for n in EFFECT_NAMES}, {n: True for n in EFFECT_NAMES}],
                [{"nosuch": True}, {"dof": "yes"}])
# width x height at the pixel limit (8,388,608) and one row past it
PIXELS_OK = {"width": 4096, "height": 2048}
PIXELS_BAD = {"width": 4096, "height": 2049}


def qval(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, Raw):
        return v.strip("[]")
    if isinstance(v, list):
        return ",".join(qval(x) for x in v)
    if isinstance(v, float):
        return repr(v)
    return str(v)


def query(params):
    return "&".join("%s=%s" % (k, urllib.parse.quote(qval(v), safe=",:"))
                    for k, v in params.items())


def nest(members):
    """{dotted name: value} -> (JSON bytes) with Raw values written as they stand."""
    doc, raws = {}, {}
    for name, v in members.items():
        if isinstance(v, Raw):
            raws["__raw%d__" % len(raws)] = str(v)
            v = "__raw%d__" % (len(raws) - 1)
        d = doc
        parts = name.split(".")
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = v
    text = json.dumps(doc)
    for k, r in raws.items():
        text = text.replace('"%s"' % k, r)
    return text.encode()


JSON_NAMES = {"width": "width", "height": "height", "format": "output.format"}
# rendered before every bad request and again after them all: must come back byte-identical
REF_PATH = "/v1/frame?width=48&height=32&focus=2"


def image_size(ctype, body):
    if ctype == "image/png":
        if body[:8] != b"\x89PNG\r\n\x1a\n":
            raise ValueError("not a PNG")
        return struct.unpack(">II", body[16:24])
    if ctype == "image/jpeg":
        return jpeg_size(body)
    if ctype == "image/x-exr":
        return exr_size(exr_header(body))
    raise ValueError("content type %r" % ctype)


def api_contract(text):
    """API.md's "Frame parameters" section -> ({query name: (JSON name, range cell)}, the view
    row's names, the effect names)."""
    sec = text[text.index("## Frame parameters"):]
    sec = sec[:sec.index("\n## ")]
    params, views = {}, []
    for line in sec.splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) != 7 or not cells[1].startswith("`"):
            continue  # not a table row, or the header or rule row
        qnames = re.findall(r"`([a-z_0-9]+)`", cells[1])
        jnames = re.findall(r"`([a-z_0-9.]+)`", cells[2])
        for i, q in enumerate(qnames):
            params[q] = (jnames[min(i, len(jnames) - 1)], cells[5])
        if qnames == ["view"]:
            views = re.findall(r"`([a-z_]+)`", cells[3])
    fx = sec[sec.index("Effect names:"):]
    effects = re.findall(r"`([a-z_]+)`", fx[:re.search(r"and\s+any\s+further", fx).start()])
    return params, views, effects


def api_range(cell):
    """(low, high) of a range cell ("16..4096 each, ...", "-10..20 or `auto`", "uint32")."""
    if cell == "uint32":
        return 0, 4294967295
    m = re.match(r"(-?[0-9.]+)\.\.(-?[0-9.]+)", cell)
    return (float(m.group(1)), float(m.group(2))) if m else None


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
        T.check(rh.get("content-type") == "application/problem+json",
                "%s: problem+json (%r)" % (what, rh.get("content-type")))
        try:
            doc = json.loads(b)
        except ValueError:
            T.check(False, "%s: body is JSON" % what)
            return None
        T.check(doc.get("status") == status and doc.get("title") and "type" in doc,
                "%s: RFC 9457 fields %r" % (what, doc))
        T.check(doc.get("request_id") == rh.get("x-request-id"),
                "%s: request id in body and header" % what)
        names = [p.get("name") for p in doc.get("invalid_params", [])]
        if name is not None:
            T.check(name in names, "%s: invalid_params name %r, got %r" % (what, name, names))
        if allow:
            T.check(rh.get("allow") == allow, "%s: Allow %r" % (what, rh.get("allow")))
        return doc

    ref = []

    def t_reference():
        """The frame t_unharmed compares with, rendered before any bad request is sent."""
        st, _, b = s.request("GET", REF_PATH, headers=AUTH)
        if T.check(st == 200, "reference frame: status %d %r" % (st, b[:200])):
            ref.append(b)

    def t_all():
        start = count[0]
        for q, st, name in QUERY_CASES:
            expect("GET", "/v1/frame?" + q, st, name)
        for body, ct, st, name in JSON_CASES:
            expect("POST", "/v1/frame", st, name, body=body, headers={"Content-Type": ct})
        big = b'{"seed":1,"pad":"' + b"x" * (70 * 1024) + b'"}'
        expect("POST", "/v1/frame", 413, "body", body=big,
               headers={"Content-Type": "application/json"})
        expect("PUT", "/v1/frame", 405, "method", allow="GET, HEAD, POST")
        expect("DELETE", "/v1/effects", 405, "method", allow="GET, HEAD")
        expect("GET", "/v1/sessions", 405, "method", allow="POST")
        expect("GET", "/v1/nosuch", 404, "path")
        # control bytes in the target, raw or encoded, are refused before routing (#14)
        expect("GET", "/v1/frame%00.png", 400, "target")
        expect("GET", "/livez%00xyz", 400, "target")
        expect("GET", "/v1/frame?width=32%0d%0aX-Injected:%201", 400, "target")
        expect("GET", "/v1/frame?preset=%7f", 400, "target")
        expect("GET", "/v1/frame?" + "a" * 9000, 414, "target")
        expect("GET", "/livez", 400, "headers", headers={"X-Bad": "a\x01b"})
        expect("GET", "/v1/sessions/doesnotexist", 404, "id")
        expect("PATCH", "/v1/sessions/doesnotexist", 404, "id", body=b"{}",
               headers={"Content-Type": "application/json"})
        expect("DELETE", "/v1/sessions/doesnotexist", 404, "id")
        expect("GET", "/v1/sessions/deadbeef/frame", 404, "id")
        expect("GET", "/v1/sessions/deadbeef/stream", 404, "id")
        expect("GET", "/v1/frame?width=32&height=32", 406, "Accept",
               headers={"Accept": "text/plain"})
        expect("GET", "/v1/frame?width=32&height=32&format=exr", 406, "Accept",
               headers={"Accept": "image/png"})
        expect("GET", "/v1/scene?scene=nope", 400, "scene")
        expect("GET", "/v1/scene?camera=1", 400, "camera")
        expect("POST", "/v1/sessions", 400, "body", body=b"{nope",
               headers={"Content-Type": "application/json"})
        expect("POST", "/v1/sessions", 422, "lens.f_stop", body=b'{"lens":{"f_stop":0.1}}',
               headers={"Content-Type": "application/json"})
        # a real session: bad patches leave it untouched
        st, _, b = s.request("POST", "/v1/sessions", body={"width": 32, "height": 32}, headers=AUTH)
        sid = json.loads(b)["id"]
        expect("PATCH", "/v1/sessions/" + sid, 422, "lens.f_stop", body=b'{"lens":{"f_stop":200}}',
               headers={"Content-Type": "application/merge-patch+json"})
        expect("PATCH", "/v1/sessions/" + sid, 400, "body", body=b'{"lens":',
               headers={"Content-Type": "application/merge-patch+json"})
        expect("PATCH", "/v1/sessions/" + sid, 415, "Content-Type", body=b"{}",
               headers={"Content-Type": "text/plain"})
        expect("GET", "/v1/sessions/%s/frame?width=2" % sid, 400, "width")
        expect("GET", "/v1/sessions/%s/stream?fstop=0" % sid, 400, "fstop")
        expect("POST", "/v1/sessions/" + sid, 405, "method", allow="GET, HEAD, PATCH, DELETE")
        st, _, b = s.request("GET", "/v1/sessions/" + sid, headers=AUTH)
        T.check(json.loads(b)["version"] == 1, "failed patches did not bump the version")
        # missing and wrong tokens
        for path in ("/v1/frame?width=16&height=16", "/metrics", "/v1/sessions/" + sid):
            st, rh, b = s.request("GET", path)
            count[0] += 1
            named = [p["name"] for p in json.loads(b)["invalid_params"]]
            T.check(st == 401 and "Authorization" in named,
                    "missing token on %s -> 401 naming Authorization (%d)" % (path, st))
        st, rh, b = s.request("GET", "/v1/effects", headers={"Authorization": "Bearer nope"})
        count[0] += 1
        T.check(st == 401 and rh.get("www-authenticate", "").startswith("Bearer"),
                "wrong token -> 401 with WWW-Authenticate")
        T.check(count[0] - start >= 40, "at least 40 bad requests (%d)" % (count[0] - start))
        sys.stderr.write("%d bad requests sent (%d in all)\n" % (count[0] - start, count[0]))

    def t_unharmed():
        """After every request above (t_ranges' and t_all's): the server is unharmed."""
        st, _, _ = s.request("GET", "/readyz", headers=AUTH)
        T.check(st == 200, "readyz 200 after the bad requests (%d)" % st)
        st, _, after = s.request("GET", REF_PATH, headers=AUTH)
        T.check(st == 200 and ref and after == ref[0],
                "a frame is still correct (byte-identical to the one before all %d requests)"
                % count[0])
        T.check(st == 200 and png_decode(after)[:2] == (48, 32), "and decodes at the asked size")
        _, _, m = s.request("GET", "/metrics", headers=AUTH)
        T.check(b'status="500"' not in m, "no 500 among them")

    def accepted(qs, js, extra, validate_only, what):
        """One accepted parameter set, in the query and in JSON."""
        q = dict(extra)
        q.setdefault("width", 16)
        q.setdefault("height", 16)
        q.update(qs)
        j = {JSON_NAMES.get(k, k): v for k, v in q.items() if k not in qs}
        j.update(js)
        fmt = q.get("format", "png")
        want_type = {"png": "image/png", "jpeg": "image/jpeg", "exr": "image/x-exr"}[fmt]
        size = (q["width"], q["height"])
        path = "/v1/frame?" + query(q)
        if validate_only:
            h = dict(AUTH, **{"If-None-Match": "*"})
            st, rh, b = s.request("GET", path, headers=h)
            T.check(st == 304 and rh.get("etag"), "%s: query validates (304 to If-None-Match: *), "
                    "got %d %r" % (what, st, b[:160]))
        else:
            st, rh, b = s.request("GET", path, headers=AUTH)
            ok = st == 200 and rh.get("content-type") == want_type
            T.check(ok and image_size(want_type, b) == size,
                    "%s: query renders a %dx%d %s, got %d %r %r" % (what, size[0], size[1], fmt, st,
                                                                   rh.get("content-type"),
                                                                   b[:160] if st != 200 else ""))
            st, rh, b = s.request("POST", "/v1/frame", body=nest(j),
                                  headers=dict(AUTH, **{"Content-Type": "application/json"}))
            ok = st == 200 and rh.get("content-type") == want_type
            T.check(ok and image_size(want_type, b) == size, "%s: JSON %s renders, got %d %r"
                    % (what, nest(j)[:120], st, b[:160] if st != 200 else ""))
        st, rh, b = s.request("POST", "/v1/sessions", body=nest(j),
                              headers=dict(AUTH, **{"Content-Type": "application/json"}))
        T.check(st == 201, "%s: session create with JSON %s accepted, got %d %r"
                % (what, nest(j)[:120], st, b[:160]))
        if st == 201:
            s.request("DELETE", "/v1/sessions/" + json.loads(b)["id"], headers=AUTH)
        count[1] += 1

    def rejected(qs, js, qname, jname, sid):
        """One rejected parameter set; a small size rides along (unless the set gives one), so
        that a server wrongly accepting it renders little."""
        if qs is not None:
            q = {k: 16 for k in ("width", "height") if k not in qs}
            q.update(qs)
            expect("GET", "/v1/frame?" + query(q), 400, qname)
        if js is not None:
            j = {k: 16 for k in ("width", "height") if k not in js}
            j.update(js)
            body = nest(j)
            expect("POST", "/v1/frame", 422, jname, body=body,
                   headers={"Content-Type": "application/json"})
            expect("PATCH", "/v1/sessions/" + sid, 422, jname, body=body,
                   headers={"Content-Type": "application/merge-patch+json"})
        count[2] += 1

    def t_ranges():
        st, _, b = s.request("POST", "/v1/sessions", body={"width": 16, "height": 16}, headers=AUTH)
        sid = json.loads(b)["id"]
        covered = set()
        for qname, jname, good, bad, extra, validate_only in RANGES:
            covered.add(qname)
            for v in good:
                if qname == "effects":
                    continue  # below: an object of booleans in JSON
                accepted({qname: v}, {jname: v}, extra, validate_only, "%s=%s" % (qname, qval(v)))
            for v in bad:
                # effects is an object of booleans in JSON (EFFECTS_JSON)
                rejected({qname: v}, None if qname == "effects" else {jname: v}, qname, jname, sid)
        for v in ("all", "none", "-dof,+msaa", "none,+dof"):
            accepted({"effects": v}, {}, {}, False, "effects=" + v)
        for v in EFFECTS_JSON[0]:
            accepted({}, {"effects": v}, {}, False, "JSON effects %r" % v)
        for v in EFFECTS_JSON[1]:
            name = "effects." + next(iter(v))
            rejected(None, {"effects": v}, None, name, sid)
        accepted(PIXELS_OK, {}, {}, True, "width x height at 8,388,608 pixels")
        rejected(PIXELS_BAD, PIXELS_BAD, "height", "height", sid)  # past 8,388,608 pixels: both
        rejected(PIXELS_BAD, PIXELS_BAD, "width", "width", sid)
        st, _, b = s.request("GET", "/v1/sessions/" + sid, headers=AUTH)
        T.check(json.loads(b)["version"] == 1, "no rejected PATCH changed the session")
        s.request("DELETE", "/v1/sessions/" + sid, headers=AUTH)
        sys.stderr.write("range table: %d accepted sets, %d rejected, %d parameters\n"
                         % (count[1], count[2], len(covered)))

    def refused_json(path, jname, body, what):
        """A JSON body with an unimplemented member: 422 naming the member or the unknown section
        (or top-level member) it sits in."""
        st, _, b = s.request("POST", path, body=body,
                             headers=dict(AUTH, **{"Content-Type": "application/json"}))
        count[0] += 1
        try:
            names = [p.get("name") for p in json.loads(b).get("invalid_params", [])]
        except ValueError:
            names = []
        ok = [n for n in names if n and (jname == n or jname.startswith(n + "."))]
        T.check(st == 422 and ok, "%s: POST %s %s -> 422 naming %s or a section of it, got %d %r"
                % (what, path, body[:80], jname, st, b[:200]))
        if st == 201:
            s.request("DELETE", "/v1/sessions/" + json.loads(b)["id"], headers=AUTH)
        return st == 422

    def implemented_now(what, where):
        T.check(False, "%s is accepted now: give it RANGES rows (API.md's range) and take it off %s"
                % (what, where))

    def t_contract():
        """API.md's frame-parameter table, view row and effect list against RANGES and the lists
        of unimplemented names (each of which is refused by name)."""
        if not T.check(os.path.isfile(API_MD),
                       "API.md, the contract this test checks against, is missing: expected at %s "
                       "(../shared/API.md from the repository root; CI keeps shared/ beside the "
                       "clone)" % API_MD):
            return
        with open(API_MD) as f:
            params, views, effects = api_contract(f.read())
        T.check(len(params) >= 20 and len(views) >= 8 and len(effects) >= 10,
                "API.md parsed: %d parameters, %d views, %d effects (its table changed shape?)"
                % (len(params), len(views), len(effects)))
        rows = {}
        for qname, jname, good, _, _, _ in RANGES:
            rows.setdefault(qname, (jname, []))[1].extend(good)
        # every parameter has a range row or is refused by name; no name is in both
        for q, (jname, cell) in sorted(params.items()):
            if q in rows:
                T.check(rows[q][0] == jname, "%s: RANGES JSON member %r, API.md says %r"
                        % (q, rows[q][0], jname))
                nums = [v for v in rows[q][1] if isinstance(v, (int, float))
                        and not isinstance(v, bool)]
                want = api_range(cell)
                if want and nums:
                    T.check((min(nums), max(nums)) == want, "%s: RANGES accepts %r..%r, API.md's "
                            "range is %r" % (q, min(nums), max(nums), cell))
            else:
                T.check(q in NOT_IMPLEMENTED or q in COMPARE_ONLY,
                        "API.md parameter %r has no RANGES row and is not in NOT_IMPLEMENTED" % q)
        for q in list(NOT_IMPLEMENTED) + list(COMPARE_ONLY):
            T.check(q in params and q not in rows, "%s: in NOT_IMPLEMENTED/COMPARE_ONLY but %s"
                    % (q, "has a RANGES row" if q in rows else "API.md does not list it"))
        for q, v in list(NOT_IMPLEMENTED.items()) + list(COMPARE_ONLY.items()):
            if q not in params:
                continue
            jname = params[q][0]
            body = nest({"width": 16, "height": 16, jname: v})
            if not all([expect("GET", "/v1/frame?width=16&height=16&" + query({q: v}), 400, q),
                        refused_json("/v1/frame", jname, body, q),
                        refused_json("/v1/sessions", jname, body, q)]):
                implemented_now("parameter " + q, "NOT_IMPLEMENTED" if q in NOT_IMPLEMENTED
                                else "COMPARE_ONLY (/v1/frame must still refuse it)")
        # every view: rendered (a RANGES row renders it), or refused by the renderer, or by name
        rendered = {v for r in RANGES if r[0] == "view" and not r[5] for v in r[2]}
        for v in views:
            T.check(v in rendered or v in VIEWS_NOT_RENDERED or v in VIEWS_NOT_IMPLEMENTED,
                    "API.md view %r is neither rendered by a RANGES row nor listed as unimplemented"
                    % v)
        for v in VIEWS_NOT_RENDERED:
            T.check(v in views and v not in rendered, "view %r: VIEWS_NOT_RENDERED, %s" % (
                v, "but a RANGES row renders it" if v in rendered else "API.md does not list it"))
            doc = expect("GET", "/v1/frame?width=16&height=16&view=" + v, 422, "view")
            if doc is None:
                implemented_now("view " + v, "VIEWS_NOT_RENDERED (and the validate-only row)")
            reasons = [p.get("reason", "") for p in (doc or {}).get("invalid_params", [])]
            T.check(any("'%s'" % v in r for r in reasons),
                    "view=%s: the 422's reason names the view (%r)" % (v, reasons))
        for v in VIEWS_NOT_IMPLEMENTED:
            T.check(v in views and v not in rendered, "view %r: VIEWS_NOT_IMPLEMENTED, %s" % (
                v, "but a RANGES row renders it" if v in rendered else "API.md does not list it"))
            if not all([expect("GET", "/v1/frame?width=16&height=16&view=" + v, 400, "view"),
                        expect("POST", "/v1/frame", 422, "output.view",
                               body=nest({"width": 16, "height": 16, "output.view": v}),
                               headers={"Content-Type": "application/json"})]):
                implemented_now("view " + v, "VIEWS_NOT_IMPLEMENTED")
        # every effect: in EFFECT_NAMES (rendered on and off by t_ranges) or refused by name
        for e in effects:
            T.check(e in EFFECT_NAMES or e in EFFECTS_NOT_IMPLEMENTED,
                    "API.md effect %r is neither in EFFECT_NAMES nor in EFFECTS_NOT_IMPLEMENTED"
                    % e)
        for e in EFFECTS_NOT_IMPLEMENTED:
            T.check(e in effects and e not in EFFECT_NAMES, "effect %r: EFFECTS_NOT_IMPLEMENTED, %s"
                    % (e, "but in EFFECT_NAMES" if e in EFFECT_NAMES else "API.md lacks it"))
            if not all([expect("GET", "/v1/frame?width=16&height=16&effects=%2B" + e, 400,
                               "effects"),
                        expect("POST", "/v1/frame", 422, "effects." + e,
                               body=nest({"width": 16, "height": 16, "effects": {e: True}}),
                               headers={"Content-Type": "application/json"})]):
                implemented_now("effect " + e, "EFFECTS_NOT_IMPLEMENTED (into EFFECT_NAMES)")
        # and the README's list (which adds bokeh_rotation, exr_compression, layers); no RANGES row
        # names a parameter that neither document has
        here = os.path.dirname(os.path.abspath(__file__))
        with open(os.path.join(here, "..", "..", "README.md")) as f:
            readme = f.read()
        listed = readme[readme.index("Parameter names are exactly"):]
        listed = listed[:listed.index(")")]
        names = set(re.findall(r"`([a-z_0-9]+)`", listed))
        T.check(names and names - set(rows) == set(),
                "README parameters without a range row: %r" % sorted(names - set(rows)))
        T.check(set(rows) - names - set(params) == set(), "RANGES rows neither API.md nor the "
                "README documents: %r" % sorted(set(rows) - names - set(params)))
        sys.stderr.write("API.md: %d parameters (%d with range rows, %d refused by name), %d views "
                         "(%d refused), %d effects (%d refused)\n" % (
                             len(params), len(set(params) & set(rows)),
                             len(set(params) - set(rows)), len(views),
                             len(VIEWS_NOT_RENDERED) + len(VIEWS_NOT_IMPLEMENTED), len(effects),
                             len(EFFECTS_NOT_IMPLEMENTED)))

    count.extend([0, 0])
    try:
        T.run(t_reference)
        T.run(t_ranges)
        T.run(t_contract)
        T.run(t_all)
        T.run(t_unharmed)
        s.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
