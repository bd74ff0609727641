// harness.mjs — what the browser tests of the viewer share: the server URL argument, the
// ok/FAIL checks and their summary line, the page watchers.
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

let passed = 0, failed = 0;

// The server URL from argv (only a loopback http://127.0.0.1:PORT), else usage and exit 2.
export function serverBase(script) {
  const base = process.argv[2];
  if (!base || !/^http:\/\/127\.0\.0\.1:\d+$/.test(base)) {
    console.error("usage: node " + script + " http://127.0.0.1:PORT");
    process.exit(2);
  }
  return base;
}

export function check(cond, msg) {
  if (cond) { passed++; console.error("ok   " + msg); } else { failed++; console.error("FAIL " + msg); }
  return cond;
}

// What both browser drivers (playwright-core, puppeteer-core) report the same way: the page's
// console errors and uncaught exceptions, and the PATCH requests it sends.
export function watchPage(page) {
  const consoleErrors = [], patches = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  page.on("request", (r) => { if (r.method() === "PATCH") patches.push(r); });
  return { consoleErrors, patches };
}

// Print "N passed, N failed" and exit 1 on any failure.
export function finish() {
  console.log(passed + " passed, " + failed + " failed");
  process.exit(failed ? 1 : 0);
}

// Poll fn (run in the page, with arg) until it returns something truthy or ms pass; returns the
// last value. page.evaluate is the one call both drivers spell the same.
export async function until(page, fn, ms, arg) {
  const t0 = Date.now();
  let v;
  do {
    v = await page.evaluate(fn, arg);
    if (v) return v;
    await sleep(100);
  } while (Date.now() - t0 < ms);
  return v;
}

// A request's body: over BiDi (puppeteer, firefox) it is fetched, over CDP (playwright) known.
export async function postBody(req) {
  return typeof req.fetchPostData === "function" ? await req.fetchPostData() : req.postData();
}

// The stream panel after the focus PATCH (whose answer set data-version) and its new part: the
// page read the stream itself (fetch), counted parts, freed its blob URLs, and shows scale,
// samples and the change-to-visible latency, or n/a where the server's parts carry no headers.
export async function checkStreamPanel(page) {
  const d = await page.evaluate(() => Object.assign({}, document.body.dataset));
  check(d.streamMode === "fetch", "the page reads the stream with fetch (mode " + d.streamMode + ")");
  check(+d.streamParts >= 2, "the page parsed the stream's parts (" + d.streamParts + ")");
  check(+d.blobs >= 1 && +d.blobs <= 2, "blob URLs revoked once replaced (" + d.blobs + " alive)");
  const fps = await page.evaluate(() => document.getElementById("st-fps").textContent);
  check(/parts\/s$/.test(fps), "delivered rate shown: " + fps);
  const text = (id) => page.evaluate((i) => document.getElementById(i).textContent, id);
  if (d.partVersion === "") {
    console.error("note: this server's parts carry no X-Nocturne-* headers");
    const shown = [await text("st-scale"), await text("st-samples"), await text("st-latency")];
    check(shown.every((t) => /^n\/a/.test(t)), "scale, samples and latency read n/a: " + shown.join(" | "));
    return;
  }
  check(+d.scale > 0 && +d.scale <= 1, "scale from X-Nocturne-Scale: " + d.scale + " (" +
        (await text("st-scale")) + ")");
  check(+d.samples >= 1, "samples from X-Nocturne-Samples: " + d.samples);
  const n = await until(page, () => +document.body.dataset.latencyN, 30000);
  const ms = await page.evaluate(() => +document.body.dataset.latencyMs);
  check(n >= 1 && ms > 0 && ms < 60000, "change-to-visible latency measured: " + (await text("st-latency")));
  check(+d.partVersion >= 1, "the shown part's version: " + d.partVersion);
}

// refine and min_scale: PATCHed as stream.refine / stream.min_scale where the session has them
// (params.stream), else off, since such a server answers 422 to either name.
export async function checkStreamControls(page, sid, base, patches) {
  const has = await page.evaluate(() => document.body.dataset.streamParams);
  const off = await page.evaluate(() => [document.getElementById("refine").disabled,
                                         document.getElementById("min_scale").disabled]);
  if (has !== "yes") {
    console.error("note: this server's sessions have no stream.refine / stream.min_scale");
    check(off[0] && off[1], "refine and min_scale controls are off");
    return;
  }
  check(!off[0] && !off[1], "refine and min_scale controls are on");
  const isPatch = (r) => r.request().method() === "PATCH" && r.url().includes(sid);
  const n0 = patches.length;
  let resp = page.waitForResponse(isPatch, { timeout: 30000 });
  await page.focus("#refine");
  await page.keyboard.press("ArrowLeft");
  const r1 = await resp;
  const body1 = await postBody(patches[n0]);
  check(r1.status() === 200 && /^\{"stream":\{"refine":8\}\}$/.test(body1 || ""),
        "refine slider PATCHes stream.refine (" + r1.status() + " " + body1 + ")");
  await sleep(100); // the next PATCH waits for the first's answer anyway
  resp = page.waitForResponse(isPatch, { timeout: 30000 });
  if (page.selectOption) await page.selectOption("#min_scale", "0.5");
  else await page.select("#min_scale", "0.5");
  const r2 = await resp;
  const body2 = await postBody(patches[patches.length - 1]);
  check(r2.status() === 200 && /"stream":\{"min_scale":0\.5\}/.test(body2 || ""),
        "min_scale PATCHes stream.min_scale (" + r2.status() + " " + body2 + ")");
  const doc = await (await fetch(base + "/v1/sessions/" + sid)).json();
  const sp = doc.params && doc.params.stream;
  check(sp && sp.refine === 8 && sp.min_scale === 0.5, "the session took both: " + JSON.stringify(sp));
}

// ?stream=img: the plain <img> MJPEG fallback still shows the stream; the stats read n/a.
export async function checkFallback(page, base) {
  await page.goto(base + "/?stream=img", { waitUntil: "domcontentloaded" });
  const ok = await until(page, () => {
    const i = document.getElementById("stream");
    return document.body.dataset.streamMode === "img" && i.naturalWidth === 640 && i.naturalHeight === 360;
  }, 60000);
  check(ok, "?stream=img: the plain <img> stream shows frames");
  const t = await page.evaluate(() => document.getElementById("st-scale").textContent);
  check(/^n\/a/.test(t), "?stream=img: scale reads " + t);
  await page.goto("about:blank");
}

// Wait until the stream has sent no new part for 1.5 s (at most ms): a server that refines a
// still frame (X-Nocturne-Samples 1..refine) changes the shown picture until it is done, so a
// "before" screenshot is taken only once it is. Keep-alives do not count as parts.
export async function waitStill(page, ms) {
  const t0 = Date.now();
  let n = -1, since = Date.now();
  while (Date.now() - t0 < ms) {
    const k = await page.evaluate(() => document.body.dataset.streamParts);
    if (k !== n) { n = k; since = Date.now(); }
    else if (Date.now() - since >= 1500) return true;
    await sleep(250);
  }
  return false;
}
