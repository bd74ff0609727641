#!/usr/bin/env python3
"""test_clients.py — the C client (nocturne-cli) and the Python client (module, command line and
examples/focus_sweep.py) against a live server: frame, capture, session create/get/patch/frame/
delete, stream N parts, focus and f-stop sweeps, and an error answer surfacing as exit 1.
What a client writes must be what it was asked for: frames, the session frame after a patch and
every sweep frame are byte-identical to the server's own answer for those parameters fetched
directly (PNG and JPEG encoding is deterministic), and sweep files are named by the values
START, the midpoint and STOP.
usage: test_clients.py NOCTURNE_BIN NOCTURNE_CLI_BIN"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PYCLIENT = os.path.join(HERE, "..", "..", "clients", "python")
sys.path.insert(0, HERE)
sys.path.insert(0, PYCLIENT)
from harness import (Checks, Server, Skip, SKIP, exr_channels, exr_header, exr_size,  # noqa
                     jpeg_size, png_decode)
import nocturne  # noqa: E402

BIN, CLI = sys.argv[1], sys.argv[2]
T = Checks()
PY = [sys.executable, "-m", "nocturne"]


def run(cmd, env, ok=True):
    p = subprocess.run(cmd, env=env, cwd=PYCLIENT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=300)
    if ok and p.returncode != 0:
        sys.stderr.write("%s -> %d\n%s\n" % (cmd, p.returncode, p.stderr.decode()))
    return p


def read(path):
    with open(path, "rb") as f:
        return f.read()


def direct(s, query):
    """The server's own answer for these parameters (bytes), fetched without a client."""
    st, _, body = s.request("GET", "/v1/frame?" + query)
    T.check(st == 200, "direct GET /v1/frame?%s: %d" % (query, st))
    return body


def exercise(tool, env, tmp, s):
    """The same verbs through one command-line client (tool = argv prefix)."""
    name = os.path.basename(tool[-1])
    p = run(tool + ["frame", "width=40", "height=24", "focus=1.5", "-o",
                    os.path.join(tmp, "f.png")], env)
    T.check(p.returncode == 0 and png_decode(read(os.path.join(tmp, "f.png")))[:2] == (40, 24),
            name + " frame png")
    want = direct(s, "width=40&height=24&focus=1.5")
    T.check(p.returncode == 0 and read(os.path.join(tmp, "f.png")) == want,
            name + " frame png is the server's frame for width=40 height=24 focus=1.5")
    p = run(tool + ["frame", "width=40", "height=24", "-o", os.path.join(tmp, "f.jpg")], env)
    T.check(p.returncode == 0 and jpeg_size(read(os.path.join(tmp, "f.jpg"))) == (40, 24),
            name + " frame: format from suffix")
    want = direct(s, "width=40&height=24&format=jpeg")
    T.check(p.returncode == 0 and read(os.path.join(tmp, "f.jpg")) == want,
            name + " frame f.jpg is the server's JPEG for those parameters")
    p = run(tool + ["capture", "width=24", "height=16", "-o", os.path.join(tmp, "c.exr")], env)
    attrs = exr_header(read(os.path.join(tmp, "c.exr"))) if p.returncode == 0 else {}
    T.check(attrs and exr_size(attrs) == (24, 16) and "Z" in exr_channels(attrs),
            name + " capture exr")
    p = run(tool + ["session", "create", json.dumps({"width": 32, "height": 24})], env)
    sid = json.loads(p.stdout)["id"] if p.returncode == 0 else None
    T.check(sid, name + " session create")
    if not sid:
        return
    p = run(tool + ["session", "patch", sid, json.dumps({"lens": {"focus_distance": 4.0}})], env)
    T.check(p.returncode == 0 and json.loads(p.stdout)["version"] == 2, name + " session patch")
    p = run(tool + ["session", "get", sid], env)
    T.check(p.returncode == 0 and json.loads(p.stdout)["params"]["lens"]["focus_distance"] == 4.0,
            name + " session get")
    p = run(tool + ["session", "frame", sid, "-o", os.path.join(tmp, "s.png")], env)
    T.check(p.returncode == 0 and png_decode(read(os.path.join(tmp, "s.png")))[:2] == (32, 24),
            name + " session frame")
    want = direct(s, "width=32&height=24&focus=4")
    T.check(p.returncode == 0 and read(os.path.join(tmp, "s.png")) == want,
            name + " session frame after the patch is the frame of width=32 height=24 focus=4")
    run(tool + ["session", "patch", sid, json.dumps({"animate": True, "fps": 20})], env)
    sdir = os.path.join(tmp, "stream")
    p = run(tool + ["stream", sid, "3", "-o", sdir], env)
    parts = sorted(os.listdir(sdir)) if os.path.isdir(sdir) else []
    T.check(p.returncode == 0 and len(parts) == 3, name + " stream 3 parts (%r)" % parts)
    T.check(all(jpeg_size(read(os.path.join(sdir, f))) == (32, 24) for f in parts),
            name + " stream parts decode")
    p = run(tool + ["session", "delete", sid], env)
    T.check(p.returncode == 0, name + " session delete")
    p = run(tool + ["session", "get", sid], env, ok=False)
    T.check(p.returncode == 1 and b"404" in p.stderr, name + " deleted session -> error exit")
    for param, a, b in (("focus", "0.5", "6"), ("fstop", "1.4", "11")):
        wdir = os.path.join(tmp, "sweep_" + param)
        p = run(tool + ["sweep", param, a, b, "3", "-o", wdir, "width=32", "height=18"], env)
        files = sorted(os.listdir(wdir)) if os.path.isdir(wdir) else []
        T.check(p.returncode == 0 and len(files) == 3,
                name + " sweep %s writes 3 files (%r)" % (param, files))
        imgs = [png_decode(read(os.path.join(wdir, f))) for f in files]
        T.check(all(i[:2] == (32, 18) for i in imgs), name + " sweep %s frames decode" % param)
        # 3 steps from a to b: a, the midpoint, b (inclusive), each the server's frame of it
        values = ["%.6g" % (float(a) + (float(b) - float(a)) * i / 2) for i in range(3)]
        for f, v in zip(files, values):
            T.check(f.endswith("_%s.png" % v),
                    name + " sweep %s file %s is named by its value %s" % (param, f, v))
            want = direct(s, "width=32&height=18&%s=%s&format=png" % (param, v))
            T.check(read(os.path.join(wdir, f)) == want,
                    name + " sweep %s file %s is the frame of %s=%s" % (param, f, param, v))
    p = run(tool + ["frame", "width=3", "-o", os.path.join(tmp, "bad.png")], env, ok=False)
    T.check(p.returncode == 1 and b"width" in p.stderr,
            name + " a bad parameter -> exit 1 naming it")


def t_cli(s):
    with tempfile.TemporaryDirectory() as tmp:
        exercise([CLI], dict(os.environ, NOCTURNE_URL=s.url), tmp, s)


def t_python_cli(s):
    with tempfile.TemporaryDirectory() as tmp:
        exercise(PY, dict(os.environ, NOCTURNE_URL=s.url), tmp, s)


def t_python_module(s):
    with nocturne.Client(s.url) as c:
        # ev100=0 is not the preset's exposure: a zero must reach the server, not be dropped
        r = c.frame(width=48, height=27, preset="street", ev100=0)
        T.check(png_decode(r.body)[:2] == (48, 27), "module frame")
        T.check(r.body == direct(s, "width=48&height=27&preset=street&ev100=0"),
                "module frame is the server's frame for its parameters")
        names = [n for n, _ in r.server_timing()]
        T.check("queue" in names and "encode" in names and len(names) > 3,
                "module server_timing %r" % names)
        r2 = c.frame(width=48, height=27, preset="street", ev100=0,
                     headers={"If-None-Match": r.headers["etag"]})
        T.check(r2.status == 304, "module 304")
        T.check(c.ready(), "module ready")
        T.check(len(c.effects()) >= 13 and "presets" in c.scene(), "module effects/scene")
        try:
            c.frame(width=99999)
            T.check(False, "module raises on 400")
        except nocturne.NocturneError as e:
            T.check(e.status == 400 and e.problem["invalid_params"][0]["name"] == "width",
                    "module error carries the problem")
        sid = c.session_create({"width": 32, "height": 32})["id"]
        parts = list(c.stream(sid, 1))
        T.check(len(parts) == 1 and jpeg_size(parts[0]) == (32, 32), "module stream")
        c.session_delete(sid)


def t_focus_sweep_example(s):
    with tempfile.TemporaryDirectory() as tmp:
        example = os.path.join(PYCLIENT, "examples", "focus_sweep.py")
        p = subprocess.run([sys.executable, example, "--url", s.url, "-o", tmp, "--steps", "3",
                            "--size", "64x36"], stdout=subprocess.PIPE, timeout=300)
        files = p.stdout.decode().split()
        T.check(p.returncode == 0 and len(files) == 3, "focus_sweep.py writes 3 frames")
        imgs = [read(f) for f in files]
        T.check(all(png_decode(i)[:2] == (64, 36) for i in imgs), "focus_sweep frames decode")
        # The renderer implements depth of field (a renderer without it fails here rather than
        # passing with the frame check left out), so every focus distance changes the pixels.
        with nocturne.Client(s.url) as c:
            dof = any(e["name"] == "dof" and e.get("implemented") for e in c.effects())
        T.check(dof, "/v1/effects lists dof as implemented")
        T.check(len(set(imgs)) == 3, "each focus distance gives a different frame")


def main():
    try:
        s = Server(BIN).start()
    except Skip as e:
        print("skip: %s" % e)
        return SKIP
    try:
        for fn in (t_cli, t_python_cli, t_python_module, t_focus_sweep_example):
            T.run(fn, s)
        s.stop()
    except BaseException:
        sys.stderr.write("--- server log ---\n" + s.log() + "\n")
        s.kill()
        raise
    return T.finish()


if __name__ == "__main__":
    sys.exit(main())
