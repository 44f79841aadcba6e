// Shared e2e harness: the demo server on a free loopback port and Debian Chromium through
// playwright-core, recording console errors and every request's host.
import { chromium } from "playwright-core";
import { mkdirSync } from "node:fs";
import { serve } from "../../scripts/serve.mjs";

export const shotDir = new URL("../../target/e2e/", import.meta.url).pathname;
mkdirSync(shotDir, { recursive: true });

export async function start() {
  const server = await serve(0);
  const origin = `http://127.0.0.1:${server.address().port}`;
  const browser = await chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-quic", "--no-first-run", "--disable-component-update", "--disable-sync"],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const consoleErrors = [];
  const foreignRequests = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  page.on("request", (r) => { if (!r.url().startsWith(origin) && !r.url().startsWith("data:") && !r.url().startsWith("blob:")) foreignRequests.push(r.url()); });
  return {
    origin, browser, page, consoleErrors, foreignRequests,
    shot: (name) => page.screenshot({ path: `${shotDir}${name}.png`, fullPage: true }),
    async close() { await browser.close(); server.close(); },
  };
}
