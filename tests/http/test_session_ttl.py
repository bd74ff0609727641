#!/usr/bin/env python3
"""test_session_ttl.py — idle sessions expire (issue 14, defect 9: only DELETE ever freed one, so
one client could fill the table until a restart). Against `nocturne serve --session-ttl 2
--max-sessions 3`: the session JSON reports `ttl_s` and `expires_in_s`; any use (GET, PATCH, frame,
timings) keeps a session alive past its TTL; an open stream keeps it alive however long it runs
and the idle clock starts when the stream ends; an expired session answers 404 problem+json to
every route, DELETE included; and an expired session's slot takes a new session on a full table.
A second server checks the default TTL (600 s). About 25 s here.
usage: test_session_ttl.py NOCTURNE_BIN"""
import http.client
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients",
                                "python"))
from nocturne import iter_parts  # noqa: E402
from harness import Checks, Server, Skip, SKIP  # noqa: E402

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
TTL = 2
T = Checks()
S = None


def create(body=None):
    st, h, b = S.request("POST", "/v1/sessions", body=body or {"width": 32, "height": 24})
    T.check(st == 201, "create %d %r" % (st, b[:200]))
    return json.loads(b)["id"] if st == 201 else None


def is_gone(st, h, b, what):
    ok = st == 404 and h.get("content-type", "").startswith("application/problem+json")
    if ok:
        doc = json.loads(b)
        ok = doc.get("status") == 404 and any(p.get("name") == "id"
                                              for p in doc.get("invalid_params", []))
    T.check(ok, "%s: an expired session answers 404 problem+json naming id (%d %r)"
            % (what, st, b[:200]))


def sessions_gauge():
    _, _, b = S.request("GET", "/metrics")
    for line in b.decode().splitlines():
        if line.startswith("nocturne_sessions "):
            return int(float(line.split()[1]))
    return -1


def t_json_reports_ttl():
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 32, "height": 24})
    doc = json.loads(b)
    T.check(st == 201 and doc.get("ttl_s") == TTL and doc.get("expires_in_s") == TTL,
            "POST answer reports ttl_s and expires_in_s = %d: %r" % (TTL, doc))
    st, h, b = S.request("GET", "/v1/sessions/" + doc["id"])
    g = json.loads(b)
    T.check(st == 200 and g.get("ttl_s") == TTL and g.get("expires_in_s") == TTL,
            "GET reports ttl_s and expires_in_s: %r" % g)
    S.request("DELETE", "/v1/sessions/" + doc["id"])


def t_use_keeps_alive_then_expires():
    sid = create()
    base = "/v1/sessions/" + sid
    uses = [("GET", base, None), ("PATCH", base, {"seed": 7}), ("GET", base + "/frame", None),
            ("GET", base + "/timings", None)]
    t0 = time.time()
    i = 0
    while time.time() - t0 < 2.5 * TTL:  # well past the TTL, each use well inside it
        m, p, body = uses[i % len(uses)]
        st, _, b = S.request(m, p, body=body)
        T.check(st == 200, "%s %s keeps the session alive past its TTL (%d %r)" % (m, p, st, b[:120]))
        if st != 200:
            return
        i += 1
        time.sleep(0.5)
    time.sleep(TTL + 1.5)  # idle: it expires
    for m, p, body in uses:
        st, h, b = S.request(m, p, body=body)
        is_gone(st, h, b, "%s %s" % (m, p))
    st, h, b = S.request("GET", base + "/stream")
    is_gone(st, h, b, "GET stream")
    st, h, b = S.request("DELETE", base)
    is_gone(st, h, b, "DELETE")


def t_stream_keeps_alive():
    sid = create()
    base = "/v1/sessions/" + sid
    c = http.client.HTTPConnection("127.0.0.1", S.port, timeout=60)
    c.request("GET", base + "/stream")
    r = c.getresponse()
    T.check(r.status == 200, "stream %d" % r.status)
    ct = r.getheader("Content-Type", "")
    it = iter_parts(r, ct.split("boundary=", 1)[1].encode())
    T.check(next(it, None) is not None, "first stream part")
    time.sleep(2 * TTL + 1)  # nothing but the open stream uses the session
    st, h, b = S.request("GET", base)
    T.check(st == 200, "an open stream keeps its session alive past the TTL (%d)" % st)
    S.request("PATCH", base, body={"seed": 9})
    T.check(next(it, None) is not None, "the stream still delivers after the TTL")
    c.close()
    # the idle clock runs from the stream's end (and the GET above), not from its start
    time.sleep(TTL * 0.5)
    st, h, b = S.request("GET", base)
    T.check(st == 200, "just after the stream ends the session is still there (%d)" % st)
    time.sleep(TTL + 1.5)
    st, h, b = S.request("GET", base)
    is_gone(st, h, b, "GET after the stream ended")


def t_slot_reused():
    ids = [create() for _ in range(3)]
    st, h, b = S.request("POST", "/v1/sessions", body={"width": 32, "height": 24})
    T.check(st == 429, "the table is full at --max-sessions 3 (%d)" % st)
    # keep one alive; the other two expire
    t0 = time.time()
    while time.time() - t0 < TTL + 1.5:
        S.request("GET", "/v1/sessions/" + ids[0])
        time.sleep(0.5)
    T.check(sessions_gauge() == 1, "expired sessions leave the gauge without any request naming "
            "them (%d)" % sessions_gauge())
    new = [create(), create()]
    T.check(all(new), "two new sessions take the expired ones' slots")
    st, h, b = S.request("GET", "/v1/sessions/" + ids[0])
    T.check(st == 200, "the session in use did not expire (%d)" % st)
    for sid in [ids[0]] + new:
        if sid:
            S.request("DELETE", "/v1/sessions/" + sid)


def t_default_ttl():
    with Server(BIN) as s2:
        st, h, b = s2.request("POST", "/v1/sessions", body={"width": 32, "height": 24})
        doc = json.loads(b)
        T.check(st == 201 and doc.get("ttl_s") == 600 and doc.get("expires_in_s") == 600,
                "default ttl 600 s: %r" % doc)
    with Server(BIN, "--session-ttl", "0") as s3:
        st, h, b = s3.request("POST", "/v1/sessions", body={"width": 32, "height": 24})
        doc = json.loads(b)
        T.check(st == 201 and "ttl_s" in doc and doc["ttl_s"] is None and doc["expires_in_s"] is None,
                "--session-ttl 0: never expire, ttl_s null: %r" % doc)


def main():
    global S
    try:
        S = Server(BIN, "--session-ttl", str(TTL), "--max-sessions", "3").start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        for fn in (t_json_reports_ttl, t_use_keeps_alive_then_expires, t_stream_keeps_alive,
                   t_slot_reused):
            T.run(fn)
        T.check(S.alive(), "server alive")
        S.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + S.log() + "\n")
        S.kill()
        raise
    T.run(t_default_ttl)
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
