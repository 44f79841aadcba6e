// The fit section's report, in Debian Chromium: the candidate structures of the default fit
// with the chosen one marked, the implied physics and a physics warning naming the term on a
// log built to violate a sign (uploaded through the file input).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, writeFileSync } from "node:fs";
import { start, shotDir } from "./harness.mjs";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const T = 180_000;
const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: T });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: T });
const kpi = (name) => h.page.$eval(`[data-kpi="${name}"]`, (el) => (el.dataset.value === "" ? null : Number(el.dataset.value)));
const looped = () => h.page.waitForFunction(() => {
  const dd = document.querySelector('[data-kpi="realisedEnergy"]');
  return dd && dd.dataset.value !== "" && !dd.dataset.stale && document.getElementById("busy").hidden;
}, null, { timeout: T });
const planState = () => h.page.evaluate(() => window.__ecoDebug.state().plan);

/** A CSV log of time [s], speed [m/s] and force [N] columns. */
function csvOf(log) {
  let csv = "time_s,speed_mps,force_N\n";
  for (let i = 0; i < log.t.length; i++) csv += `${log.t[i].toFixed(3)},${log.v[i].toFixed(5)},${log.u[i].toFixed(3)}\n`;
  return csv;
}

test("the default truck fit shows its candidate table, the chosen one marked, and the implied physics", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await looped();
  assert.equal(await h.page.inputValue("#fit-lag"), "auto", "the lag is a candidate by default");
  const rows = await h.page.$$eval("#candidate-table tbody tr", (rs) => rs.map((r) => ({ selected: r.dataset.selected, terms: r.dataset.terms, cells: [...r.cells].map((c) => c.textContent) })));
  assert.ok(rows.length >= 4, `${rows.length} candidates`);
  const chosen = rows.filter((r) => r.selected === "1");
  assert.equal(chosen.length, 1, "one chosen");
  const shown = await h.page.$$eval("#theta-table tbody tr", (rs) => rs.map((r) => r.dataset.term).filter((t) => t !== "lag"));
  assert.deepEqual(chosen[0].terms.split(",").sort(), shown.sort(), "the chosen candidate is the fitted structure");
  assert.match(chosen[0].cells[0], /chosen/);
  // Held-out fit % and physics columns are filled for every candidate.
  for (const r of rows) {
    assert.ok(Number.isFinite(Number(r.cells[6])), `held-out fit ${r.cells[6]}`);
    assert.match(r.cells[8], /^(ok|violates: .+)$/);
  }
  // The case A truck: 1/θ_u R is its equivalent mass; its mass and the rotating inertia are
  // known (presets): m_eq between the mass and 1.2 × it, the grade share m/m_eq in 0.8 … 1.
  const A = eco.cases().find((c) => c.id === "truckA");
  const m = A.plant.mass;
  const meq = await kpi("equivalentMass");
  assert.ok(meq > m && meq < 1.2 * m, `m_eq ${meq} kg for a ${m} kg truck`);
  const share = await kpi("gradeShare");
  assert.ok(share > 0.8 && share <= 1.0, `grade share ${share}`);
  assert.ok(await kpi("roadLoadA") > 0 && await kpi("roadLoadC") > 0, "road load decelerates");
  assert.match(await h.page.textContent("#implied-summary"), /Every coefficient has its physical sign/);
  assert.equal(await h.page.getAttribute("#physics-warnings", "data-count"), "0");
});

test("a log whose speed and input are uncorrelated noise: the warning names the violated term", async () => {
  // Speed and force as two independent seeded Gaussian AR(1) processes (time constant 20 s,
  // 10 Hz, 300 s): smooth enough to be fitted, unrelated by construction.
  let s = 4;
  const uniform = () => { s = (s * 1664525 + 1013904223) >>> 0; return s / 2 ** 32; };
  const gauss = () => Math.sqrt(-2 * Math.log(uniform() + 1e-12)) * Math.cos(2 * Math.PI * uniform());
  const n = 3000, dt = 0.1, a = Math.exp(-dt / 20), t = [], v = [], u = [];
  let x = 0, y = 0;
  for (let k = 0; k < n; k++) {
    x = a * x + Math.sqrt(1 - a * a) * gauss();
    y = a * y + Math.sqrt(1 - a * a) * gauss();
    t.push(k * dt); v.push(15 + 3 * x); u.push(2000 + 1500 * y);
  }
  const csv = csvOf({ t, v, u });
  const file = `${shotDir}uncorrelated_noise.csv`;
  writeFileSync(file, csv);
  // The package on the same file, as the page reads and fits it.
  const log = eco.parseLog(csv, eco.inspectLog(csv).suggested);
  const fit = eco.fitModel(log, { inputLag: "auto" });
  const bad = fit.physics.filter((c) => !c.ok).map((c) => c.term);
  assert.ok(bad.length > 0, `the log violates a rule: ${JSON.stringify(fit.physics)}`);
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForFunction(() => document.getElementById("fit-summary").textContent.includes("speed fit") &&
    document.getElementById("log-summary").textContent.includes("uncorrelated_noise.csv"), null, { timeout: T });
  await idle();
  const items = await h.page.$$eval("#physics-warnings li[data-term]", (l) => l.map((e) => ({ term: e.dataset.term, text: e.textContent })));
  assert.deepEqual(items.map((i) => i.term).sort(), [...bad].sort(), JSON.stringify(items));
  for (const i of items) {
    assert.ok(i.text.includes(`“${i.term}”`), `names the term: ${i.text}`);
    assert.match(i.text, /should be/);
  }
  assert.doesNotMatch(await h.page.textContent("#implied-summary"), /Every coefficient has its physical sign/);
  await h.page.locator("#fit-section").screenshot({ path: `${shotDir}fit-physics-warning.png` });
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
