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
