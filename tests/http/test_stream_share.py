#!/usr/bin/env python3
"""test_stream_share.py — streams of one session share each rendered frame across sizes and JPEG
qualities (issue 15: one render, one encode per distinct size and quality), on the real renderer,
about 20 s here:
- streams at 320x180, 160x90 and 320x180 quality 50 of one session form one group: while the
  session is PATCHed, the renderer's frame counter (nocturne_frames_rendered_total) grows by
  the parts of one stream, not by their sum; each part has its stream's own size (the JPEG's
  SOF header) and the quality-50 parts are other, smaller JPEGs than the quality-85 ones;
- a stream of another shape (160x160) is never distorted from the 16:9 frame: it gets its own
  renders;
- a stream of another size and quality joining a still group gets its part of the shown frame
  without a render;
- a larger stream (640x360) joining makes the group render at its size, the others' parts
  resampled down from it, still one render a version; after it leaves, back to 320x180;
- a stream that follows the session's size moves to the group of its new shape when the session
  is PATCHed square (one render a version for it and the 160x160 stream);
- a new group of a session starts at the scale the session's previous group had reached, not at
  1 (the server runs with NOCTURNE_STREAM_SLOWDOWN so the scale drops on any device)."""
import json
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP, StreamReader, jpeg_size  # noqa: E402

T = Checks()
S = None


class Reader(StreamReader):
    def __init__(self, path):
        StreamReader.__init__(self, S.port, path)

    def wait_version(self, v, timeout=30):
        def seen(ps):
            return any(int(h["x-nocturne-version"]) >= v for _, h, _ in ps)
        return seen(self.wait(seen, timeout))


def rendered():
    st, _, b = S.request("GET", "/metrics")
    m = re.search(r"^nocturne_frames_rendered_total (\S+)$", b.decode(), re.M)
    return int(float(m.group(1))) if m else -1


def patch(sid, doc):
    st, _, b = S.request("PATCH", "/v1/sessions/" + sid, body=json.dumps(doc).encode(),
                         headers={"Content-Type": "application/merge-patch+json"})
    T.check(st == 200, "PATCH %d %r" % (st, b[:200]))
    return json.loads(b)["version"]


def settle(readers, v):
    """Every reader shows version v, and nothing renders any more (keep-alives aside)."""
    for rd in readers:
        T.check(rd.wait_version(v), "a part of version %d arrives" % v)
    time.sleep(0.4)


def by_version(rd, v0):
    """{version: body of its first part} for the versions after v0."""
    out = {}
    for _, h, body in rd.snapshot():
        v = int(h["x-nocturne-version"])
        if v > v0 and v not in out:
            out[v] = body
    return out


def sizes(rd):
    s = set()
    for _, _, body in rd.snapshot():
        try:
            s.add(jpeg_size(body))
        except ValueError as e:
            s.add(str(e))
    return s


def t_sizes_and_qualities_share():
    st, _, b = S.request("POST", "/v1/sessions", body={
        "width": 320, "height": 180, "stream": {"refine": 1, "min_scale": 1}})
    T.check(st == 201, "create %d" % st)
    sid = json.loads(b)["id"]
    base = "/v1/sessions/%s/stream?" % sid
    a = Reader(base + "width=320&height=180")
    bb = Reader(base + "height=90&width=160")  # another order of the query too
    c = Reader(base + "width=320&height=180&quality=50")
    d = Reader(base + "width=160&height=160")  # another shape: its own group
    f = Reader(base + "quality=60")  # the session's size (320x180 until it is PATCHed)
    rs = (a, bb, c, d, f)
    T.check(all(r.status == 200 for r in rs), "stream status %r" % [r.status for r in rs])
    settle(rs, 1)
    v0, r0 = 1, rendered()
    v = v0
    for i in range(4):
        v = patch(sid, {"lens": {"focus_distance": 1.5 + 0.5 * i}})
        settle(rs, v)
    r1 = rendered()
    parts = {name: by_version(r, v0) for name, r in zip("abcdf", rs)}
    T.check(all(sorted(p) == list(range(v0 + 1, v + 1)) for p in parts.values()),
            "every stream shows every version: %r" % {k: sorted(p) for k, p in parts.items()})
    # one render per version for the 16:9 group, one for the square one: 8, not 16
    T.check(r1 - r0 == 2 * (v - v0),
            "%d renders for %d versions of 4 streams of one shape and 1 of another (want %d)"
            % (r1 - r0, v - v0, 2 * (v - v0)))
    for name, r, want in zip("abcdf", rs, ((320, 180), (160, 90), (320, 180), (160, 160),
                                           (320, 180))):
        T.check(sizes(r) == {want}, "stream %s parts are %r, want %r" % (name, sizes(r), want))
    diff = [x for x in parts["a"] if x in parts["c"]
            and not len(parts["c"][x]) < len(parts["a"][x])]
    T.check(not diff, "quality-50 parts are smaller JPEGs than quality-85 ones (not for %r)" % diff)
    # a member of another size and quality joins the still group: its part of the shown frame
    # is made from the kept one, no render
    r_join = rendered()
    j = Reader(base + "quality=70&width=240&height=135")
    T.check(j.wait_version(v), "the joining 240x135 stream gets a part of version %d" % v)
    time.sleep(0.3)
    T.check(rendered() == r_join and sizes(j) == {(240, 135)},
            "a member joining a still group costs no render: %d renders, sizes %r"
            % (rendered() - r_join, sizes(j)))
    j.close()
    # a larger member joins: the group renders at 640x360 now, still once a version
    e = Reader(base + "width=640&height=360")
    T.check(e.wait_version(v), "the 640x360 stream gets a part")
    time.sleep(0.4)
    r2 = rendered()
    ve = v
    for i in range(2):
        v = patch(sid, {"lens": {"focus_distance": 4.0 + i}})
        settle(rs + (e,), v)
    r3 = rendered()
    T.check(r3 - r2 == 2 * (v - ve), "%d renders for %d versions with a 640x360 member (want %d)"
            % (r3 - r2, v - ve, 2 * (v - ve)))
    T.check(sizes(e) == {(640, 360)} and sizes(a) == {(320, 180)} and sizes(bb) == {(160, 90)},
            "each keeps its size with a larger member: %r %r %r" % (sizes(e), sizes(a), sizes(bb)))
    big = by_version(e, ve)
    small = by_version(a, ve)
    T.check(all(x in small for x in big), "the 320x180 stream shows the 640x360 one's versions")
    e.close()
    time.sleep(0.5)  # the larger member leaves: back to 320x180
    r4 = rendered()
    v = patch(sid, {"lens": {"focus_distance": 2.0}})
    settle(rs, v)
    T.check(sizes(a) == {(320, 180)}, "after the larger member left: %r" % sizes(a))
    T.check(rendered() - r4 == 2, "after the larger member left: %d renders for 1 version"
            % (rendered() - r4))
    # the session's size becomes square: the stream that follows it moves to the square group
    vsq = patch(sid, {"width": 320, "height": 320})
    settle(rs, vsq)
    r5 = rendered()
    v = patch(sid, {"lens": {"focus_distance": 3.0}})
    settle(rs, v)
    T.check(rendered() - r5 == 2, "a square session's stream joins the square group: %d renders"
            % (rendered() - r5))
    fs = [(int(h["x-nocturne-version"]), jpeg_size(body)) for _, h, body in f.snapshot()]
    T.check(all(sz == ((320, 320) if ver >= vsq else (320, 180)) for ver, sz in fs),
            "the session-sized stream follows the session's size: %r" % sorted(set(fs)))
    T.check(sizes(d) == {(160, 160)}, "the square stream keeps its size: %r" % sizes(d))
    for r in rs:
        r.close()
    S.request("DELETE", "/v1/sessions/" + sid)


def t_new_group_starts_at_session_scale():
    st, _, b = S.request("POST", "/v1/sessions", body={"width": 160, "height": 90})
    sid = json.loads(b)["id"]
    a = Reader("/v1/sessions/%s/stream" % sid)
    a.wait_version(1)
    v = 1
    for i in range(20):  # drag the focus until the (slowed) renders push the scale down
        t = time.time()
        v = patch(sid, {"lens": {"focus_distance": 1.0 + 0.2 * (i % 10)}})
        time.sleep(max(0, 0.15 - (time.time() - t)))
    a.wait_version(v)
    last = float(a.snapshot()[-1][1]["x-nocturne-scale"])
    T.check(last < 1, "the scale dropped while patching: %g" % last)
    a.close()
    time.sleep(0.3)
    # another shape: a new group of the session, whatever became of the first
    n = Reader("/v1/sessions/%s/stream?width=90&height=90" % sid)
    T.check(n.wait_version(v), "the new stream gets a part")
    ps = n.snapshot()
    first = float(ps[0][1]["x-nocturne-scale"]) if ps else 1
    T.check(first == last, "a new group starts at the session's scale %g, not %g" % (last, first))
    n.close()
    S.request("DELETE", "/v1/sessions/" + sid)


def main():
    global S
    env = dict(os.environ)
    env.pop("NOCTURNE_TOKEN", None)
    env["NOCTURNE_STREAM_SLOWDOWN"] = "40"
    try:
        S = Server(sys.argv[1], env=env).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        for fn in (t_sizes_and_qualities_share, t_new_group_starts_at_session_scale):
            T.run(fn)
        T.check(S.alive(), "server alive")
        S.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + S.log() + "\n")
        S.kill()
        raise
    if T.failed:
        sys.stderr.write("--- server log (tail) ---\n" + S.log()[-4000:] + "\n")
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
