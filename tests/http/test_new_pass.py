#!/usr/bin/env python3
"""test_new_pass.py — a technique is one pass file plus one list line. nocturne_probe is the server
built with tests/passes/pass_probe.c added to the pass list by one line (rn_test_passes.h): it
claims the `rain` effect and the `sss` view. Over HTTP against both builds:
  - /v1/effects of the probe build lists rain implemented and the view sss implemented;
    the real build lists neither (and answers view=sss with 422 naming the view);
  - rain on changes exactly the top-left quarter of the frame (the probe paints it), rain off
    gives the real build's frame byte for byte, so the pass ran where the blackboard masks put it
    (after the HDR chain, before tonemap) and touched nothing else;
  - view=sss is the probe's flat colour in every pixel.
usage: test_new_pass.py NOCTURNE_BIN NOCTURNE_PROBE_BIN"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP, png_decode  # noqa: E402

T = Checks()
W, H = 64, 48
Q = "/v1/frame?width=%d&height=%d&preset=street&format=png" % (W, H)


def effects(s):
    st, _, b = s.request("GET", "/v1/effects")
    T.check(st == 200, "/v1/effects %d" % st)
    doc = json.loads(b)
    fx = {e["name"]: e["implemented"] for e in doc["effects"]}
    views = {v["name"]: v for v in doc.get("views", [])}
    return fx, views


def frame(s, extra=""):
    st, _, b = s.request("GET", Q + extra)
    if not T.check(st == 200, "frame %s: %d %r" % (extra, st, b[:200])):
        return None
    w, h, ch, px = png_decode(b)
    T.check((w, h) == (W, H), "frame size %dx%d" % (w, h))
    return ch, px


def t_both(real, probe):
    fx, views = effects(real)
    T.check(fx.get("rain") is False, "real build: rain not implemented (%r)" % fx.get("rain"))
    T.check(fx.get("dof") is True and fx.get("msaa") is True, "real build: dof and msaa implemented")
    T.check(views.get("sss", {}).get("implemented") is False,
            "real build: view sss not implemented")
    T.check(views.get("edges", {}).get("needs") == ["msaa"], "edges needs msaa: %r" % views.get("edges"))
    T.check(views.get("final", {}).get("implemented") is True, "view final implemented")
    st, _, b = real.request("GET", Q + "&view=sss")
    T.check(st == 422 and b"sss" in b, "real build: view=sss 422 %d %r" % (st, b[:200]))

    pfx, pviews = effects(probe)
    T.check(pfx.get("rain") is True, "probe build: rain implemented")
    T.check({k: v for k, v in pfx.items() if k != "rain"} == {k: v for k, v in fx.items() if k != "rain"},
            "probe build: every other effect as in the real build")
    T.check(pviews.get("sss", {}).get("implemented") is True,
            "probe build: view sss implemented")

    base = frame(real, "&effects=-rain")
    off = frame(probe, "&effects=-rain")
    on = frame(probe)
    if not (base and off and on):
        return
    T.check(off[1] == base[1], "probe build, rain off: the real build's frame byte for byte")
    ch = on[0]
    inside = outside = 0
    for y in range(H):
        for x in range(W):
            i = (y * W + x) * ch
            diff = on[1][i:i + 3] != off[1][i:i + 3]
            if x < W // 2 and y < H // 2:
                inside += diff
                # HDR (4, 0, 4) tonemapped: red and blue high, green low
                r, g, bl = on[1][i:i + 3]
                if not (r > 150 and bl > 150 and g < 40):
                    T.check(False, "probe colour at %d,%d: %r" % (x, y, (r, g, bl)))
                    return
            else:
                outside += diff
    T.check(inside == (W // 2) * (H // 2), "rain on: every pixel of the top-left quarter changed (%d)" % inside)
    T.check(outside == 0, "rain on: nothing outside the quarter changed (%d pixels)" % outside)

    v = frame(probe, "&view=sss")
    if v:
        ch, px = v
        want = bytes((64, 128, 191))  # 0.25, 0.5, 0.75 in UNORM8 (rounded)
        bad = sum(1 for k in range(W * H) if px[k * ch:k * ch + 3] != want)
        T.check(bad == 0, "view=sss: %d of %d pixels not the probe colour %r (first %r)"
                % (bad, W * H, want, px[0:3]))


def main():
    if len(sys.argv) < 3:
        print("usage: test_new_pass.py NOCTURNE_BIN NOCTURNE_PROBE_BIN")
        return 2
    try:
        real = Server(sys.argv[1]).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    probe = None
    try:
        probe = Server(sys.argv[2]).start()
        T.run(t_both, real, probe)
        T.check(real.alive() and probe.alive(), "both servers alive")
        real.stop()
        probe.stop()
    except BaseException:
        sys.stderr.write("--- real server log ---\n" + real.log() + "\n")
        real.kill()
        if probe:
            sys.stderr.write("--- probe server log ---\n" + probe.log() + "\n")
            probe.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
