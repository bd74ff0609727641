#!/usr/bin/env python3
"""test_memory.py — memory follows the frames being rendered, not the largest one ever (issue 14,
defect 10): after a 1280x720 frame and a short idle the server's RSS is recorded; then one
4096x2048 frame (the largest the API allows, 8,388,608 pixels) needs well over a gigabyte of
transient images on lavapipe, where device memory is host memory. Within IDLE_S seconds of idle
after it the RSS must be back under BOUND x the idle RSS after the 1280x720 frame (the baseline:
the server trimmed that frame's transients): the renderer releases transients over its budget
after the frame, and the render thread, once the queue has been empty a moment, trims what is
left (rn_renderer_trim: after a frame over the budget it re-creates the device, the only way
to make lavapipe give back the ~240 MB its rasteriser grew; malloc_trim). Before any fix it
stayed at about 1.8 GB (8x the baseline); with the trim but no device re-create, ~450 MB (2.1x).

A 1280x720 frame after that must still render (200) and be the same image as before the trim.
usage: test_memory.py NOCTURNE_BIN"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
BOUND = 1.25
IDLE_S = 10  # the render thread trims after 2 s of an empty queue
SMALL = "/v1/frame?width=1280&height=720&preset=closeup"
BIG = "/v1/frame?width=4096&height=2048&preset=closeup"
C = Checks()


def mb(kb):
    return "%.0f MB" % (kb / 1024.0)


def test_big_frame_then_idle():
    e = dict(os.environ)
    e.pop("NOCTURNE_TOKEN", None)
    with Server(BIN, env=e) as s:
        start = s.rss_kb()
        st, h, small = s.request("GET", SMALL, timeout=300)
        C.check(st == 200, "1280x720: %d" % st)
        after_small = s.rss_kb()
        deadline = time.time() + IDLE_S
        base = s.rss_kb()
        while time.time() < deadline and base > 0.8 * after_small:
            time.sleep(0.25)
            base = s.rss_kb()
        time.sleep(0.5)
        base = s.rss_kb()
        t0 = time.time()
        st, h, _ = s.request("GET", BIG, timeout=300)
        C.check(st == 200, "4096x2048: %d %s" % (st, h.get("content-type")))
        big_s = time.time() - t0
        after_big = s.rss_kb()
        deadline = time.time() + IDLE_S
        idle = s.rss_kb()
        while time.time() < deadline and idle >= BOUND * base:
            time.sleep(0.25)
            idle = s.rss_kb()
        print("RSS: startup %s, after 1280x720 %s, idle (baseline) %s, after 4096x2048 (%.1f s) "
              "%s, idle %s (bound %s)" % (mb(start), mb(after_small), mb(base), big_s,
                                          mb(after_big), mb(idle), mb(BOUND * base)))
        C.check(idle < BOUND * base,
                "RSS %s %d s after the 4096x2048 frame: over %.2fx the baseline %s"
                % (mb(idle), IDLE_S, BOUND, mb(base)))
        st, _, again = s.request("GET", SMALL, timeout=300)
        C.check(st == 200 and again == small, "1280x720 after the trim: %d, %s image" %
                (st, "same" if again == small else "a different"))


def main():
    try:
        C.run(test_big_frame_then_idle)
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    return C.finish()


if __name__ == "__main__":
    sys.exit(main())
