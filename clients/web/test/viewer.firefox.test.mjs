// viewer.firefox.test.mjs — the same checks as viewer.test.mjs, in headless Debian firefox-esr
// driven by puppeteer-core over WebDriver BiDi (no browser download: executablePath only): the
// page loads and creates a session, the MJPEG stream (multipart/x-mixed-replace)
// shows decoded frames (read with fetch and the page's multipart parser, shown through blob URLs;
// ?stream=img is the plain <img> fallback), moving the focus slider PATCHes the session, and the
// next stream frame differs, the stream panel and the refine / min_scale controls work, and
// leaving the page deletes its session (pagehide).
// usage: node viewer.firefox.test.mjs http://127.0.0.1:PORT      (prints "N passed, N failed")
import { check, checkFallback, checkStreamControls, checkStreamPanel, finish, serverBase, sleep,
         waitStill, watchPage } from "./harness.mjs";
import puppeteer from "puppeteer-core";
import { createHash } from "node:crypto";

const base = serverBase("viewer.firefox.test.mjs");
const digest = (buf) => createHash("sha256").update(buf).digest("hex");

const browser = await puppeteer.launch({
  browser: "firefox",
  protocol: "webDriverBiDi",
  executablePath: process.env.FIREFOX || "/usr/bin/firefox-esr",
  headless: true,
  defaultViewport: { width: 1100, height: 520 },
  // Nothing outside 127.0.0.1 is reachable (nor wanted): keep Firefox's own traffic off.
  extraPrefsFirefox: {
    "network.captive-portal-service.enabled": false,
    "network.connectivity-service.enabled": false,
    "browser.safebrowsing.malware.enabled": false,
    "browser.safebrowsing.phishing.enabled": false,
    "browser.safebrowsing.downloads.enabled": false,
    "app.normandy.enabled": false,
    "network.dns.disablePrefetch": true,
    "network.http.speculative-parallel-limit": 0,
  },
});
try {
  const version = await browser.version();
  console.error("note: " + version + " via puppeteer-core (WebDriver BiDi)");
  const page = (await browser.pages())[0] || (await browser.newPage());
  const { consoleErrors, patches } = watchPage(page);

  const resp = await page.goto(base + "/", { waitUntil: "domcontentloaded" });
  check(resp && resp.status() === 200, "viewer page loads (" + (resp && resp.status()) + ")");
  await page.waitForFunction(() => document.body.dataset.session, { timeout: 60000 });
  const sid = await page.evaluate(() => document.body.dataset.session);
  check(/^[0-9a-f]{32}$/.test(sid), "the page created a session " + sid);
  const effects = await page.$$eval("#effects input[type=checkbox]", (l) => l.length);
  check(effects >= 13, "a checkbox per effect (" + effects + ")");
  check((await page.$$eval("#preset option", (l) => l.length)) >= 1,
        "preset picker filled from /v1/scene");

  // The stream shows a frame: the <img> gets the stream's size, i.e. Firefox decoded a part.
  await page.waitForFunction(() => {
    const i = document.getElementById("stream");
    return i.naturalWidth === 640 && i.naturalHeight === 360;
  }, { timeout: 60000 });
  check(true, "the stream shows frames (640x360)");
  const img = await page.$("#stream");
  // A refining server changes the picture for a while: compare against its final one.
  check(await waitStill(page, 45000), "the stream goes still (refinement, if any, ends)");
  await sleep(300);
  const shot = async () => Buffer.from(await img.screenshot());
  const before = await shot();
  await sleep(500);
  // At rest (no animation) the shown frame holds still, so a change below is the patch's doing.
  check((await shot()).equals(before),
        "the shown frame is steady before any change (" + before.length + " B png)");

  // Move the focus slider with the mouse, far from where it starts.
  const box = await (await page.$("#focus")).boundingBox();
  const startPos = await page.$eval("#focus", (e) => +e.value);
  const x = startPos > 500 ? box.x + box.width * 0.04 : box.x + box.width * 0.96;
  const isPatch = (r) => r.request().method() === "PATCH" && r.url().includes(sid);
  const patchResp = page.waitForResponse(isPatch, { timeout: 30000 });
  await page.mouse.click(x, box.y + box.height / 2);
  const pr = await patchResp;
  // Everything below waits for the patched frame (up to a minute): a failed PATCH ends the test
  // at once, so a broken viewer fails in seconds.
  if (!check(pr.status() === 200,
             "moving the focus slider PATCHes the session (" + pr.status() + ")"))
    throw new Error("the focus PATCH failed (" + pr.status() + "): " +
                    (await pr.text()).slice(0, 300));
  // Over BiDi the request body is fetched from the browser (postData() is CDP-only).
  const body = patches.length ? await patches[0].fetchPostData() : "";
  check(/focus_distance/.test(body || ""), "the patch carries lens.focus_distance: " + body);
  check(patches.length && /merge-patch\+json/.test(patches[0].headers()["content-type"] || ""),
        "sent as application/merge-patch+json");
  // The page sets data-version once it has read the PATCH's body, which may be after the
  // response event: wait for it rather than read it at once.
  await page.waitForFunction(() => +document.body.dataset.version >= 2, { timeout: 10000 })
    .catch((e) => console.error("note: waiting for data-version >= 2: " + e.message));
  const ver = await page.evaluate(() => +document.body.dataset.version);
  check(ver >= 2, "session version bumped (" + ver + ")");

  // The next stream frame differs. Focus changes pixels only where the renderer implements
  // depth of field; elsewhere the exposure slider proves the same path (patch -> new part).
  const fx = await (await fetch(base + "/v1/effects")).json();
  const dof = fx.effects.some((e) => e.name === "dof" && e.implemented);
  const waitDiffers = async (ref) => {
    for (let i = 0; i < 240; i++) {
      await sleep(250);
      const s = await shot();
      if (!s.equals(ref)) {
        const w = await page.$eval("#stream", (e) => e.naturalWidth);
        console.error("note: frame " + digest(ref).slice(0, 12) + " -> " + digest(s).slice(0, 12) +
                      " after " + (i + 1) * 250 + " ms (naturalWidth " + w + ")");
        return true;
      }
    }
    return false;
  };
  if (dof) {
    check(await waitDiffers(before), "the next stream frame differs after the focus change");
  } else {
    console.error("note: this renderer does not implement dof; " +
                  "checking the stream with the EV100 slider");
    await sleep(1500); // the focus-only part (identical pixels) has arrived by now
    const ref = await shot();
    const evBox = await (await page.$("#ev100")).boundingBox();
    const evPos = await page.$eval("#ev100", (e) => +e.value);
    const evResp = page.waitForResponse(isPatch, { timeout: 30000 });
    await page.mouse.click(evPos > 500 ? evBox.x + evBox.width * 0.1 : evBox.x + evBox.width * 0.9,
                           evBox.y + evBox.height / 2);
    check((await evResp).status() === 200, "moving the EV100 slider PATCHes the session");
    check(await waitDiffers(ref), "the next stream frame differs after the slider change");
  }

  // The stream panel (parts, scale, samples, latency) and the refine / min_scale controls.
  await checkStreamPanel(page);
  await checkStreamControls(page, sid, base, patches);

  // Timings table shows the passes.
  await page.waitForFunction(() => document.querySelectorAll("#timings tr").length > 2,
                             { timeout: 30000 });
  const rows = await page.$$eval("#timings tr", (trs) => trs.map((t) => t.dataset.pass));
  check(rows.includes("gpu") && rows.length > 3, "per-pass timings shown: " + rows.join(","));
  check(consoleErrors.length === 0, "no console errors: " + consoleErrors.join(" | "));

  // Leaving the page deletes its session (pagehide, fetch keepalive), so closed tabs do not
  // hold server sessions until --session-ttl.
  await page.goto("about:blank");
  let left = 0;
  for (let i = 0; i < 50 && left !== 404; i++) {
    left = (await fetch(base + "/v1/sessions/" + sid)).status;
    if (left !== 404) await sleep(100);
  }
  check(left === 404, "leaving the page deletes its session (GET -> " + left + ")");
  await checkFallback(page, base);
  check(consoleErrors.length === 0, "no console errors after the fallback: " + consoleErrors.join(" | "));
} catch (e) {
  check(false, "viewer test raised: " + (e && e.stack ? e.stack : e));
} finally {
  await browser.close();
}
finish();
