#!/usr/bin/env python3
"""test_stream_timeout.py — a stream reader that takes nothing is dropped after the write timeout
(issue 14, defect 11: such readers kept their --max-streams slots forever). Against `nocturne
serve --max-streams 4 --stream-write-timeout 3`: two readers that read and two that never read
(raw sockets with a tiny receive buffer) fill the limit, and a fifth stream is refused (503)
while they stay. One non-reader's part fits the server's send buffer (its connection is parked:
the scheduler drops it), the other's (1920x1080 at quality 100, about 850 KB) does not (MHD is
still writing: its connection timeout drops it). After the timeout both are closed by the
server, their slots free,
a new stream is accepted, and the two readers were never dropped: the animated one kept
receiving parts throughout, and the idle one (parked longer than the timeout with nothing to
send) gets its next part after a PATCH. About 15 s here.
usage: test_stream_timeout.py NOCTURNE_BIN"""
import http.client
import json
import os
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients",
                                "python"))
from nocturne import iter_parts  # noqa: E402
from harness import Checks, Server, Skip, SKIP, jpeg_size  # noqa: E402

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
TIMEOUT = 3
MAX_STREAMS = 4
T = Checks()
S = None


def session(body):
    st, h, b = S.request("POST", "/v1/sessions", body=body)
    if st != 201:
        raise AssertionError("create %d %r" % (st, b[:200]))
    return json.loads(b)["id"]


def streams_gauge():
    _, _, b = S.request("GET", "/metrics")
    for line in b.decode().splitlines():
        if line.startswith("nocturne_streams "):
            return int(float(line.split()[1]))
    return -1


def wait_gauge(pred, limit_s):
    t0 = time.time()
    while time.time() - t0 < limit_s:
        n = streams_gauge()
        if pred(n):
            return n
        time.sleep(0.1)
    return streams_gauge()


def open_stream(sid, query=""):
    c = http.client.HTTPConnection("127.0.0.1", S.port, timeout=60)
    c.request("GET", "/v1/sessions/%s/stream%s" % (sid, query))
    r = c.getresponse()
    if r.status != 200:
        raise AssertionError("stream %d %r" % (r.status, r.read()[:200]))
    ct = r.getheader("Content-Type", "")
    return c, iter_parts(r, ct.split("boundary=", 1)[1].encode())


def non_reader(sid, query=""):
    """A client that asks for the stream and then reads nothing, with a receive buffer far smaller
    than one part, so the server's send queue cannot drain."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1)  # the kernel's minimum (about 2 KiB)
    s.connect(("127.0.0.1", S.port))
    s.sendall(("GET /v1/sessions/%s/stream%s HTTP/1.1\r\nHost: x\r\n\r\n" % (sid, query)).encode())
    return s


def closed_by_server(s, limit_s):
    """Drain s; True when the server ended the connection (EOF or reset) within limit_s."""
    s.settimeout(0.5)
    t0 = time.time()
    while time.time() - t0 < limit_s:
        try:
            if not s.recv(65536):
                return True
        except socket.timeout:
            continue
        except (ConnectionResetError, BrokenPipeError):
            return True
    return False


def t_non_readers_dropped():
    idle = session({"width": 64, "height": 36})
    anim = session({"width": 32, "height": 24, "animate": True, "fps": 5})
    # a part of 320x180 is well over the ~2 KiB a non-reader's kernel takes in
    slow = session({"width": 320, "height": 180, "animate": True, "fps": 5})
    big = session({"width": 1920, "height": 1080})

    ci, idle_parts = open_stream(idle)
    first = next(idle_parts, None)
    t_first = time.time()
    T.check(first is not None and jpeg_size(first) == (64, 36), "the idle reader's first part")
    ca, anim_parts = open_stream(anim)
    got = []  # arrival times of the animated reader's parts, read all along

    def read_anim():
        try:
            for p in anim_parts:
                got.append(time.time())
        except (OSError, AttributeError, ValueError):  # closed by the test at its end
            pass
    th = threading.Thread(target=read_anim, daemon=True)
    th.start()

    bad = [non_reader(slow), non_reader(big, "?quality=100")]
    n = wait_gauge(lambda k: k >= MAX_STREAMS, 10)
    T.check(n == MAX_STREAMS, "the four streams are open (%d)" % n)
    t_full = time.time()
    st, h, b = S.request("GET", "/v1/sessions/%s/stream" % idle)
    T.check(st == 503 and b'"stream"' in b, "a fifth stream is refused while they stay (%d %r)"
            % (st, b[:160]))
    T.check(time.time() - t_full < TIMEOUT - 0.5, "(the refusal was seen within the timeout)")

    # the non-readers go once they have taken nothing for the timeout (plus the render of their
    # first part, a few seconds for the big one, and some slack for a loaded machine; still under
    # the server's 30 s connection timeout, which would otherwise end the big one)
    n = wait_gauge(lambda k: k <= 2, TIMEOUT + 15)
    T.check(n == 2, "the non-readers' slots are freed after the write timeout (%d open)" % n)
    for i, s in enumerate(bad):
        T.check(closed_by_server(s, 5), "non-reader %d was closed by the server" % i)
        s.close()
    T.check("dropped: its reader took nothing" in S.log(), "the drop is logged")

    c3, p3 = open_stream(idle, "?width=48&height=32")
    part = next(p3, None)
    T.check(part is not None and jpeg_size(part) == (48, 32), "a new stream is accepted and served")
    c3.close()

    # the readers were not dropped: the animated one kept receiving, the idle one (parked with
    # nothing to send, longer than the timeout) gets the part a PATCH makes
    t_end = time.time()
    late = [t for t in got if t > t_full + TIMEOUT]
    T.check(len(late) >= 2 and t_end - max(got) < 2.5,
            "the animated reader received parts all along (%d after the timeout, last %.1f s ago)"
            % (len(late), t_end - max(got) if got else -1))
    T.check(th.is_alive(), "the animated reader's stream is still open")
    time.sleep(max(0.0, t_first + TIMEOUT + 1.5 - time.time()))
    S.request("PATCH", "/v1/sessions/" + idle, body={"seed": 3})
    nxt = next(idle_parts, None)
    T.check(nxt is not None and nxt != first,
            "the idle reader, parked past the timeout, gets its next part")
    ci.close()
    ca.close()
    for sid in (idle, anim, slow, big):
        S.request("DELETE", "/v1/sessions/" + sid)


def main():
    global S
    try:
        S = Server(BIN, "--max-streams", str(MAX_STREAMS), "--stream-write-timeout",
                   str(TIMEOUT)).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        T.run(t_non_readers_dropped)
        T.check(S.alive(), "server alive")
        S.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + S.log() + "\n")
        S.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
