// multipart.test.mjs — the viewer's stream reading, without a browser or a server: the code
// between the nocturne-stream markers of clients/web/index.html (the multipart parser, the part
// header reader and the stream statistics) is run under node and fed streams shaped like the
// server's (advance headers: each part's header block follows the previous part's data), cut
// into chunks everywhere.
// usage: node multipart.test.mjs [PATH/index.html]      (prints "N passed, N failed")
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import vm from "node:vm";
import { check, finish } from "./harness.mjs";

const html = readFileSync(process.argv[2] ||
                          join(dirname(fileURLToPath(import.meta.url)), "..", "index.html"), "utf8");
const m = /\/\/ ---- nocturne-stream: begin[^\n]*\n([\s\S]*?)\/\/ ---- nocturne-stream: end/.exec(html);
if (!m) {
  console.error("FAIL index.html has no nocturne-stream: begin/end section");
  process.exit(1);
}
const lib = vm.runInNewContext(
  '"use strict";\n' + m[1] +
  "\n({ multipartBoundary, createMultipartParser, partInfo, timingMs, createStreamStats })",
  { TextEncoder, TextDecoder });
const { multipartBoundary, createMultipartParser, partInfo, timingMs, createStreamStats } = lib;

const enc = new TextEncoder();
const cat = (...xs) => Buffer.concat(xs.map((x) => (typeof x === "string" ? Buffer.from(x) : Buffer.from(x))));
const B = "nocturneframe";
const head = (extra) => "--" + B + "\r\nContent-Type: image/jpeg\r\n" + (extra || "") + "\r\n";
// Pseudo-random bytes (a fixed LCG), so failures repeat.
const bytes = (n, seed) => {
  const b = Buffer.alloc(n);
  let x = seed >>> 0 || 1;
  for (let i = 0; i < n; i++) { x = (x * 1664525 + 1013904223) >>> 0; b[i] = x >>> 24; }
  return b;
};
// Run a stream through a parser in the given chunks; returns the parts (bodies as Buffers).
const parse = (chunks, maxPart) => {
  const parts = [];
  const p = createMultipartParser(B, (x) => parts.push({ headers: x.headers, body: Buffer.from(x.body) }),
                                  maxPart);
  for (const c of chunks) p.push(new Uint8Array(c));
  return { parts, parser: p };
};
const same = (got, want) => got.length === want.length &&
  got.every((g, i) => g.body.equals(want[i].body) &&
            JSON.stringify(g.headers) === JSON.stringify(want[i].headers));

// --- boundary
check(multipartBoundary("multipart/x-mixed-replace;boundary=nocturneframe") === B, "boundary: server's form");
check(multipartBoundary('multipart/x-mixed-replace; charset=x; boundary="a b"') === "a b", "boundary: quoted, after another parameter");
check(multipartBoundary("Multipart/X-Mixed-Replace; Boundary=zz") === "zz", "boundary: case-insensitive names");
check(multipartBoundary("image/jpeg") === null && multipartBoundary(null) === null, "boundary: none in a non-multipart type");

// --- a stream as the server sends it: preamble header, then part data + CRLF + next header.
// Bodies hold CRLFs, a bare "--nocturneframe" and a CRLF + most of the delimiter: only the whole
// delimiter ends a part.
const b1 = cat(bytes(300, 1), "\r\n--" + B.slice(0, -1) + "X", bytes(50, 2));
const b2 = cat("--" + B + "\r\n", bytes(200, 3), "\r\n\r\n");
const b3 = bytes(5000, 4);
const h2 = "X-Nocturne-Scale: 0.5\r\nX-Nocturne-Samples: 1\r\nX-Nocturne-Version: 7\r\n" +
           "Server-Timing: gpu;dur=12.5, encode;dur=3\r\n";
const h3 = "x-nocturne-scale: 1\r\nX-NOCTURNE-SAMPLES:16\r\nX-Nocturne-Version: 8\r\n";
const wire = cat(head(), b1, "\r\n" + head(h2), b2, "\r\n" + head(h3), b3, "\r\n" + head());
const want = [
  { headers: { "content-type": "image/jpeg" }, body: b1 },
  { headers: { "content-type": "image/jpeg", "x-nocturne-scale": "0.5", "x-nocturne-samples": "1",
               "x-nocturne-version": "7", "server-timing": "gpu;dur=12.5, encode;dur=3" }, body: b2 },
  { headers: { "content-type": "image/jpeg", "x-nocturne-scale": "1", "x-nocturne-samples": "16",
               "x-nocturne-version": "8" }, body: b3 },
];
check(same(parse([wire]).parts, want), "three parts from one chunk, bodies and headers exact");
{
  let ok = true;
  for (let cut = 1; cut < wire.length && ok; cut++)
    ok = same(parse([wire.subarray(0, cut), wire.subarray(cut)]).parts, want);
  check(ok, "three parts whatever the one cut (" + (wire.length - 1) + " cuts)");
  const one = [];
  for (let i = 0; i < wire.length; i++) one.push(wire.subarray(i, i + 1));
  check(same(parse(one).parts, want), "three parts fed a byte at a time");
  let k = 0;
  for (let step = 2; step < 64 && ok; step += 7) {
    const ch = [];
    for (let i = 0; i < wire.length; i += step + (i % 5)) ch.push(wire.subarray(i, i + step + (i % 5)));
    ok = same(parse(ch).parts, want);
    k++;
  }
  check(ok, "three parts in uneven chunks (" + k + " chunkings)");
}
// A part is complete at its closing delimiter: before it, nothing; with it, the part, even while
// the next header block is still on its way.
{
  const got = [];
  const p = createMultipartParser(B, (x) => got.push(x));
  p.push(cat(head(h2), b1));
  check(got.length === 0, "no part before its delimiter");
  p.push(cat("\r\n--" + B.slice(0, 5)));
  check(got.length === 0, "no part on a partial delimiter");
  p.push(cat(B.slice(5) + "\r\nContent-Type: image/jpeg\r\nX-Noct"));
  check(got.length === 1 && Buffer.from(got[0].body).equals(b1), "the part at its delimiter, before the next header block ends");
  check(partInfo(got[0].headers).version === 7, "its own headers, not the next part's");
  p.push(cat("urne-Version: 9\r\n\r\n", b3, "\r\n--" + B + "--\r\nepilogue"));
  check(got.length === 2 && partInfo(got[1].headers).version === 9 && p.closed,
        "a header block split mid-name, then the close delimiter ends the stream");
  p.push(cat("\r\n" + head(), b2, "\r\n--" + B + "\r\n"));
  check(got.length === 2, "nothing after the close delimiter");
}
// A preamble before the first delimiter, transport padding, and a part without headers.
{
  const w = cat("ignored preamble\r\n--" + B + "  \r\n\r\n", b2, "\r\n--" + B + "\r\n");
  const got = parse([w]).parts;
  check(got.length === 1 && got[0].body.equals(b2) && Object.keys(got[0].headers).length === 0,
        "preamble skipped, padding after the delimiter, empty header block");
}
// Many parts through a small-chunk reader: the buffer grows, compacts and keeps every byte.
{
  const bodies = [], pieces = [head()];
  for (let i = 0; i < 60; i++) {
    bodies.push(bytes(20000 + 997 * i, 100 + i));
    pieces.push(bodies[i], "\r\n" + head("X-Nocturne-Version: " + (i + 2) + "\r\n"));
  }
  pieces.push(bytes(300000, 7)); // a big one in flight at the end
  const w = cat(...pieces), ch = [];
  for (let i = 0; i < w.length; i += 4093) ch.push(w.subarray(i, i + 4093));
  const got = parse(ch).parts;
  check(got.length === 60 && got.every((g, i) => g.body.equals(bodies[i])) &&
        partInfo(got[59].headers).version === 60, "60 parts in 4 KiB chunks, each exact (" + got.length + ")");
}
// Limits: a runaway header block or part throws rather than eat memory.
{
  let threw = "";
  try { parse([cat(head(), b1, "\r\n--" + B + "\r\nX: " + "a".repeat(20000))]); } catch (e) { threw = e.message; }
  check(/header block/.test(threw), "a header block over 16 KiB throws (" + threw + ")");
  threw = "";
  try { parse([cat(head(), bytes(5000, 9))], 4096); } catch (e) { threw = e.message; }
  check(/over 4096/.test(threw), "a part over the limit throws (" + threw + ")");
}

// --- part headers
{
  const i = partInfo({ "content-type": "image/jpeg", "x-nocturne-scale": "0.35", "x-nocturne-samples": "16",
                       "x-nocturne-version": "12", "server-timing": "queue;dur=1, gpu;dur=40.5" });
  check(i.scale === 0.35 && i.samples === 16 && i.version === 12 && i.type === "image/jpeg",
        "partInfo reads scale, samples, version");
  const n = partInfo({ "content-type": "image/jpeg" });
  check(n.scale === null && n.samples === null && n.version === null, "partInfo: absent headers are null");
  const bad = partInfo({ "x-nocturne-scale": "half", "x-nocturne-samples": "1.5", "x-nocturne-version": "-3" });
  check(bad.scale === null && bad.samples === null && bad.version === null, "partInfo: malformed values are null");
  check(timingMs("queue;dur=1, gpu;dur=40.5", ["gpu"]) === 40.5 && timingMs("x;desc=a", ["x"]) === null,
        "timingMs sums named dur= entries");
}

// --- statistics
{
  const st = createStreamStats(2000);
  const jpeg = (k) => new Uint8Array([0xff, 0xd8, k & 255, k >> 8]);
  const info = (v) => ({ type: "image/jpeg", scale: 0.5, samples: 1, version: v, timing: null });
  for (let k = 0; k <= 30; k++) st.arrived(info(1), jpeg(k), 1000 + 100 * k); // 10 parts/s, 3 s
  let s = st.snapshot(4000);
  check(Math.abs(s.fps - 10.5) < 0.6, "fps: 10 parts/s delivered reads ~10 (" + s.fps + ")");
  check(!st.arrived(info(1), jpeg(30), 4050) && st.snapshot(4050).keepalives === 1,
        "a repeat of the last part's bytes is a keep-alive, not a part");
  check(!st.arrived({ type: "text/plain" }, new Uint8Array([1]), 4060) &&
        !st.arrived(info(1), new Uint8Array(0), 4070), "empty and non-image parts are keep-alives");
  s = st.snapshot(6500);
  check(s.fps === 0 && s.parts === 31, "fps decays to 0 once parts stop (" + s.fps + ", " + s.parts + " parts)");
  check(s.latencyN === 0 && s.versioned, "no latency before any PATCH");

  // A PATCH answered version 5 after a part of version 4 showed; version 5 shows 200 ms after t0.
  const a = st.patch(10000);
  st.shown(info(4), 10030);
  a.done(5);
  check(st.snapshot(10100).latencyN === 0, "an older version's part does not end the wait");
  st.shown(info(5), 10200);
  s = st.snapshot(10200);
  check(s.latencyN === 1 && s.latencyLast === 200, "latency = first shown part of the version - t0 (" + s.latencyLast + ")");
  // The part can show before the PATCH's answer is read: settled when the answer comes.
  const b = st.patch(11000);
  st.shown(info(7), 11090);
  b.done(6);
  s = st.snapshot(11200);
  check(s.latencyN === 2 && s.latencyLast === 90, "a later version shown before the answer counts (" + s.latencyLast + ")");
  // An old part shown before t0 never counts.
  const c = st.patch(12000);
  c.done(7);
  check(st.snapshot(12001).latencyN === 2, "a part shown before the change does not count");
  st.shown(info(8), 12300);
  for (let k = 0; k < 17; k++) { const d = st.patch(13000 + 1000 * k); d.done(9 + k); st.shown(info(9 + k), 13000 + 1000 * k + 10 * (k + 1)); }
  s = st.snapshot(40000);
  check(s.latencyN === 20 && s.latencyP50 === 100 && s.latencyP95 === 200,
        "p50 and p95 over the latencies (" + s.latencyP50 + ", " + s.latencyP95 + ")");
  const old = createStreamStats();
  old.arrived(partInfo({ "content-type": "image/jpeg" }), jpeg(1), 1);
  const e = old.patch(2);
  e.done(2);
  old.shown(partInfo({ "content-type": "image/jpeg" }), 50);
  check(!old.snapshot(60).versioned && old.snapshot(60).latencyN === 0,
        "without X-Nocturne-Version no latency is claimed");
}
finish();
