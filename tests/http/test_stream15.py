#!/usr/bin/env python3
"""test_stream15.py — the interactive stream of issue 15 over HTTP on the real renderer, small
frames (160x90), about 30 s here:
- while a client PATCHes focus every 150 ms, the parts report a scale under 1 (the server runs
  with NOCTURNE_STREAM_SLOWDOWN, so the controller sees the renders as slow even on a fast
  device) and their X-Nocturne-Version follows the patches within two parts;
- after the patches stop, the parts reach scale 1 and `refine` samples, one more each, and the
  last part is byte for byte the still GET .../frame?accumulate=refine&format=jpeg of the same
  parameters (the refinement continues accumulate=N exactly, and the encoder is deterministic);
- then nothing new for 2.5 s but keep-alives (repeats of the last part);
- two streams of one session get the same parts from one render each (the renderer's frame
  counter, nocturne_frames_rendered_total, says so);
- with animate on, every part is an interactive one (one sample, scale under 1) at fps.
Every part carries X-Nocturne-Scale, -Samples, -Version and Server-Timing."""
import json
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP, StreamReader, jpeg_size  # noqa: E402

T = Checks()
S = None
BIN = None


def Reader(path):
    return StreamReader(S.port, path)



def metric(name):
    st, _, b = S.request("GET", "/metrics")
    m = re.search(r"^%s (\S+)$" % re.escape(name), b.decode(), re.M)
    return float(m.group(1)) if m else -1


def patch(sid, doc):
    st, _, b = S.request("PATCH", "/v1/sessions/" + sid, body=json.dumps(doc).encode(),
                         headers={"Content-Type": "application/merge-patch+json"})
    T.check(st == 200, "PATCH %d %r" % (st, b[:200]))
    return json.loads(b)["version"]


def headers_ok(parts):
    for _, h, body in parts:
        for k in ("x-nocturne-scale", "x-nocturne-samples", "x-nocturne-version", "server-timing"):
            if k not in h:
                return "part without %s: %r" % (k, h)
        if jpeg_size(body) != (160, 90):
            return "part of size %r" % (jpeg_size(body),)
    return None


def t_interactive_then_refine():
    st, _, b = S.request("POST", "/v1/sessions", body={
        "width": 160, "height": 90, "lens": {"focus_distance": 1.0}, "stream": {"refine": 4}})
    T.check(st == 201, "create %d" % st)
    sid = json.loads(b)["id"]
    rd = Reader("/v1/sessions/%s/stream" % sid)
    T.check(rd.status == 200, "stream status %d" % rd.status)
    first = rd.wait(lambda ps: len(ps) >= 1, 30)
    T.check(len(first) >= 1 and first[0][1].get("x-nocturne-scale") == "1",
            "the first part is at the full scale: %r" % (first[0][1] if first else None))
    # drag the focus: a PATCH every 150 ms for 4.5 s
    patches = []  # (time sent, version)
    for i in range(30):
        t = time.time()
        v = patch(sid, {"lens": {"focus_distance": 1.0 + 0.1 * (i % 10)}})
        patches.append((t, v))
        time.sleep(max(0, 0.15 - (time.time() - t)))
    t_stop = time.time()
    parts = rd.snapshot()
    during = [p for p in parts if patches[0][0] < p[0] <= t_stop]
    T.check(len(during) >= 10, "%d parts while patching" % len(during))
    late = during[len(during) // 2:]
    scales = [float(h["x-nocturne-scale"]) for _, h, _ in late]
    T.check(late and all(s < 1 for s in scales),
            "parts report a scale under 1 while parameters change: %r" % scales)
    # a part showing a version for the first time is a single frame; between patches the
    # stream refines at the interactive scale
    firsts, seen = [], set()
    for _, h, _ in during:
        v = int(h["x-nocturne-version"])
        if v not in seen:
            seen.add(v)
            firsts.append(int(h["x-nocturne-samples"]))
    T.check(firsts and all(n == 1 for n in firsts), "a new version's first part has one sample")
    # each patch is shown by the second part that arrives after it was sent (the first may have
    # been rendering already); a reader thread descheduled on a loaded machine can see a part
    # late, so a third part is tolerated for a tenth of the patches, never more
    late_patches = []
    for t, v in patches[:-1]:
        after = [p for p in parts if p[0] > t]
        k = next((i for i, p in enumerate(after) if int(p[1]["x-nocturne-version"]) >= v), 99)
        if k > 1:
            late_patches.append((v, k + 1))
    T.check(all(k <= 3 for _, k in late_patches) and len(late_patches) <= len(patches) // 10,
            "the version follows the patches within two parts: late %r" % late_patches)
    vs = [int(h["x-nocturne-version"]) for _, h, _ in parts]
    T.check(vs == sorted(vs), "versions never go back: %r" % vs)
    # still: full scale, then 2, 3, 4 samples of the last version
    vlast = patches[-1][1]
    done = rd.wait(lambda ps: any(h["x-nocturne-scale"] == "1" and h["x-nocturne-samples"] == "4"
                                  and int(h["x-nocturne-version"]) == vlast for _, h, _ in ps), 12)
    fin = [i for i, (_, h, _) in enumerate(done)
           if h["x-nocturne-samples"] == "4" and int(h["x-nocturne-version"]) == vlast]
    T.check(fin, "the parts reach refine=4 samples at scale 1 after the patches stop")
    if not fin:
        rd.close()
        return
    t_fin, h_fin, final = done[fin[0]]
    T.check(t_fin - t_stop < 10, "refined within %.1f s of the last patch" % (t_fin - t_stop))
    still = [(float(h["x-nocturne-scale"]), int(h["x-nocturne-samples"]))
             for t, h, _ in done[:fin[0] + 1]
             if t > t_stop and int(h["x-nocturne-version"]) == vlast]
    refined = [n for s, n in still if s == 1]
    T.check(refined[-3:] == [2, 3, 4] or refined[-4:] == [1, 2, 3, 4],
            "part k shows k sub-frames: %r" % still)
    # nothing new for 2.5 s but repeats of the last part
    time.sleep(2.5)
    after = rd.snapshot()[fin[0] + 1:]
    T.check(all(b == final and h == h_fin for _, h, b in after),
            "after the refinement only keep-alives (%d parts, %d differ)"
            % (len(after), sum(1 for _, h, b in after if b != final or h != h_fin)))
    T.check(len(after) <= 2, "at most a repeat and a keep-alive in 2.5 s (%d)" % len(after))
    err = headers_ok(rd.snapshot())
    T.check(err is None, err or "")
    rd.close()
    # the still frame of the same parameters, accumulate=4: the very same JPEG
    st, h, still_jpg = S.request("GET", "/v1/sessions/%s/frame?accumulate=4&format=jpeg" % sid)
    T.check(st == 200 and still_jpg == final,
            "the last part equals GET .../frame?accumulate=4&format=jpeg (%d, %d vs %d bytes)"
            % (st, len(final), len(still_jpg)))
    S.request("DELETE", "/v1/sessions/" + sid)


def t_two_streams_share():
    st, _, b = S.request("POST", "/v1/sessions", body={
        "width": 160, "height": 90, "stream": {"refine": 1, "min_scale": 1}})
    sid = json.loads(b)["id"]
    r0 = metric("nocturne_frames_rendered_total")
    a = Reader("/v1/sessions/%s/stream?width=160" % sid)
    c = Reader("/v1/sessions/%s/stream?width=160" % sid)
    versions = [1]
    for i in range(4):
        for rd in (a, c):
            rd.wait(lambda ps: any(int(h["x-nocturne-version"]) == versions[-1] for _, h, _ in ps), 30)
        versions.append(patch(sid, {"lens": {"focus_distance": 2.0 + i}}))
    for rd in (a, c):
        rd.wait(lambda ps: any(int(h["x-nocturne-version"]) == versions[-1] for _, h, _ in ps), 30)
    time.sleep(0.5)
    r1 = metric("nocturne_frames_rendered_total")
    pa, pc = a.snapshot(), c.snapshot()
    distinct_a = list(dict.fromkeys(body for _, _, body in pa))
    distinct_c = list(dict.fromkeys(body for _, _, body in pc))
    T.check(distinct_a == distinct_c, "both streams show the same parts (%d, %d distinct)"
            % (len(distinct_a), len(distinct_c)))
    T.check(r1 - r0 == len(distinct_a) == len(versions),
            "one render per part for both streams: %d renders, %d parts, %d versions"
            % (r1 - r0, len(distinct_a), len(versions)))
    a.close()
    c.close()
    S.request("DELETE", "/v1/sessions/" + sid)


def t_animate_stays_interactive():
    st, _, b = S.request("POST", "/v1/sessions", body={
        "width": 160, "height": 90, "animate": True, "fps": 10, "stream": {"refine": 8}})
    sid = json.loads(b)["id"]
    rd = Reader("/v1/sessions/%s/stream" % sid)
    ps = rd.wait(lambda ps: len(ps) >= 12, 30)
    T.check(len(ps) >= 12, "%d animated parts" % len(ps))
    T.check(all(h["x-nocturne-samples"] == "1" for _, h, _ in ps), "animated parts are not refined")
    T.check(float(ps[-1][1]["x-nocturne-scale"]) < 1, "animated parts drop the scale too")
    dt = ps[-1][0] - ps[0][0]
    T.check(dt > 0.8, "animated parts are paced by fps (%.2f s for 12 at 10 fps)" % dt)
    rd.close()
    S.request("DELETE", "/v1/sessions/" + sid)


def main():
    global S, BIN
    BIN = sys.argv[1]
    env = dict(os.environ)
    env.pop("NOCTURNE_TOKEN", None)
    env["NOCTURNE_STREAM_SLOWDOWN"] = "40"
    try:
        S = Server(BIN, env=env).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        for fn in (t_interactive_then_refine, t_two_streams_share, t_animate_stays_interactive):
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
