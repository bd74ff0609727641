#!/usr/bin/env python3
"""test_web_firefox.py — the web viewer in headless firefox-esr (Debian's, driven by puppeteer-core
over WebDriver BiDi from clients/web/test; tools/test-deps.sh installs both) against a real server.
Exits 77 (skip) when /usr/bin/firefox-esr is absent or no Vulkan device exists.
usage: test_web_firefox.py NOCTURNE_BIN"""
import os
import signal
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Server, Skip, SKIP  # noqa

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
WEBTEST = os.path.join(ROOT, "clients", "web", "test")
FIREFOX = os.environ.get("FIREFOX", "/usr/bin/firefox-esr")


def main():
    binary = sys.argv[1]
    if not os.path.exists(FIREFOX):
        print("skip: %s is absent (tools/test-deps.sh installs Debian's firefox-esr)" % FIREFOX)
        return SKIP
    if not os.path.exists(os.path.join(WEBTEST, "node_modules", "puppeteer-core")):
        print("missing puppeteer-core (run tools/test-deps.sh)")
        return 1
    try:
        s = Server(binary).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    env = dict(os.environ, FIREFOX=FIREFOX, PUPPETEER_SKIP_DOWNLOAD="1")
    # A hung run is ended by SIGTERM to node, on which puppeteer kills the firefox it launched
    # (firefox runs in a process group of its own), then SIGKILL to node's own group.
    node = subprocess.Popen(["node", os.path.join(WEBTEST, "viewer.firefox.test.mjs"), s.url], cwd=WEBTEST,
                            env=env, start_new_session=True)
    try:
        rc = node.wait(timeout=90)
    except BaseException:
        node.terminate()
        try:
            node.wait(10)
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(node.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        node.wait()
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    if rc != 0:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
    s.stop()
    return rc


if __name__ == "__main__":
    sys.exit(main())
