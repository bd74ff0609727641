#!/usr/bin/env python3
"""test_web.py — the web viewer in headless chromium (Debian's, driven by playwright-core from
clients/web/test; tools/test-deps.sh installs both) against a real server.
usage: test_web.py NOCTURNE_BIN"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Server, Skip, SKIP  # noqa

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
WEBTEST = os.path.join(ROOT, "clients", "web", "test")


def main():
    binary = sys.argv[1]
    for need, why in ((os.path.join(WEBTEST, "node_modules", "playwright-core"), "playwright-core (run tools/test-deps.sh)"),
                      ("/usr/bin/chromium", "chromium (run tools/test-deps.sh)")):
        if not os.path.exists(need):
            print("missing %s" % why)
            return 1
    try:
        s = Server(binary).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        rc = subprocess.call(["node", os.path.join(WEBTEST, "viewer.test.mjs"), s.url], cwd=WEBTEST, timeout=400)
    except BaseException:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    if rc != 0:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
    s.stop()
    return rc


if __name__ == "__main__":
    sys.exit(main())
