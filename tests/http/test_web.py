#!/usr/bin/env python3
"""test_web.py — the web viewer in headless chromium (Debian's, driven by playwright-core from
clients/web/test; tools/test-deps.sh installs both) against a real server.
usage: test_web.py NOCTURNE_BIN"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import WEBTEST, run_viewer  # noqa


def main():
    for need, why in ((os.path.join(WEBTEST, "node_modules", "playwright-core"), "playwright-core (run tools/test-deps.sh)"),
                      ("/usr/bin/chromium", "chromium (run tools/test-deps.sh)")):
        if not os.path.exists(need):
            print("missing %s" % why)
            return 1
    return run_viewer(sys.argv[1], "viewer.test.mjs", timeout=400)


if __name__ == "__main__":
    sys.exit(main())
