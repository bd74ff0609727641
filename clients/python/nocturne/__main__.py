"""python3 -m nocturne — the command line of the Python client (same verbs as nocturne-cli).

  frame   [name=value ...] -o FILE          one frame (format from format= or the file suffix)
  capture [name=value ...] -o FILE.exr      an OpenEXR capture
  session create [json] | get ID | patch ID json | delete ID | frame ID -o FILE
  stream  ID N -o DIR [name=value ...]      save N parts of the session's MJPEG stream
  sweep   focus|fstop START STOP N -o DIR [name=value ...]
  scene [NAME] | effects | ready | metrics
Global: --url URL (default $NOCTURNE_URL or http://127.0.0.1:8080), --token T ($NOCTURNE_TOKEN).
"""
import json
import os
import sys

from . import Client, NocturneError

SUFFIX_FORMAT = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".exr": "exr"}


def _split(args):
    out, params, rest = None, {}, []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "-o" and i + 1 < len(args):
            out = args[i + 1]
            i += 2
            continue
        if "=" in a and not a.startswith("{"):
            k, v = a.split("=", 1)
            params[k] = v
        else:
            rest.append(a)
        i += 1
    return out, params, rest


def _write(path, data):
    if path in (None, "-"):
        sys.stdout.buffer.write(data)
    else:
        with open(path, "wb") as f:
            f.write(data)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    url = os.environ.get("NOCTURNE_URL", "http://127.0.0.1:8080")
    token = None
    while argv and argv[0] in ("--url", "--token"):
        if len(argv) < 2:
            print(__doc__, file=sys.stderr)
            return 2
        if argv[0] == "--url":
            url = argv[1]
        else:
            token = argv[1]
        argv = argv[2:]
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    verb, args = argv[0], argv[1:]
    c = Client(url, token=token)
    out, params, rest = _split(args)
    try:
        if verb in ("frame", "capture"):
            if verb == "capture":
                params.setdefault("format", "exr")
            elif out and "format" not in params:
                fmt = SUFFIX_FORMAT.get(os.path.splitext(out)[1].lower())
                if fmt:
                    params["format"] = fmt
            r = c.frame(**params)
            _write(out, r.body)
            print("%s: %d bytes, %s" % (out or "-", len(r.body), r.headers.get("server-timing", "")), file=sys.stderr)
        elif verb == "session":
            if not rest:
                print(__doc__, file=sys.stderr)
                return 2
            sub = rest[0]
            if sub == "create":
                body = json.loads(rest[1]) if len(rest) > 1 else {}
                print(json.dumps(c.session_create(body)))
            elif sub == "get" and len(rest) > 1:
                print(json.dumps(c.session_get(rest[1])))
            elif sub == "patch" and len(rest) > 2:
                print(json.dumps(c.session_patch(rest[1], json.loads(rest[2]))))
            elif sub == "delete" and len(rest) > 1:
                c.session_delete(rest[1])
            elif sub == "frame" and len(rest) > 1:
                r = c.session_frame(rest[1], **params)
                _write(out, r.body)
            else:
                print(__doc__, file=sys.stderr)
                return 2
        elif verb == "stream":
            if len(rest) < 2 or not out:
                print(__doc__, file=sys.stderr)
                return 2
            os.makedirs(out, exist_ok=True)
            n = 0
            for n, jpeg in enumerate(c.stream(rest[0], int(rest[1]), **params), 1):
                _write(os.path.join(out, "part_%04d.jpg" % n), jpeg)
            print("%d parts" % n, file=sys.stderr)
            if n < int(rest[1]):
                return 1
        elif verb == "sweep":
            if len(rest) < 4 or not out:
                print(__doc__, file=sys.stderr)
                return 2
            fmt = params.pop("format", "png")
            for name in c.sweep(rest[0], float(rest[1]), float(rest[2]), int(rest[3]), out, fmt=fmt, **params):
                print(name)
        elif verb == "scene":
            print(json.dumps(c.scene(rest[0] if rest else None)))
        elif verb == "effects":
            print(json.dumps(c.effects()))
        elif verb == "ready":
            ok = c.ready()
            print("ready" if ok else "not ready")
            return 0 if ok else 1
        elif verb == "metrics":
            sys.stdout.write(c.metrics())
        else:
            print("unknown verb %r\n%s" % (verb, __doc__), file=sys.stderr)
            return 2
    except NocturneError as e:
        print("nocturne: %s" % e, file=sys.stderr)
        if e.problem:
            print(json.dumps(e.problem), file=sys.stderr)
        return 1
    except (OSError, ValueError) as e:
        print("nocturne: %s" % e, file=sys.stderr)
        return 1
    finally:
        c.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
