// The page survives a crash (issue 22 item 4), in Debian Chromium: the planning worker closes
// itself, is killed from outside, throws an uncaught error, traps inside WebAssembly (a real
// wasm RuntimeError); the closed-loop worker is killed. Each time the page says so in words,
// starts a new worker, and the user's log, route and settings are still there and a new plan
// works. Saved state of another version (a malformed object, an older version field, unreadable
// JSON, an older key, a file record of another shape in IndexedDB) is dropped with a notice and
// the page starts from its defaults instead of breaking.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, writeFileSync } from "node:fs";
import { start, shotDir } from "./harness.mjs";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });
const docs = new URL("../../docs/screenshots/", import.meta.url).pathname;

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const ready = () => h.page.waitForFunction(() => ["1", "error"].includes(document.body.dataset.ready), null, { timeout: 180_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 180_000 });
const plannedCount = () => h.page.evaluate(() => Number(document.getElementById("plan-numbers").dataset.planned ?? 0));
const planned = (n) => h.page.waitForFunction((k) => Number(document.getElementById("plan-numbers").dataset.planned ?? 0) > k &&
  ["optimal", "iterationLimit"].includes(document.getElementById("plan-status").dataset.status) && document.getElementById("busy").hidden, n, { timeout: 180_000 });
const looped = () => h.page.waitForFunction(() => {
  const dd = document.querySelector('[data-kpi="realisedEnergy"]');
  return dd && dd.dataset.value !== "" && !dd.dataset.stale && document.getElementById("busy").hidden;
}, null, { timeout: 180_000 });
const crashes = () => h.page.evaluate(() => Number(document.getElementById("engine-status").dataset.crashes ?? 0));
/** What the user entered, as the page shows it. */
const userState = () => h.page.evaluate(() => ({
  log: document.getElementById("log-summary").textContent,
  route: document.getElementById("route-summary").textContent,
  segments: [...document.querySelectorAll("#limits-table tbody input")].map((e) => e.value),
  stops: document.getElementById("stops").value,
  accel: document.getElementById("accel-max").value,
  mass: document.getElementById("dist-mass").value,
  theta: document.getElementById("theta-table").textContent,
  saved: JSON.parse(localStorage.getItem("ecodrive.state.v2")),
}));

test("a crashed worker is said in words and replaced; the log, route and settings stay; the next plan works", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
  // The user's own log (a truck on US06), route edits and settings.
  const log = eco.generateLog({ kind: "truck", ...eco.cases()[0].plant }, { cycle: "us06", duration: 250, seed: 3 });
  let csv = "time_s,speed_kmh,torque,alpha\n";
  for (let i = 0; i < log.t.length; i++) csv += `${log.t[i].toFixed(2)},${(log.v[i] * 3.6).toFixed(4)},${log.u[i].toFixed(2)},${log.alpha[i].toFixed(6)}\n`;
  const file = `${shotDir}crash_log.csv`;
  writeFileSync(file, csv);
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("the trip of crash_log.csv"), null, { timeout: 180_000 });
  await looped();
  await h.page.fill("#dist-mass", "1.2");
  await h.page.dispatchEvent("#dist-mass", "change");
  await looped();
  await h.page.fill('input[data-i="0"][data-k="kmh"]', String(Number(await h.page.inputValue('input[data-i="0"][data-k="kmh"]')) + 10));
  await h.page.dispatchEvent('input[data-i="0"][data-k="kmh"]', "change");
  let n = await plannedCount();
  await h.page.click("#apply-route");
  await planned(n);
  await looped();
  const mine = await userState();
  assert.match(mine.log, /^crash_log\.csv/);
  assert.equal(await h.page.isHidden("#engine-status"), true, "no crash yet, no notice");

  for (const [how, which] of [["close", "plan"], ["terminate", "plan"], ["throw", "plan"], ["trap", "plan"], ["terminate", "loop"]]) {
    const c0 = await crashes();
    n = await plannedCount();
    await h.page.evaluate(([a, b]) => window.__ecoDebug.crashWorker(a, b), [how, which]);
    // A plan asked for at once: it may meet the dying worker (and fail in words) or the new one.
    await h.page.click("#plan-run");
    await h.page.waitForFunction((c) => Number(document.getElementById("engine-status").dataset.crashes ?? 0) > c, c0, { timeout: 30_000 });
    const notice = await h.page.textContent("#engine-status-text");
    assert.equal(await h.page.isVisible("#engine-status"), true, `${how}: the notice is visible`);
    assert.match(notice, new RegExp(`The ${which === "plan" ? "planning" : "closed-loop"} worker stopped unexpectedly`), notice);
    assert.match(notice, /A new one has been started\. Your log, route and settings are kept/, notice);
    if (how === "trap") assert.match(notice, /trap inside WebAssembly/, notice);
    assert.equal(await crashes(), c0 + 1, `${how}: one crash noticed, not more`);
    await idle();
    if (!(await h.page.isHidden("#route-error"))) assert.match(await h.page.textContent("#route-error"), /worker stopped unexpectedly|trapped/, "a failed plan says why");
    // The next plan works on the new worker, and the closed loop after it.
    n = await plannedCount();
    await h.page.click("#plan-run");
    await planned(n);
    await looped();
    assert.equal(await h.page.isHidden("#route-error"), true, `${how}: no error after the new plan`);
    const now = await userState();
    assert.deepEqual(now, mine, `${how}: the user's log, route and settings are kept`);
    if (how === "trap") await h.page.locator("header").screenshot({ path: `${docs}07-worker-crash-notice.png` });
  }
  await h.page.click("#engine-status-dismiss");
  assert.equal(await h.page.isHidden("#engine-status"), true, "dismissed");
  // A reload after the crashes restores the same log, route and settings from the store.
  await h.page.reload();
  await ready();
  await looped();
  const after = await userState();
  assert.deepEqual({ ...after, theta: null }, { ...mine, theta: null }, "kept across a reload");
});

/** Loads the page with `setup` run first in the page's origin (before the page's own scripts). */
async function loadWith(setup, arg) {
  // A blank document of the page's origin (so its storage), without the page's scripts.
  await h.page.route(`${h.origin}/__blank`, (r) => r.fulfill({ contentType: "text/html", body: "<!doctype html><title>blank</title><link rel=\"icon\" href=\"data:,\">" }));
  await h.page.goto(`${h.origin}/__blank`);
  await h.page.evaluate(setup, arg);
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
}

const clearAll = () => new Promise((ok) => {
  localStorage.clear();
  const r = indexedDB.deleteDatabase("ecodrive-files");
  r.onsuccess = r.onerror = r.onblocked = () => ok();
});

for (const [name, raw, why] of [
  ["a malformed object (segments as text, limits as a list)", JSON.stringify({ source: "truck", segments: "0-1000 m at 50", limits: [0.8, -4000, 4000], tf: 900 }), /field “segments”/],
  ["another version's state", JSON.stringify({ version: 1, source: "truck", segments: [{ from: 0, to: 1000, kmh: 50 }] }), /written by version 1 of the page, this is version 2/],
  ["unreadable JSON", "{\"source\": \"truck\", \"segments\": [", /not readable JSON/],
]) {
  test(`saved state: ${name} is dropped with a notice; the page starts from its defaults`, async () => {
    await loadWith(async (text) => {
      await (async () => new Promise((ok) => { localStorage.clear(); const r = indexedDB.deleteDatabase("ecodrive-files"); r.onsuccess = r.onerror = r.onblocked = () => ok(); }))();
      localStorage.setItem("ecodrive.state.v2", text);
    }, raw);
    assert.equal(await h.page.evaluate(() => document.body.dataset.ready), "1", "the page is not broken");
    assert.equal(await h.page.isVisible("#store-warning"), true);
    const w = await h.page.textContent("#store-warning");
    assert.match(w, /could not be used/);
    assert.match(w, why, w);
    // The defaults: case A planned, and a state of this version saved in place of the old one.
    assert.match(await h.page.textContent("#route-summary"), /case truckA, 20\.00 km/);
    assert.match(await h.page.textContent("#plan-status"), /optimal|iterationLimit/);
    const saved = await h.page.evaluate(() => JSON.parse(localStorage.getItem("ecodrive.state.v2")));
    assert.equal(saved.version, 2);
    assert.ok(Array.isArray(saved.segments) && saved.segments.length === 6, "case A's segments");
    if (name.startsWith("a malformed")) await h.page.locator("header").screenshot({ path: `${docs}08-old-state-dropped.png` });
    // Loaded again, this state is used as it is: no notice.
    await h.page.reload();
    await ready();
    assert.equal(await h.page.isHidden("#store-warning"), true, "no notice for this version's state");
  });
}

test("saved state: an older version's key and a log record of another shape in IndexedDB are dropped with notices", async () => {
  await loadWith(async () => {
    await new Promise((ok) => { localStorage.clear(); const r = indexedDB.deleteDatabase("ecodrive-files"); r.onsuccess = r.onerror = r.onblocked = () => ok(); });
    localStorage.setItem("ecodrive.state.v1", JSON.stringify({ tf: 1000, log: "…" }));
    // A state of this version that says an uploaded log is kept, and a record of another shape.
    localStorage.setItem("ecodrive.state.v2", JSON.stringify({ version: 2, source: "upload", logName: "old.csv", segments: [{ from: 0, to: 1000, kmh: 50 }], slope: [[0, 0], [1000, 0]] }));
    await new Promise((ok, fail) => {
      const r = indexedDB.open("ecodrive-files", 1);
      r.onupgradeneeded = () => r.result.createObjectStore("files");
      r.onsuccess = () => { const tx = r.result.transaction("files", "readwrite"); tx.objectStore("files").put({ file: "old.csv", bytes: [1, 2, 3] }, "log"); tx.oncomplete = () => { r.result.close(); ok(); }; tx.onerror = () => fail(tx.error); };
      r.onerror = () => fail(r.error);
    });
  });
  assert.equal(await h.page.evaluate(() => document.body.dataset.ready), "1", "the page is not broken");
  const w = await h.page.textContent("#store-warning");
  assert.match(w, /older version of this page were found and dropped/, w);
  assert.match(w, /driving log kept in this browser was stored by another version.*dropped/, w);
  assert.equal(await h.page.evaluate(() => localStorage.getItem("ecodrive.state.v1")), null, "the old key is gone");
  assert.match(await h.page.textContent("#plan-status"), /optimal|iterationLimit/, "the truck example instead");
  const rec = await h.page.evaluate(() => new Promise((ok) => {
    const r = indexedDB.open("ecodrive-files", 1);
    r.onsuccess = () => { const g = r.result.transaction("files").objectStore("files").get("log"); g.onsuccess = () => ok(g.result ?? null); };
  }));
  assert.notDeepEqual(rec, { file: "old.csv", bytes: [1, 2, 3] }, "the foreign record is gone");
  await h.page.evaluate(clearAll);
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
