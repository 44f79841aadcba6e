// The fit section's report and the page's editing tools, in Debian Chromium: the candidate
// structures of the default fit with the chosen one marked, the implied physics and a
// physics warning naming the term on a log built to violate a sign (uploaded through the file
// input); split and inserted speed-limit segments that the plan then keeps (read from the
// plan's own numbers); the scenario table's CSV export against the KPI values; a fit cancelled
// mid-way on a large log (the previous model kept, the page usable, the next fit completes).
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

test("split and inserted speed-limit segments: the plan keeps the new limits", async () => {
  await h.page.click("#use-example");
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("case truckA"), null, { timeout: T });
  await looped();
  const segs0 = await h.page.$$eval("#limits-table tbody tr", (rs) => rs.length);
  const seg = (i, k) => h.page.inputValue(`input[data-i="${i}"][data-k="${k}"]`).then(Number);
  const [from0, to0, kmh0] = [await seg(0, "from"), await seg(0, "to"), await seg(0, "kmh")];
  // Split the first segment at its middle and lower the second half's limit to 60 % of it.
  await h.page.click('button[aria-label="split segment 1"]');
  assert.equal(await h.page.$$eval("#limits-table tbody tr", (rs) => rs.length), segs0 + 1);
  const mid = await seg(0, "to");
  assert.ok(Math.abs(mid - (from0 + to0) / 2) < 0.1 && await seg(1, "from") === mid && await seg(1, "to") === to0, "split at the middle, contiguous");
  const low = Math.round(0.6 * kmh0);
  // Before: the plan drives faster than `low` somewhere in the second half.
  const inHalf = (p, a, b) => p.v.filter((_, i) => p.x[i] >= a && p.x[i + 1] <= b);
  const before = inHalf(await planState(), mid, to0);
  assert.ok(Math.max(...before) > (low / 3.6) * 1.05, `the old plan exceeds ${low} km/h there: ${Math.max(...before) * 3.6}`);
  await h.page.fill('input[data-i="1"][data-k="kmh"]', String(low));
  await h.page.dispatchEvent('input[data-i="1"][data-k="kmh"]', "change");
  // Insert a segment after the last one's predecessor: it takes the first half of the last.
  const n = segs0 + 1;
  const [lastFrom, lastTo] = [await seg(n - 1, "from"), await seg(n - 1, "to")];
  await h.page.click(`button[aria-label="insert after segment ${n - 1}"]`);
  assert.equal(await h.page.$$eval("#limits-table tbody tr", (rs) => rs.length), n + 1);
  const insTo = await seg(n - 1, "to");
  assert.ok(await seg(n - 1, "from") === lastFrom && Math.abs(insTo - (lastFrom + lastTo) / 2) < 0.1 && await seg(n, "from") === insTo, "inserted before the last segment's middle");
  const low2 = 40;
  await h.page.fill(`input[data-i="${n - 1}"][data-k="kmh"]`, String(low2));
  await h.page.dispatchEvent(`input[data-i="${n - 1}"][data-k="kmh"]`, "change");
  const tmin0 = await kpi("minTime");
  await h.page.click("#apply-route");
  await h.page.waitForFunction((t) => Number(document.getElementById("tmin").dataset.value) > t + 1, tmin0, { timeout: T });
  await h.page.$eval("#tf-slider", (el) => { el.value = "2.56"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  await looped();
  const p = await planState();
  assert.equal(p.status, "optimal");
  // The new limits hold on every segment of the plan's grid (to the solver's tolerance) and bind.
  const v1 = inHalf(p, mid, to0), v2 = inHalf(p, lastFrom, insTo);
  assert.ok(v1.length > 10 && v2.length > 10);
  assert.ok(Math.max(...v1) <= (low / 3.6) * (1 + 1e-4), `split half: ${Math.max(...v1) * 3.6} km/h > ${low}`);
  assert.ok(Math.max(...v2) <= (low2 / 3.6) * (1 + 1e-4), `inserted: ${Math.max(...v2) * 3.6} km/h > ${low2}`);
  assert.ok(Math.max(...v1) > (low / 3.6) * 0.95, "the split half's limit binds");
  // The plan's own KPI is its time on the new route.
  assert.ok(Math.abs((await kpi("finalTime")) - p.finalTime) < 1e-9);
});

test("the scenario CSV: its header, one row per scenario, energies equal to the KPI values", async () => {
  await h.page.click("#clear-scenarios");
  const kept = [];
  for (const slowdown of ["3", "8"]) {
    await h.page.$eval("#tf-slider", (el, s) => { el.value = s; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); }, slowdown);
    await h.page.waitForFunction((s) => Math.abs(Number(document.querySelector('[data-kpi="finalTime"]').dataset.value) / Number(document.getElementById("tmin").dataset.value) - 1 - s / 100) < 1e-9, Number(slowdown), { timeout: T });
    await looped();
    kept.push({ finalTime: await kpi("finalTime"), planned: await kpi("plannedEnergy"), realised: await kpi("realisedEnergy"), peak: await kpi("peakPower"), saving: await kpi("saving") });
    await h.page.click("#keep-scenario");
  }
  assert.equal(await h.page.getAttribute("#scenario-table", "data-rows"), "2");
  const [download] = await Promise.all([h.page.waitForEvent("download"), h.page.click("#export-scenarios")]);
  assert.equal(download.suggestedFilename(), "scenarios.csv");
  const text = readFileSync(await download.path(), "utf8");
  const lines = text.trimEnd().split("\n");
  assert.equal(lines[0], "scenario,final_time_s,planned_energy_J,realised_energy_J,peak_power_W,saving_vs_tmin,saving_vs_recorded");
  assert.equal(lines.length, 1 + kept.length);
  // Each row: a quoted name (it may hold commas), then numbers.
  lines.slice(1).forEach((line, i) => {
    const m = line.match(/^"((?:[^"]|"")*)",(.*)$/);
    assert.ok(m, line);
    const [tf, planned, realised, peak, saving, recorded] = m[2].split(",");
    const k = kept[i];
    assert.ok(m[1].includes(`T_f ${k.finalTime.toFixed(0)} s`), m[1]);
    assert.equal(Number(tf), k.finalTime);
    assert.equal(Number(planned), k.planned);
    assert.equal(Number(realised), k.realised);
    assert.equal(Number(peak), k.peak);
    assert.ok(Math.abs(Number(saving) - k.saving) < 1e-12, `${saving} vs ${k.saving}`);
    assert.equal(recorded, "", "no recorded trip on case A's route");
  });
  assert.ok(kept[1].planned < kept[0].planned, "the slower plan uses less energy");
});

test("a fit cancelled mid-way on a large log keeps the previous model; the page stays usable; the next fit completes", async () => {
  // A 1 h truck log at 50 Hz (180 000 samples) of another truck than case A's.
  const A = eco.cases().find((c) => c.id === "truckA");
  const plant = { ...A.plant, mass: 11000, motorLag: 0.4 };
  const log = eco.generateLog(plant, { cycle: "wltc_class3b", duration: 3600 - 0.02, sampleRate: 50, seed: 9 });
  let csv = "time_s,speed_mps,torque_Nm,slope_rad\n";
  for (let i = 0; i < log.t.length; i++) csv += `${log.t[i].toFixed(2)},${log.v[i].toFixed(4)},${log.u[i].toFixed(2)},${log.alpha[i].toFixed(6)}\n`;
  const file = `${shotDir}truck_large.csv`;
  writeFileSync(file, csv);
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("the trip of truck_large.csv"), null, { timeout: T });
  await h.page.fill("#unit-radius", String(plant.radius));
  await h.page.click("#apply-mapping");
  await looped();
  const theta = await h.page.textContent("#theta-table");
  const planned = await kpi("plannedEnergy");
  const planned0 = Number(await h.page.getAttribute("#plan-numbers", "data-planned"));
  // Fit again and cancel once the determinate bar has moved (candidates done, before the end).
  await h.page.click("#fit-run");
  await h.page.waitForFunction(() => {
    const b = document.getElementById("fit-progress");
    return !b.hidden && Number(b.dataset.done) >= 1 && Number(b.dataset.done) < Number(b.dataset.total);
  }, null, { timeout: T });
  const progress = await h.page.$eval("#fit-progress", (b) => [b.value, b.max]);
  assert.ok(progress[1] > 2 && progress[0] < progress[1], `determinate: ${progress}`);
  await h.page.click("#fit-cancel");
  await h.page.waitForFunction(() => /fit cancelled/.test(document.getElementById("fit-summary").textContent), null, { timeout: T });
  assert.equal(await h.page.isHidden("#fit-progress"), true);
  assert.equal(await h.page.isDisabled("#fit-run"), false);
  assert.equal(await h.page.textContent("#theta-table"), theta, "previous model kept");
  assert.equal(await kpi("plannedEnergy"), planned, "previous plan kept");
  // The page is usable: a new final time re-plans with the kept model.
  await h.page.$eval("#tf-slider", (el) => { el.value = "5"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  await h.page.waitForFunction((n) => Number(document.getElementById("plan-numbers").dataset.planned) > n, planned0, { timeout: T });
  await looped();
  assert.ok(Math.abs(await kpi("finalTime") / await kpi("minTime") - 1.05) < 1e-9, "planned at the new final time");
  assert.notEqual(await kpi("plannedEnergy"), planned, "a new plan with the kept model");
  // A new fit completes: its progress reaches the end and the table is drawn again.
  await h.page.click("#fit-run");
  await h.page.waitForFunction(() => document.getElementById("fit-summary").textContent.includes("speed fit"), null, { timeout: T });
  await looped();
  assert.equal(await h.page.textContent("#theta-table"), theta, "the same log and options give the same model");
  assert.equal(await h.page.getAttribute("#engine-status", "hidden"), "", "no worker reported as crashed");
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
