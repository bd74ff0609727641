"""nocturne — a standard-library-only client for the nocturne render server (HTTP API v1).

    from nocturne import Client
    c = Client("http://127.0.0.1:8080", token=None)
    png = c.frame(width=320, height=180, focus=2.5).body
    sid = c.session_create({"width": 640, "height": 360})["id"]
    c.session_patch(sid, {"lens": {"focus_distance": 3.0}})
    for jpeg in c.stream(sid, 5): ...

Frame parameters are the query names of API.md (width, focus, fstop, effects, ...); session
bodies use the nested JSON names. Errors raise NocturneError carrying the problem+json body.
"""
import http.client
import json
import os
import urllib.parse

__all__ = ["Client", "NocturneError", "Response", "frange", "iter_parts"]


class NocturneError(Exception):
    """An answer with status >= 400. .status, .problem (dict or None), .headers."""

    def __init__(self, status, problem, headers):
        self.status = status
        self.problem = problem
        self.headers = headers
        detail = problem.get("detail") if isinstance(problem, dict) else None
        names = [p.get("name") for p in (problem or {}).get("invalid_params", [])] if isinstance(problem, dict) else []
        super().__init__("HTTP %d%s%s" % (status, ": " + detail if detail else "",
                                           " (" + ", ".join(n for n in names if n) + ")" if names else ""))


class Response:
    """status, headers (dict, lower-case names), body (bytes)."""

    def __init__(self, status, headers, body):
        self.status = status
        self.headers = headers
        self.body = body

    def json(self):
        return json.loads(self.body.decode("utf-8"))

    def server_timing(self):
        """Server-Timing as a list of (name, ms)."""
        out = []
        for entry in self.headers.get("server-timing", "").split(","):
            parts = [p.strip() for p in entry.split(";")]
            if not parts[0]:
                continue
            dur = next((float(p[4:]) for p in parts[1:] if p.startswith("dur=")), 0.0)
            out.append((parts[0], dur))
        return out


def _query(params):
    items = []
    for k, v in params.items():
        if v is None:
            continue
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif isinstance(v, (list, tuple)):
            v = ",".join(str(x) for x in v)
        items.append((k, str(v)))
    return urllib.parse.urlencode(items)


def iter_parts(resp, boundary):
    """The bodies of a multipart/x-mixed-replace answer, each as soon as the next delimiter line
    arrives (the server sends it right after each part). Parts carry no length: their end is
    the next delimiter (RFC 2046)."""
    delim = b"--" + boundary
    buf = b""
    pos = 0

    def more():
        chunk = resp.read1(65536) if hasattr(resp, "read1") else resp.read(65536)
        return chunk

    while True:  # find the first delimiter
        i = buf.find(delim)
        if i >= 0:
            buf = buf[i:]
            break
        c = more()
        if not c:
            return
        buf = buf[-len(delim):] + c
    while True:
        end = buf.find(b"\r\n\r\n")  # end of this part's headers
        while end < 0:
            c = more()
            if not c:
                return
            buf += c
            end = buf.find(b"\r\n\r\n")
        start = end + 4
        pos = start
        nxt = buf.find(b"\r\n" + delim, pos)
        while nxt < 0:
            c = more()
            if not c:
                return
            pos = max(start, len(buf) - len(delim) - 2)
            buf += c
            nxt = buf.find(b"\r\n" + delim, pos)
        yield buf[start:nxt]
        buf = buf[nxt + 2:]


def frange(start, stop, steps):
    """steps values from start to stop inclusive."""
    if steps <= 1:
        return [start]
    return [start + (stop - start) * i / (steps - 1) for i in range(steps)]


class Client:
    def __init__(self, base_url="http://127.0.0.1:8080", token=None, timeout=120.0):
        u = urllib.parse.urlsplit(base_url)
        if u.scheme != "http":
            raise ValueError("only http:// URLs are supported")
        self.host = u.hostname or "127.0.0.1"
        self.port = u.port or 80
        self.token = token if token is not None else os.environ.get("NOCTURNE_TOKEN")
        self.timeout = timeout
        self._conn = None

    # -- plumbing --

    def _connection(self):
        if self._conn is None:
            self._conn = http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)
        return self._conn

    def close(self):
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def request(self, method, path, body=None, headers=None, ok=(200,), raw=False):
        """One request on the kept-alive connection (reconnects once if the server closed it)."""
        h = {"Accept": "*/*"}
        if self.token:
            h["Authorization"] = "Bearer " + self.token
        if isinstance(body, (dict, list)):
            body = json.dumps(body).encode("utf-8")
            h["Content-Type"] = "application/json"
        h.update(headers or {})
        for attempt in (0, 1):
            conn = self._connection()
            try:
                conn.request(method, path, body=body, headers=h)
                r = conn.getresponse()
                data = r.read()
                break
            except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError):
                self.close()
                if attempt:
                    raise
        hdrs = {k.lower(): v for k, v in r.getheaders()}
        if r.will_close:
            self.close()
        resp = Response(r.status, hdrs, data)
        if raw or r.status in ok:
            return resp
        problem = None
        if hdrs.get("content-type", "").startswith("application/problem+json"):
            try:
                problem = json.loads(data.decode("utf-8"))
            except ValueError:
                problem = None
        raise NocturneError(r.status, problem, hdrs)

    # -- endpoints --

    def frame(self, headers=None, **params):
        """GET /v1/frame with query parameters; returns a Response (body = image bytes)."""
        return self.request("GET", "/v1/frame?" + _query(params), headers=headers, ok=(200, 304))

    def frame_post(self, params, headers=None):
        return self.request("POST", "/v1/frame", body=params, headers=headers)

    def capture(self, **params):
        """An OpenEXR capture (format=exr); returns the bytes."""
        params.setdefault("format", "exr")
        return self.frame(**params).body

    def scene(self, scene=None):
        return self.request("GET", "/v1/scene" + ("?scene=" + scene if scene else "")).json()

    def effects(self):
        return self.request("GET", "/v1/effects").json()["effects"]

    def openapi(self):
        return self.request("GET", "/openapi.json").json()

    def ready(self):
        return self.request("GET", "/readyz", raw=True).status == 200

    def metrics(self):
        return self.request("GET", "/metrics").body.decode("utf-8")

    def session_create(self, params=None):
        return self.request("POST", "/v1/sessions", body=params or {}, ok=(201,)).json()

    def session_get(self, sid):
        return self.request("GET", "/v1/sessions/" + sid).json()

    def session_patch(self, sid, patch):
        body = json.dumps(patch).encode("utf-8")
        return self.request("PATCH", "/v1/sessions/" + sid, body=body,
                            headers={"Content-Type": "application/merge-patch+json"}).json()

    def session_delete(self, sid):
        self.request("DELETE", "/v1/sessions/" + sid, ok=(204,))

    def session_frame(self, sid, headers=None, **overrides):
        q = _query(overrides)
        return self.request("GET", "/v1/sessions/%s/frame%s" % (sid, "?" + q if q else ""), headers=headers,
                            ok=(200, 304))

    def session_timings(self, sid):
        return self.request("GET", "/v1/sessions/%s/timings" % sid).json()

    def stream(self, sid, count=None, **overrides):
        """Yields the JPEG parts of the session's MJPEG stream (count of them, or forever)."""
        q = _query(overrides)
        conn = http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)
        h = {"Authorization": "Bearer " + self.token} if self.token else {}
        try:
            conn.request("GET", "/v1/sessions/%s/stream%s" % (sid, "?" + q if q else ""), headers=h)
            r = conn.getresponse()
            if r.status != 200:
                data = r.read()
                try:
                    problem = json.loads(data.decode("utf-8"))
                except ValueError:
                    problem = None
                raise NocturneError(r.status, problem, {k.lower(): v for k, v in r.getheaders()})
            ctype = r.getheader("Content-Type", "")
            boundary = ctype.split("boundary=", 1)[1].strip().strip('"') if "boundary=" in ctype else None
            if not ctype.startswith("multipart/x-mixed-replace") or not boundary:
                raise NocturneError(r.status, None, {"content-type": ctype})
            got = 0
            for part in iter_parts(r, boundary.encode()):
                yield part
                got += 1
                if count is not None and got >= count:
                    return
        finally:
            conn.close()

    def sweep(self, param, start, stop, steps, out_dir, fmt="png", **params):
        """Render `param` (focus or fstop) from start to stop in steps frames into out_dir.
        Returns the file names written."""
        if param not in ("focus", "fstop"):
            raise ValueError("sweep parameter must be focus or fstop")
        os.makedirs(out_dir, exist_ok=True)
        names = []
        for i, v in enumerate(frange(start, stop, steps)):
            p = dict(params)
            p[param] = "%.6g" % v
            p["format"] = fmt
            body = self.frame(**p).body
            name = os.path.join(out_dir, "%s_%03d_%s.%s" % (param, i, p[param], "jpg" if fmt == "jpeg" else fmt))
            with open(name, "wb") as f:
                f.write(body)
            names.append(name)
        return names
