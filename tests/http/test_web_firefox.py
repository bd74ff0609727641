#!/usr/bin/env python3
"""test_web_firefox.py — the web viewer in headless firefox-esr (Debian's, driven by puppeteer-core
over WebDriver BiDi from clients/web/test; tools/test-deps.sh installs both) against a real server.
Exits 77 (skip) only when no Vulkan device exists; a missing firefox-esr or puppeteer-core is a
failure that says how to install it.
usage: test_web_firefox.py NOCTURNE_BIN"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import WEBTEST, run_viewer  # noqa

FIREFOX = os.environ.get("FIREFOX", "/usr/bin/firefox-esr")


def main():
    if not os.path.exists(FIREFOX):
        print("missing %s: a test dependency, not optional (run tools/test-deps.sh, which installs "
              "Debian's firefox-esr)" % FIREFOX)
        return 1
    if not os.path.exists(os.path.join(WEBTEST, "node_modules", "puppeteer-core")):
        print("missing puppeteer-core (run tools/test-deps.sh)")
        return 1
    return run_viewer(sys.argv[1], "viewer.firefox.test.mjs", env={"FIREFOX": FIREFOX, "PUPPETEER_SKIP_DOWNLOAD": "1"})


if __name__ == "__main__":
    sys.exit(main())
