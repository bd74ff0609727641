#!/usr/bin/env python3
"""focus_sweep.py — pull focus from near to far on the closeup preset and save one PNG per step.

    python3 clients/python/examples/focus_sweep.py --url http://127.0.0.1:8080 -o sweep/ --steps 8
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from nocturne import Client  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default=os.environ.get("NOCTURNE_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=None)
    ap.add_argument("-o", "--out", default="focus_sweep")
    ap.add_argument("--near", type=float, default=0.3)
    ap.add_argument("--far", type=float, default=8.0)
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--fstop", type=float, default=1.4)
    ap.add_argument("--size", default="640x360")
    a = ap.parse_args()
    w, h = a.size.split("x")
    with Client(a.url, token=a.token) as c:
        names = c.sweep("focus", a.near, a.far, a.steps, a.out, width=w, height=h, preset="closeup", fstop=a.fstop)
    for n in names:
        print(n)
    return 0


if __name__ == "__main__":
    sys.exit(main())
