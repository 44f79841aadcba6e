// The page in Debian Chromium through playwright-core, against the demo server: the default
// case, a log upload, a malformed CSV, T_f below T_min, an edited speed limit, the sweep with
// its progress bar while the page stays responsive; no console error, no foreign request.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { writeFileSync, mkdirSync } from "node:fs";
import { readFileSync } from "node:fs";
import { start, shotDir } from "./harness.mjs";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const num = (s) => Number(String(s).replace(/[^0-9.eE+-]/g, ""));
const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 60_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 60_000 });

test("the default truck case renders its fit, plan, closed loop and numbers", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  const terms = await h.page.$$eval("#theta-table tbody tr", (rs) => rs.map((r) => r.dataset.term));
  assert.deepEqual(terms.filter((t) => t !== "lag").sort(), ["1", "alpha", "u", "v2"]);
  for (const id of ["chart-fit", "chart-speed", "chart-control"]) {
    assert.ok(await h.page.$(`#${id} canvas`), `${id} has a canvas`);
    assert.ok(num(await h.page.getAttribute(`#${id}`, "data-points")) > 10, `${id} has data`);
  }
  const energy = num(await h.page.textContent("#kpi-energy"));
  assert.ok(energy > 20 && energy < 40, `energy ${energy} kWh`);
  assert.ok(num(await h.page.textContent("#tmin")) > 900, "T_min shown");
  assert.match(await h.page.textContent("#plan-status"), /optimal|iterationLimit/);
  await h.shot("01-default-case");
});

test("uploading a fixture log gives the expected θ table", async () => {
  const log = eco.generateLog({ kind: "truck", ...eco.cases()[0].plant }, { cycle: "us06", duration: 250, seed: 11 });
  let csv = "time_s,speed_kmh,torque,alpha\n";
  for (let i = 0; i < log.t.length; i++) csv += `${log.t[i].toFixed(2)},${(log.v[i] * 3.6).toFixed(4)},${log.u[i].toFixed(2)},${log.alpha[i].toFixed(6)}\n`;
  mkdirSync(shotDir, { recursive: true });
  const file = `${shotDir}fixture_log.csv`;
  writeFileSync(file, csv);
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForFunction(() => document.getElementById("log-summary").textContent.startsWith("fixture_log.csv"), null, { timeout: 30_000 });
  await idle();
  // The speed unit is left to the package's header detection (speed_kmh): the θ below are
  // only right if it read km/h.
  assert.equal(await h.page.inputValue("#unit-speed"), "", "unit from the header");
  assert.match(await h.page.textContent("#route-summary"), /the trip of fixture_log\.csv/);
  assert.equal(await h.page.getAttribute("#loop-vehicle", "data-plant"), "model", "the closed loop simulates the fitted vehicle");
  const rows = await h.page.$$eval("#theta-table tbody tr", (rs) => rs.map((r) => [r.dataset.term, r.cells[1].textContent]));
  const truth = { u: 1 / 4000, 1: -0.006 * 9.81, v2: -(1.29 * 0.5 * 10) / 80000, alpha: -9.81 };
  for (const [term, value] of rows) {
    if (term === "lag") { assert.ok(Math.abs(Number(value) - 1) < 0.05, `lag ${value}`); continue; }
    assert.ok(term in truth, `unexpected term ${term}`);
    assert.ok(Math.abs(Number(value) / truth[term] - 1) < 0.01, `${term} = ${value}`);
  }
  await h.shot("02-uploaded-log");
});

test("a malformed CSV shows its row and column and keeps the previous results", async () => {
  const before = await h.page.textContent("#theta-table");
  const file = `${shotDir}bad_log.csv`;
  writeFileSync(file, "time_s,speed_kmh,torque,alpha\n0,0,100,0\n0.1,1.5,100,0\n0.2,abc,100,0\n");
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForSelector("#log-error:not([hidden])");
  const msg = await h.page.textContent("#log-error");
  assert.match(msg, /row 3/);
  assert.match(msg, /speed_kmh/);
  assert.equal(await h.page.textContent("#theta-table"), before, "previous fit kept");
  assert.ok(await h.page.$("#chart-speed canvas"), "previous plan kept");
  await h.shot("03-malformed-csv");
});

test("T_f below T_min shows the minimum time instead of a plan", async () => {
  // Back to case A (its route, limits and truth plant) for the route edits below.
  await h.page.click("#use-example");
  await h.page.waitForFunction(() => Number(document.querySelector('[data-kpi="minTime"]').dataset.value) > 900 && document.querySelector('[data-kpi="realisedEnergy"]').dataset.value !== "", null, { timeout: 120_000 });
  await idle();
  const tmin = num(await h.page.textContent("#tmin"));
  await h.page.fill("#tf", String(Math.floor(tmin * 0.9)));
  await h.page.dispatchEvent("#tf", "change");
  await h.page.click("#plan-run");
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status === "infeasible", null, { timeout: 60_000 });
  const text = await h.page.textContent("#plan-status");
  assert.match(text, /below the minimum time/);
  assert.ok(text.includes(tmin.toFixed(1)), `${text} names T_min ${tmin}`);
  await h.shot("04-infeasible");
  await h.page.fill("#tf", String(Math.ceil(tmin * 1.03)));
  await h.page.dispatchEvent("#tf", "change");
});

test("editing a speed limit changes the plan", async () => {
  await h.page.click("#plan-run");
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status !== "infeasible", null, { timeout: 60_000 });
  await idle();
  const e1 = num(await h.page.textContent("#kpi-energy"));
  const tmin1 = num(await h.page.textContent("#tmin"));
  // Lower the 80 km/h limit of the second segment to 60 km/h.
  await h.page.fill('input[data-i="1"][data-k="kmh"]', "60");
  await h.page.dispatchEvent('input[data-i="1"][data-k="kmh"]', "change");
  await h.page.click("#apply-route");
  await h.page.waitForFunction((t) => Number(document.getElementById("tmin").textContent) > t + 1, tmin1, { timeout: 60_000 });
  await idle();
  // The old T_f may now be below the new T_min: choose 2.56 % above the new one.
  await h.page.$eval("#tf-slider", (el) => { el.value = "2.56"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status !== "infeasible" && document.getElementById("kpi-energy"), null, { timeout: 60_000 });
  await idle();
  const e2 = num(await h.page.textContent("#kpi-energy"));
  assert.notEqual(e1, e2);
  await h.shot("05-edited-limit");
});

test("the sweep completes with its progress bar and table while the page stays responsive", async () => {
  // 41 slowdowns: the spatial planner sweeps 3 in about 0.3 s, too quickly to click during it.
  await h.page.fill("#slowdowns", "0, 0.25:0.25:10");
  await h.page.click("#sweep-run");
  await h.page.waitForSelector("#sweep-progress:not([hidden])");
  // While the worker runs the sweep, the main thread answers a click at once.
  const t0 = Date.now();
  await h.page.click("#mapping summary");
  const answered = await h.page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => ok(Date.now()))));
  assert.ok(answered - t0 < 1000, `UI answered after ${answered - t0} ms`);
  assert.equal(await h.page.$eval("#sweep-run", (b) => b.disabled), true, "sweep still running during the click");
  await h.page.waitForFunction(() => document.querySelectorAll("#sweep-table tbody tr").length === 41, null, { timeout: 120_000 });
  const p = await h.page.$eval("#sweep-progress", (b) => [b.value, b.max]);
  assert.equal(p[0], p[1]);
  const rel = await h.page.$$eval("#sweep-table tbody tr[data-status=optimal]", (rs) => rs.map((r) => Number(r.cells[3].textContent)));
  assert.ok(rel.length >= 39, `${rel.length} of 41 optimal`);
  assert.equal(rel[0], 1);
  for (let i = 1; i < rel.length; i++) assert.ok(rel[i] <= rel[i - 1] && rel[i] < 1, `relative energies ${rel}`);
  await h.shot("06-sweep");
});

test("a stop on the route costs time; a bad stop is named and the plan kept", async () => {
  await idle();
  const tmin1 = num(await h.page.textContent("#tmin"));
  await h.page.fill("#stops", "5000");
  await h.page.click("#apply-route");
  // braking to rest at 5 km (80 km/h) and starting again costs about v/a = 28 s
  await h.page.waitForFunction((t) => Number(document.getElementById("tmin").textContent) > t + 10, tmin1, { timeout: 60_000 });
  await idle();
  await h.page.$eval("#tf-slider", (el) => { el.value = "2.56"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  await h.page.waitForFunction(() => ["optimal", "iterationLimit"].includes(document.getElementById("plan-status").dataset.status), null, { timeout: 60_000 });
  await idle();
  const planned = await h.page.textContent("#kpi-energy");
  await h.shot("06b-stop");
  await h.page.fill("#stops", "5000, 99999");
  await h.page.click("#apply-route");
  await h.page.waitForSelector("#route-error:not([hidden])");
  assert.match(await h.page.textContent("#route-error"), /stop 1/);
  await h.page.fill("#stops", "5000, x");
  await h.page.click("#apply-route");
  await h.page.waitForFunction(() => document.getElementById("route-error").textContent.includes('"x"'), null, { timeout: 10_000 });
  assert.equal(await h.page.textContent("#kpi-energy"), planned, "previous plan kept");
  await h.page.fill("#stops", "5000");
  await h.page.click("#apply-route");
  await h.page.waitForSelector("#route-error", { state: "hidden" });
  await idle();
});

test("state survives a reload; narrow screens work", async () => {
  await h.page.reload();
  await ready();
  assert.equal(await h.page.inputValue('input[data-i="1"][data-k="kmh"]'), "60");
  assert.equal(await h.page.inputValue("#stops"), "5000");
  await h.page.setViewportSize({ width: 375, height: 800 });
  await h.page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  const overflow = await h.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 1, `horizontal overflow ${overflow}px at 375 px`);
  await h.shot("07-narrow");
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
