// The second built-in example in Debian Chromium: the real BEV log (expressway 027) read with
// the real-log options, fitted with the EV preset, validated on the UDDS dyno log and planned on
// the carReal route; then back to the truck example. No page error, no foreign request.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { start } from "./harness.mjs";

// The committed `real` study (paper/results/real.json, `make paper`), which the README's table
// is written from, is the reference for the page's figures: the page fits the same preset on
// the same logs (www/examples/ holds copies of data/logs/) but reads the example log its own
// way, so its fit differs a little (measured: speed fit 88.3 % against the study's 88.07 %,
// A 182.9 N against 184.7 N with the grade check) and each figure is held within `tol` of
// the study's.
const committed = JSON.parse(readFileSync(new URL("../../paper/results/real.json", import.meta.url), "utf8"));
const cell = committed.crossValidation.cells.find((c) => c.train === "express027" && c.test === "udds");
const expressGrade = committed.gradeCheck.find((g) => g.log === "express027");
const near = (shown, value, tol, what) =>
  assert.ok(Math.abs(shown - value) <= tol, `${what}: page ${shown}, study ${value}`);

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const num = (s) => Number(String(s).replace(/[^0-9.eE+-]/g, ""));
const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 60_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 120_000 });
const text = (id) => h.page.textContent(`#${id}`);

test("the real BEV example shows plausible physics, validation and a plan on carReal", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await h.page.click("#use-real");
  await h.page.waitForFunction(() => document.getElementById("log-summary").textContent.startsWith("real BEV log"), null, { timeout: 60_000 });
  await h.page.waitForSelector("#val-results:not([hidden]) #ev-val-error", { timeout: 120_000 });
  // The truck's plan is on the page before: wait for the carReal one (T_min of a 2 km route).
  await h.page.waitForFunction(() => Number(document.getElementById("tmin").textContent) < 300 && document.getElementById("kpi-energy"), null, { timeout: 120_000 });
  await idle();
  const mass = num(await text("ev-mass"));
  assert.ok(mass > 1700 && mass < 2300, `m_eq ${mass} kg`);
  const aux = num(await text("ev-aux"));
  assert.ok(aux > 300 && aux < 600, `P_aux ${aux} W`);
  const a = num(await text("ev-road-a")), b = num(await text("ev-road-b")), c = num(await text("ev-road-c"));
  assert.ok(a > 100 && a < 400, `A ${a} N`);
  assert.ok(b >= 0 && b < 50, `B ${b}`);
  assert.ok(c > 0.2 && c < 0.7, `C ${c}`);
  for (const id of ["ev-drive", "ev-regen"]) {
    const eta = num(await text(id));
    assert.ok(eta >= 0.7 && eta <= 1, `${id} ${eta}`);
  }
  // The study's express027 → UDDS cell.
  near(num(await text("ev-val-fit")), cell.fitPercent, 2, "validation fit %");
  near(num(await text("ev-val-error")), cell.energyErrorPercent, 2, "energy error %");
  // The validation log is the same file read the same way: its measured energy as printed.
  near(num(await text("ev-val-measured")), cell.measuredKwh, 0.0005 + 1e-9, "measured kWh");
  assert.ok(num(await h.page.getAttribute("#chart-validation", "data-points")) > 2000, "validation chart has data");
  // Planned on the carReal route (2 km, 50/80/50 km/h): limits and a plan in the car's range.
  assert.equal(await h.page.inputValue('input[data-i="1"][data-k="kmh"]'), "80");
  assert.equal(await h.page.inputValue("#input-max"), "150000");
  // The split inverse's kink is smoothed for the optimiser (plan::discretise): the plan converges.
  assert.match(await text("plan-status"), /optimal/);
  const energy = num(await text("kpi-energy"));
  assert.ok(energy > 0.05 && energy < 0.5, `planned energy ${energy} kWh`);
  const tmin = num(await text("tmin"));
  assert.ok(tmin > 2000 / (80 / 3.6) && tmin < 300, `T_min ${tmin} s`);
  await h.shot("10-real-bev");
  assert.equal(await h.page.$("#ev-grade-share"), null, "no grade share while θ_α is fixed");
});

test("the elevation check fits the grade term and reports the share the motion supports", async () => {
  await h.page.check("#fit-grade");
  await h.page.waitForSelector("#ev-grade-share", { timeout: 120_000 });
  await idle();
  // express027 in the study's gradeCheck.
  near(num(await text("ev-grade-share")), expressGrade.gradeShare, 0.05, "grade share");
  near(num(await text("ev-road-a")), expressGrade.roadLoadA, 10, "A [N]");
  await h.page.uncheck("#fit-grade");
  await h.page.waitForFunction(() => !document.getElementById("ev-grade-share"), null, { timeout: 120_000 });
  await idle();
});

test("the real example survives a reload, and the truck example comes back unchanged", async () => {
  await h.page.reload();
  await ready();
  assert.equal(await h.page.isHidden("#ev-results"), false, "EV results after a reload");
  assert.ok(num(await text("ev-mass")) > 1700);
  await h.page.click("#use-example");
  await h.page.waitForFunction(() => document.getElementById("log-summary").textContent.startsWith("example truck log"), null, { timeout: 60_000 });
  await h.page.waitForFunction(() => Number(document.getElementById("tmin").textContent) > 900, null, { timeout: 120_000 });
  await idle();
  assert.equal(await h.page.isHidden("#ev-results"), true);
  const terms = await h.page.$$eval("#theta-table tbody tr", (rs) => rs.map((r) => r.dataset.term));
  assert.deepEqual(terms.filter((t) => t !== "lag").sort(), ["1", "alpha", "u", "v2"]);
  const energy = num(await text("kpi-energy"));
  assert.ok(energy > 20 && energy < 40, `truck energy ${energy} kWh`);
  assert.equal(await h.page.inputValue("#input-max"), "4000");
});

test("no page error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
