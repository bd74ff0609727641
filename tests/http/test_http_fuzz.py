"""A bounded random and mutational HTTP run (issue #14) against a live server over raw sockets.

2000 requests from a fixed seed (FUZZ_SEED, FUZZ_COUNT to vary it), sent by 8 threads: request
lines (methods, targets mutated with control bytes, percent escapes, long runs; versions),
headers (space before the colon, folded lines, missing colons, duplicates, huge values, bad
Content-Length), bodies (JSON from a corpus of valid frame parameters, mutated as bytes and as
values; chunked with random chunk sizes, bad sizes, extensions and trailers). Every frame request
carries If-None-Match: * so a mutated size validates without rendering (the fuzz is of the HTTP
layer, not of render time). Each request goes on its own connection, half-closed after sending,
so an incomplete head ends at once instead of waiting for a timeout.

Every answer must be a sequence of well-formed HTTP/1.1 responses: one status line each,
parseable header fields, a Content-Length that matches, nothing after an answer that says
Connection: close, and problem+json for every 4xx/5xx the server answered itself (it carries
X-Request-Id; libmicrohttpd's own HTML answers for what it refuses before any callback runs, 505
for an unsupported version and 400 for a bad chunk, do not, and are counted). The one known
malformed answer, libmicrohttpd 0.9.75's doubled 400 for a malformed Content-Length (it never
calls the application), is counted and reported, not failed. Afterwards /readyz is 200 and the
same frame request as before the run answers byte-identical bytes.
usage: test_http_fuzz.py NOCTURNE_BIN"""
import json
import os
import random
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks, Server, Skip, SKIP  # noqa

BIN = sys.argv[1] if len(sys.argv) > 1 else "nocturne"
SEED = int(os.environ.get("FUZZ_SEED", "14"))
COUNT = int(os.environ.get("FUZZ_COUNT", "2000"))
TOKEN = "fuzz-token"
FRAME = "/v1/frame?width=32&height=24&seed=11"
BUDGET_S = 50

TARGETS = ["/livez", "/readyz", "/metrics", "/openapi.json", "/v1/effects", "/",
           "/v1/scene?scene=street", "/v1/scene?scene=calibration",
           "/v1/frame?width=16&height=16&seed=3", "/v1/frame?width=16&height=16&format=jpeg",
           "/v1/frame?width=16&height=16&accumulate=2&fstop=2.8", "/v1/frame",
           "/v1/sessions", "/v1/sessions/SID", "/v1/sessions/SID/timings",
           "/v1/sessions/SID/frame?width=16", "/v1/sessions/deadbeef", "/nosuch"]
METHODS = ["GET", "GET", "GET", "POST", "POST", "HEAD", "PATCH", "DELETE", "OPTIONS", "PUT",
           "TRACE", "get", "G\x00T", "POST POST", ""]
VERSIONS = ["HTTP/1.1"] * 8 + ["HTTP/1.0", "HTTP/2.0", "HTTP/1.2", "HTTP/0.9", "http/1.1",
                               "HTTP/1.1 x", ""]
BODIES = [{"width": 16, "height": 16}, {"width": 16, "height": 16, "seed": 5},
          {"width": 16, "height": 16, "lens": {"f_stop": 2.8, "focus_distance": 3}},
          {"width": 16, "height": 16, "effects": {"dof": False, "bloom": True}},
          {"width": 16, "height": 16, "camera": {"preset": "street"}},
          {"width": 16, "height": 16, "output": {"format": "jpeg", "quality": 40}}]
TOKENS = [b"%00", b"%0d%0a", b"%", b"%zz", b"%7f", b"\x00", b"\r", b"\n", b"\r\n", b" ", b"\t",
          b"?", b"&", b"=", b"..", b"/", b"%2e%2e", b"\xff", b"\x1b[2J", b"\x08", b"A" * 300,
          b"token=" + TOKEN.encode(), b";", b":", b"\"", b"{", b"}", b"[", b"1e999", b"-0"]


def mutate(r, b, n=None):
    b = bytearray(b)
    for _ in range(n if n is not None else r.randint(1, 4)):
        op = r.randrange(5)
        i = r.randint(0, len(b))
        if op == 0 and b:
            b[min(i, len(b) - 1)] = r.randrange(256)
        elif op == 1:
            b[i:i] = r.choice(TOKENS)
        elif op == 2 and b:
            del b[i:i + r.randint(1, 8)]
        elif op == 3 and b:
            j = r.randint(0, len(b))
            b[i:i] = b[min(i, j):max(i, j)][:64]
        else:
            b[i:i] = bytes(r.randrange(32, 127) for _ in range(r.randint(1, 6)))
    return bytes(b)


def json_value(r, depth=0):
    k = r.randrange(8 if depth < 3 else 5)
    if k == 0: return r.choice([0, -1, 16, 4097, 2 ** 53, 1e308, -1e-308, 0.5])
    if k == 1: return r.choice(["", "street", "x" * 200, "\u0000", "\ud800", "nan"])
    if k == 2: return r.choice([True, False, None])
    if k == 3: return r.randint(-10, 300)
    if k == 4: return r.random() * 100
    if k == 5: return [json_value(r, depth + 1) for _ in range(r.randint(0, 4))]
    names = ["width", "height", "seed", "lens", "effects", "camera", "output", "x", "f_stop",
             "format"]
    return {r.choice(names): json_value(r, depth + 1) for _ in range(r.randint(0, 3))}


def body_for(r):
    doc = json.loads(json.dumps(r.choice(BODIES)))
    k = r.randrange(4)
    if k == 1:
        doc[r.choice(["width", "seed", "lens", "effects", "output", "junk"])] = json_value(r)
    raw = json.dumps(doc).encode()
    if k == 2:
        raw = mutate(r, raw)
    if k == 3:
        raw = raw * r.randint(2, 3) if r.random() < 0.5 else raw[:r.randint(0, len(raw))]
    return raw


def chunked(r, body):
    out, i = b"", 0
    while i < len(body):
        n = r.randint(1, max(1, len(body) - i))
        size = b"%x" % n
        if r.random() < 0.1:
            size = r.choice([b"zz", b"-1", b"ffffffffffffffffff", b"", b"%x;ext=1" % n, b" %x" % n,
                             b"%X" % n])
        out += size + b"\r\n" + body[i:i + n] + (b"\r\n" if r.random() > 0.05 else b"")
        i += n
    out += b"0\r\n"
    if r.random() < 0.1:
        out += b"X-Trailer: t\r\n"
    return out + b"\r\n"


def make_request(r, sid):
    method = r.choice(METHODS)
    target = r.choice(TARGETS).replace("SID", sid).encode()
    if r.random() < 0.5:
        target = mutate(r, target)
    version = r.choice(VERSIONS)
    headers = [b"Host: fuzz"] if r.random() > 0.05 else []
    if r.random() > 0.1:
        headers.append(b"Authorization: Bearer " +
                       (TOKEN.encode() if r.random() > 0.1 else b"wrong"))
    headers.append(b"If-None-Match: *")  # frames validate without rendering
    body = b""
    if method in ("POST", "PATCH", "PUT") or r.random() < 0.05:
        body = body_for(r)
        headers.append(b"Content-Type: " + r.choice([b"application/json",
                                                      b"application/merge-patch+json",
                                                      b"text/plain", b"application/json; x=1"]))
    use_chunked = body and r.random() < 0.3
    if use_chunked:
        headers.append(b"Transfer-Encoding: chunked")
        body = chunked(r, body)
    elif body or r.random() < 0.1:
        cl = len(body)
        v = b"%d" % cl
        if r.random() < 0.1:
            v = r.choice([b"%d" % (cl + 5), b"%d" % max(0, cl - 3), b"-1", b"1e3", b"0x10",
                          b"%d, %d" % (cl, cl), b"99999999999999999999999"])
        headers.append(b"Content-Length: " + v)
    if r.random() < 0.85:  # else keep-alive: the reader stops shortly after a whole answer
        headers.append(b"Connection: close")
    for _ in range(r.randint(0, 3)):
        headers.append(r.choice([b"Accept: */*", b"Accept: image/png", b"Accept: text/plain",
                                 b"Origin: http://evil.test",
                                 b"X-Junk: " + b"j" * r.randint(0, 9000),
                                 b"Cookie: nocturne_token=nope", b"Connection: keep-alive",
                                 b"Expect: 100-continue", b"Range: bytes=0-1"]))
    if r.random() < 0.2:
        i = r.randrange(len(headers))
        headers[i] = mutate(r, headers[i], 1)
    if r.random() < 0.05:
        headers.append(r.choice([b"X-A : b", b" folded", b"\tfolded", b"NoColon", b": empty",
                                 b"X-B: a\x01b", b"X-C: " + b"c" * 20000]))
    line = method.encode() + b" " + target + (b" " + version.encode() if version else b"")
    return line + b"\r\n" + b"".join(h + b"\r\n" for h in headers) + b"\r\n" + body


def parse_responses(out, head_request=False, partial=False):
    """List of (status, headers, body) or raise ValueError naming what is malformed. partial: a
    response may still be arriving (ValueError("incomplete") then)."""
    res = []
    while out:
        head, sep, rest = out.partition(b"\r\n\r\n")
        if not sep:
            if partial:
                raise ValueError("incomplete")
            raise ValueError("a response head without its end: %r" % out[:200])
        lines = head.split(b"\r\n")
        parts = lines[0].split(b" ", 2)
        if (len(parts) < 3 or parts[0] not in (b"HTTP/1.1", b"HTTP/1.0") or len(parts[1]) != 3
                or not parts[1].isdigit()):
            raise ValueError("not a status line: %r" % lines[0][:100])
        h = {}
        for ln in lines[1:]:
            k, c, v = ln.partition(b":")
            if not c or not k or k != k.strip() or any(ch < 33 or ch > 126 for ch in k):
                raise ValueError("not a header field: %r" % ln[:100])
            h[k.decode().lower()] = v.strip().decode("latin-1")
        st = int(parts[1])
        if st < 200:  # an interim answer (100 Continue): no body, the real one follows
            res.append((st, h, b""))
            out = rest
            continue
        if head_request or st in (204, 304):
            body, out = b"", rest
        elif "content-length" in h:
            n = int(h["content-length"])
            body, out = rest[:n], rest[n:]
            if len(body) < n:
                if partial:
                    raise ValueError("incomplete")
                raise ValueError("body shorter than Content-Length (%d < %d)" % (len(body), n))
        elif h.get("transfer-encoding") == "chunked":
            body, out = rest, b""
        else:
            body, out = rest, b""
        res.append((st, h, body))
        if h.get("connection", "").lower() == "close" and out:
            raise ValueError("bytes after a Connection: close answer: %r" % out[:120])
    return res


def send(port, req):
    """Everything the server sends back: until it closes, or 0.15 s after a whole answer (a
    kept-alive connection), or 10 s."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    out = b""
    head = req.startswith(b"HEAD ")
    try:
        s.sendall(req)
        s.shutdown(socket.SHUT_WR)
        while True:
            d = s.recv(65536)
            if not d:
                break
            out += d
            try:
                if any(st >= 200 for st, _, _ in parse_responses(out, head, partial=True)):
                    s.settimeout(0.15)  # whole: only a (doubled) extra answer may still come
            except ValueError:
                pass
    except OSError:  # timed out, reset, or closed before the whole request was sent
        pass
    finally:
        s.close()
    return out


def main():
    T = Checks()
    try:
        s = Server(BIN, "--token", TOKEN).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    auth = {"Authorization": "Bearer " + TOKEN}
    ref = s.request("GET", FRAME, headers=auth)
    st, _, b = s.request("POST", "/v1/sessions", body={"width": 16, "height": 16}, headers=auth)
    sid = json.loads(b)["id"] if st == 201 else "nosession"
    r = random.Random(SEED)
    reqs = [make_request(r, sid) for _ in range(COUNT)]
    stats = {"answers": 0, "silent": 0, "mhd_html": 0, "known_double": 0, "problem": 0}
    bad = []
    lock = threading.Lock()
    t0 = time.time()
    nxt = [0]

    def worker():
        while time.time() - t0 < BUDGET_S:
            with lock:
                i = nxt[0]
                nxt[0] += 1
            if i >= len(reqs):
                return
            try:
                out = send(s.port, reqs[i])
            except OSError as e:  # could not even connect: the server is refusing
                with lock:
                    bad.append((i, "connect: %r" % e, reqs[i][:200]))
                continue
            verdict = None
            try:
                res = parse_responses(out, reqs[i].startswith(b"HEAD "))
            except ValueError as e:
                first = out.split(b"\r\n", 1)[0]
                if (out.count(first) == 2 and b"x-request-id" not in out.lower()
                        and b"content-length" in reqs[i].lower()):
                    verdict = "known_double"
                else:
                    verdict = "bad: %s" % e
                res = []
            with lock:
                if verdict == "known_double":
                    stats["known_double"] += 1
                elif verdict:
                    bad.append((i, verdict, reqs[i][:200]))
                if not out:
                    stats["silent"] += 1
                for st, h, body in res:
                    stats["answers"] += 1
                    if st >= 400 and "x-request-id" in h:
                        stats["problem"] += 1
                        ok = h.get("content-type") == "application/problem+json"
                        try:
                            ok = ok and (not body or json.loads(body).get("status") == st)
                        except ValueError:
                            ok = False
                        if not ok:
                            bad.append((i, "%d not problem+json: %r" % (st, body[:100]),
                                        reqs[i][:200]))
                    elif st >= 400:
                        stats["mhd_html"] += 1
                        k = "mhd_%d" % st
                        stats[k] = stats.get(k, 0) + 1

    threads = [threading.Thread(target=worker) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    took = time.time() - t0
    sys.stderr.write("fuzz: seed %d, %d of %d requests in %.1f s: %r\n"
                     % (SEED, min(nxt[0], COUNT), COUNT, took, stats))
    for i, why, req in bad[:15]:
        sys.stderr.write("  #%d %s\n     request %r\n" % (i, why, req))
    def t_fuzz():
        T.check(nxt[0] >= COUNT, "all %d requests sent within %d s (%d)"
                % (COUNT, BUDGET_S, min(nxt[0], COUNT)))
        T.check(not bad, "every answer well-formed (%d not)" % len(bad))
        T.check(stats["answers"] > COUNT // 2, "most requests answered (%r)" % stats)

    def t_unharmed():
        T.check(s.alive(), "the server is alive")
        st, _, _ = s.request("GET", "/readyz")
        T.check(st == 200, "readyz 200 after the fuzz (%d)" % st)
        after = s.request("GET", FRAME, headers=auth)
        T.check(ref[0] == 200 and after[0] == 200 and after[2] == ref[2],
                "the frame is byte-identical to the one before the fuzz")

    T.run(t_fuzz)
    T.run(t_unharmed)
    s.stop()
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
