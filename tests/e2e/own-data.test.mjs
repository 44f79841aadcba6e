// The page on the user's own data (issue 19), in Debian Chromium: files the page does not ship
// are read from data/logs/ (and one generated here by the package) and uploaded through the
// file inputs. The real BEV road log 001 is mapped and read with the page's controls, fitted
// with the EV preset, validated on the UDDS dyno log, planned on its own trip and simulated on
// the fitted vehicle; a truck log of another truck than case A's likewise; T_f below T_min
// clears the charts; a reload restores route, slope and model; axe-core finds no serious or
// critical violation; every control is reachable by keyboard. The expected numbers are the
// package's own, computed here in Node on the same inputs. Screenshots: docs/screenshots/.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, writeFileSync } from "node:fs";
import { start, shotDir } from "./harness.mjs";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });
const logs = new URL("../../data/logs/", import.meta.url).pathname;
const docs = new URL("../../docs/screenshots/", import.meta.url).pathname;
const ROAD = `${logs}bev_motives_road_001_urban_2hz.csv`;
const UDDS = `${logs}bev_motives_dyno_udds_2hz.csv`;

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 180_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 180_000 });
const kpi = (name) => h.page.$eval(`[data-kpi="${name}"]`, (el) => (el.dataset.value === "" ? null : Number(el.dataset.value)));
const text = (id) => h.page.textContent(`#${id}`);
const shot = (name) => h.page.screenshot({ path: `${docs}${name}.png`, fullPage: true });
/** Waits for a closed loop of the shown plan (a realised energy that is not stale). */
const looped = () => h.page.waitForFunction(() => {
  const dd = document.querySelector('[data-kpi="realisedEnergy"]');
  return dd && dd.dataset.value !== "" && !dd.dataset.stale && document.getElementById("busy").hidden;
}, null, { timeout: 180_000 });

// The package on the same inputs, as the page calls it.
const roadText = readFileSync(ROAD, "utf8");
const ins = eco.inspectLog(roadText);
const PRESET = { massMin: 800, massMax: 4000, driveEfficiencyMin: 0.5, regenEfficiencyMin: 0.5 };

test("the real BEV road log 001: mapped, read, EV preset, validated on UDDS, planned on its own trip, closed loop on the fitted vehicle", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
  await h.page.setInputFiles("#log-file", ROAD);
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("the trip of bev_motives_road_001"), null, { timeout: 180_000 });
  await looped();
  // The mapping starts from inspectLog: battery power, elevation, kind electric.
  assert.equal(await h.page.inputValue("#col-power"), "batt_power_W");
  assert.equal(await h.page.inputValue("#col-elevation"), "elevation_m");
  assert.equal(await h.page.inputValue("#unit-input"), "power");
  assert.equal(await h.page.isChecked("#opt-elev"), true, "slope from elevation suggested");
  assert.equal(await h.page.isChecked('input[name=kind][value=electric]'), true, "electric preselected");
  assert.match(await text("log-inspection"), /3039 data rows/);
  // Read log with the page's controls (re-reads the kept file), then validate on UDDS.
  await h.page.click("#apply-mapping");
  await h.page.setInputFiles("#val-file", UDDS);
  await h.page.waitForFunction(() => document.getElementById("ev-validation-summary").textContent.includes("bev_motives_dyno_udds_2hz.csv"), null, { timeout: 180_000 });
  await looped();
  const log = eco.parseLog(roadText, { ...ins.suggested, columns: { ...ins.suggested.columns, input: "batt_power_W" } });
  const fit = eco.fitEv(log, PRESET);
  const uddsText = readFileSync(UDDS, "utf8");
  const test = eco.parseLog(uddsText, eco.inspectLog(uddsText).suggested);
  const val = eco.validateModel(fit.model, test, { derivativeWindow: fit.derivativeWindow });
  assert.ok(Math.abs(await kpi("fitPercent") - fit.report.fitPercent) < 1e-6, `fit ${await kpi("fitPercent")} vs ${fit.report.fitPercent}`);
  assert.ok(Math.abs(await kpi("validationFit") - val.fitPercent) < 1e-6);
  assert.ok(Math.abs(await kpi("validationEnergyError") - val.energy.errorPercent / 100) < 1e-9);
  assert.ok(Math.abs(await kpi("validationMeasuredEnergy") / 3.6e6 - 1.364) < 0.01, "UDDS measured energy");
  // The road model over-predicts the dyno cycle (the road's elevation and load are in its road
  // load; the dyno log is flat): the page says what that means, in words.
  assert.ok(val.energy.errorPercent > 5, `UDDS energy error ${val.energy.errorPercent} %`);
  const note = await text("val-energy-note");
  assert.ok(note.includes(`${val.energy.errorPercent.toFixed(1)} % more battery energy`), note);
  assert.match(note, /not from a failed fit/);
  assert.match(note, /elevation and the validation log is flat/);
  const mass = Number((await text("ev-mass")).replace(/[^0-9.]/g, ""));
  assert.ok(mass > 1500 && mass < 2300, `m_eq ${mass} kg`);
  // Planned on its own trip: T_f = the recorded time in motion; recorded energy and saving.
  const trip = eco.tripFromLog(log);
  assert.ok(Math.abs(await kpi("finalTime") - trip.movingTime) < 1e-6, "T_f = recorded time in motion");
  assert.ok(Math.abs(await kpi("recordedEnergy") - trip.recordedMovingEnergy) < 1e-3);
  const planned = await kpi("plannedEnergy"), realised = await kpi("realisedEnergy");
  assert.ok(Math.abs(realised / planned - 1) < 0.05, `realised ${realised} J vs planned ${planned} J`);
  const saving = await kpi("tripSaving");
  assert.ok(Math.abs(saving - (1 - planned / trip.recordedMovingEnergy)) < 1e-9 && saving > 0.05, `saving ${saving}`);
  assert.equal(await h.page.getAttribute("#loop-vehicle", "data-plant"), "model");
  assert.match(await text("loop-vehicle"), /your fitted vehicle/);
  assert.equal(await h.page.$$eval("#loop-flags li", (l) => l.length), 0, await text("loop-flags"));
  assert.ok(await kpi("limitExcess") < 2 / 3.6 && await kpi("feedbackShare") < 0.2);
  // The recorded drive is drawn beside the plan; every chart names its axes.
  const legend = await h.page.$$eval("#chart-speed .u-legend .u-label", (l) => l.map((e) => e.textContent));
  assert.ok(legend.some((l) => /recorded drive/.test(l)) && legend.some((l) => /plan/.test(l)) && legend.some((l) => /realised/.test(l)), legend.join("|"));
  for (const id of ["chart-fit", "chart-validation", "chart-speed", "chart-control"]) {
    assert.ok((await h.page.getAttribute(`#${id}`, "data-y-label")).includes("["), `${id} y axis has a unit`);
  }
  await shot("01-bev-road-001-fit-validation");
  await h.page.locator("#plan-section").screenshot({ path: `${docs}02-bev-road-001-plan-vs-recorded.png` });
  // A scenario kept, a second at +10 % mass; the table and its CSV.
  await h.page.click("#keep-scenario");
  await h.page.fill("#dist-mass", "1.1");
  await h.page.dispatchEvent("#dist-mass", "change");
  await looped();
  await h.page.click("#keep-scenario");
  assert.equal(await h.page.getAttribute("#scenario-table", "data-rows"), "2");
});

test("T_f below T_min clears the charts; a reload restores route, slope and model", async () => {
  const tmin = await kpi("minTime");
  const segs = await h.page.$$eval("#limits-table tbody input", (l) => l.map((e) => e.value));
  const theta = await text("theta-table");
  const slopePoints = (await text("route-summary")).match(/slope at (\d+) points/)[1];
  const planned = await kpi("plannedEnergy");
  await h.page.fill("#tf", String(Math.floor(tmin * 0.9)));
  await h.page.dispatchEvent("#tf", "change");
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status === "infeasible", null, { timeout: 60_000 });
  for (const id of ["chart-speed", "chart-control"]) assert.equal(await h.page.$(`#${id} canvas`), null, `${id} cleared`);
  for (const n of ["plannedEnergy", "realisedEnergy", "tripSaving"]) assert.equal(await kpi(n), null, `${n} cleared`);
  await h.page.locator("#plan-section").screenshot({ path: `${docs}03-infeasible-final-time.png` });
  await h.page.click("#use-trip");
  await looped();
  await h.page.reload();
  await ready();
  await looped();
  assert.deepEqual(await h.page.$$eval("#limits-table tbody input", (l) => l.map((e) => e.value)), segs, "route table");
  assert.equal((await text("route-summary")).match(/slope at (\d+) points/)[1], slopePoints, "slope kept");
  assert.equal(await text("theta-table"), theta, "model");
  // (the plan before the reload was warm-started: equal to the solver tolerance)
  assert.ok(Math.abs(await kpi("plannedEnergy") / planned - 1) < 1e-4, `same plan after the reload: ${await kpi("plannedEnergy")} J vs ${planned} J`);
  assert.equal(await h.page.getAttribute("#scenario-table", "data-rows"), "2", "scenarios kept");
});

test("a truck log of another truck than case A's: planned on its trip, realised within 5 %", async () => {
  const A = eco.cases()[0];
  const plant = { ...A.plant, mass: 12000, dragCoefficient: 0.6, frontalArea: 8, rollingResistance: 0.008, motorLag: 0.6 };
  const log = eco.generateLog(plant, { cycle: "hwfet", duration: 600, seed: 5 });
  let csv = "time_s,speed_kmh,torque_Nm,slope_rad\n";
  for (let i = 0; i < log.t.length; i++) csv += `${log.t[i].toFixed(2)},${(log.v[i] * 3.6).toFixed(4)},${log.u[i].toFixed(2)},${log.alpha[i].toFixed(6)}\n`;
  const file = `${shotDir}truck_12t.csv`;
  writeFileSync(file, csv);
  await h.page.setInputFiles("#log-file", file);
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("the trip of truck_12t.csv"), null, { timeout: 180_000 });
  assert.equal(await h.page.isChecked('input[name=kind][value=road]'), true);
  assert.equal(await h.page.inputValue("#unit-input"), "torque");
  await h.page.fill("#unit-radius", String(plant.radius));
  await h.page.click("#apply-mapping");
  await looped();
  assert.ok(await kpi("fitPercent") > 95, `fit ${await kpi("fitPercent")} %`);
  assert.equal(await h.page.getAttribute("#loop-vehicle", "data-plant"), "model");
  const planned = await kpi("plannedEnergy"), realised = await kpi("realisedEnergy");
  assert.ok(Math.abs(realised / planned - 1) < 0.05, `realised ${realised} J vs planned ${planned} J`);
  assert.equal(await kpi("recordedEnergy"), null, "no battery power in this log: no recorded energy");
  assert.equal(await h.page.getAttribute("#scenario-table", "data-rows"), "2");
  await shot("04-truck-own-trip");
});

test("accessibility: no serious or critical axe violation; every control reachable by keyboard", async () => {
  const axe = readFileSync(new URL("../../node_modules/axe-core/axe.min.js", import.meta.url), "utf8");
  const result = await h.page.evaluate(`${axe}; axe.run(document, { resultTypes: ["violations"] }).then((r) => r.violations.map((v) => ({ id: v.id, impact: v.impact, nodes: v.nodes.slice(0, 3).map((n) => n.target.join(" ")) })))`);
  const bad = result.filter((v) => v.impact === "serious" || v.impact === "critical");
  assert.deepEqual(bad, [], JSON.stringify(bad));
  const controls = await h.page.$$eval("button, input, select, summary, [tabindex]", (els) => els
    .filter((e) => !e.closest("[hidden]") && !e.disabled && (e.offsetParent !== null || e.classList.contains("visually-hidden")) && e.tabIndex >= 0)
    // A radio group is one Tab stop (its options are chosen with the arrow keys).
    .map((e, i) => { e.dataset.kbd = e.type === "radio" ? `radio:${e.name}` : String(i); return e.dataset.kbd; }))
    .then((ks) => [...new Set(ks)]);
  await h.page.focus("body");
  const reached = new Set();
  for (let i = 0; i < controls.length + 40 && reached.size < controls.length; i++) {
    await h.page.keyboard.press("Tab");
    const k = await h.page.evaluate(() => document.activeElement?.dataset?.kbd ?? null);
    if (k !== null) reached.add(k);
  }
  const missed = await h.page.$$eval("[data-kbd]", (els, r) => els.filter((e) => !r.includes(e.dataset.kbd)).map((e) => e.id || e.outerHTML.slice(0, 60)), [...reached]);
  assert.deepEqual(missed, [], `not reachable by Tab: ${missed.join(", ")}`);
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
