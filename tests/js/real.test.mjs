// The EV preset, validation and cross-validation through the package, on the shipped real BEV
// logs (the copies the page uses, www/examples/), read with the real-log options.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import eco, { throwsCode } from "./helpers.mjs";

const example = (f) => readFileSync(new URL(`../../www/examples/${f}`, import.meta.url), "utf8");
const carReal = eco.cases().find((c) => c.id === "carReal");
const road = eco.parseLog(example("bev_motives_road_027_expressway_2hz.csv"), eco.realLogOptions("road"));
const udds = eco.parseLog(example("bev_motives_dyno_udds_2hz.csv"), eco.realLogOptions("dyno"));
// Trained on one log, once: fitEv takes a few seconds in wasm.
const fit = eco.fitEv(road, carReal.evPreset);

// The committed `real` study (paper/results/real.json, `make paper`), which the README's
// table is written from and tests/real.rs holds the native library to: the package on the
// same logs (www/examples/ holds byte-identical copies of data/logs/) must give its figures.
const committed = JSON.parse(readFileSync(new URL("../../paper/results/real.json", import.meta.url), "utf8"));
const cell = committed.crossValidation.cells.find((c) => c.train === "express027" && c.test === "udds");
const expressGrade = committed.gradeCheck.find((g) => g.log === "express027");
// Battery energy of a MOTIVES CSV from its columns: the trapezoid of P = −Σ V·I [kWh].
const loggedKwh = (text) => {
  const [head, ...rows] = text.trim().split("\n").map((l) => l.split(","));
  const col = (n) => head.indexOf(n);
  const pairs = [["batt_voltage_V", "batt_current_A"], ["batt_voltage2_V", "batt_current2_A"]]
    .map(([v, i]) => [col(v), col(i)]).filter(([v, i]) => v >= 0 && i >= 0);
  const t = col("t_s");
  const p = (r) => -pairs.reduce((s, [v, i]) => s + Number(r[v]) * Number(r[i]), 0);
  let e = 0;
  for (let k = 1; k < rows.length; k++) e += 0.5 * (p(rows[k]) + p(rows[k - 1])) * (rows[k][t] - rows[k - 1][t]);
  return e / 3.6e6;
};

test("realLogOptions and the carReal case carry the real-log reader and preset options", () => {
  assert.deepEqual(eco.realLogOptions("road"), carReal.logOptions.road);
  assert.deepEqual(eco.realLogOptions("dyno"), carReal.logOptions.dyno);
  assert.equal(eco.realLogOptions("dyno").columns.voltage2, "batt_voltage2_V");
  // The truck log is read as shaft power T·ω (issue 20).
  assert.equal(eco.realLogOptions("truck").inputKind.kind, "power");
  assert.equal(eco.realLogOptions("truck").powerFromTorqueSpeed, true);
  assert.equal(eco.realLogOptions("truck").columns.engineSpeed, "eng_speed_rpm");
  assert.equal(carReal.evPreset.massMin, 1520);
  assert.equal(road.input.kind, "power");
  assert.ok(road.alpha instanceof Float64Array, "road slope from elevation");
  assert.ok(udds.power instanceof Float64Array && udds.t.length > 2000);
  throwsCode(assert, () => eco.realLogOptions("bus"), "INVALID_OPTION", /kind.*road/);
});

test("fitEv on the expressway log gives plausible physics", () => {
  const p = fit.physics;
  assert.ok(p.equivalentMass > 1700 && p.equivalentMass < 2300, `m_eq ${p.equivalentMass} kg`);
  assert.ok(p.auxPower > 300 && p.auxPower < 600, `P_aux ${p.auxPower} W`);
  assert.ok(p.roadLoadA > 100 && p.roadLoadA < 400, `A ${p.roadLoadA} N`);
  assert.ok(p.roadLoadC > 0.2 && p.roadLoadC < 0.7, `C ${p.roadLoadC} N/(m/s)²`);
  assert.ok(p.driveEfficiency >= 0.7 && p.driveEfficiency <= 1, `η_d ${p.driveEfficiency}`);
  assert.ok(p.regenEfficiency >= 0.7 && p.regenEfficiency <= 1, `η_r ${p.regenEfficiency}`);
  assert.ok(fit.report.fitPercent > 70, `fit ${fit.report.fitPercent}`);
  assert.ok(fit.model.terms.includes("u+/v") && fit.model.terms.includes("alpha"));
  assert.ok(fit.model.losses && fit.model.losses.regenFadeSpeed > 0);
  assert.ok(fit.powerFit && fit.powerFit.rmse < fit.powerFit.rmseStart);
  assert.ok(fit.derivativeWindow > 0);
  assert.ok(fit.report.simulated instanceof Float64Array);
});

test("fitEv's grade check (fitGrade) reports the share of the elevation's grade the motion supports", () => {
  assert.equal(fit.physics.gradeShare, null, "θ_α fixed by default");
  // express027 in the committed study's gradeCheck.
  const checked = eco.fitEv(road, { ...carReal.evPreset, fitGrade: true });
  const s = checked.physics.gradeShare;
  assert.ok(Math.abs(s - expressGrade.gradeShare) < 1e-6, `grade share ${s} against ${expressGrade.gradeShare}`);
  assert.ok(Math.abs(checked.physics.roadLoadA - expressGrade.roadLoadA) < 1e-6 * expressGrade.roadLoadA, `A ${checked.physics.roadLoadA}`);
  const alpha = checked.model.theta[checked.model.terms.indexOf("alpha")];
  assert.ok(Math.abs(alpha - -9.81 * s) < 1e-9, `θ_α ${alpha}`);
  assert.equal(eco.fitEv(udds, { ...carReal.evPreset, fitGrade: true }).physics.gradeShare, null, "flat dyno log");
  throwsCode(assert, () => eco.fitEv(road, { fitGrade: "yes" }), "INVALID_OPTION", /fitGrade|boolean/);
});

test("validateModel on the UDDS dyno log matches the paper study's cell", () => {
  const v = eco.validateModel(fit.model, udds, { derivativeWindow: fit.derivativeWindow });
  assert.ok(Math.abs(v.energy.errorPercent - cell.energyErrorPercent) < 1e-6, `energy error ${v.energy.errorPercent} % against ${cell.energyErrorPercent}`);
  assert.ok(Math.abs(v.fitPercent - cell.fitPercent) < 1e-6, `fit ${v.fitPercent} % against ${cell.fitPercent}`);
  const logged = loggedKwh(example("bev_motives_dyno_udds_2hz.csv"));
  assert.ok(Math.abs(v.energy.measuredKwh - logged) < 1e-9 * logged, `measured ${v.energy.measuredKwh} kWh, the log's columns ${logged}`);
  assert.ok(v.simulated instanceof Float64Array && v.simulated.length === udds.t.length);
  assert.ok(v.energy.power instanceof Float64Array);
  const a = v.residualAutocorrelation, c = v.inputCrossCorrelation;
  assert.equal(a.lags.length, 20);
  assert.equal(c.lags.length, 41);
  assert.ok(a.band > 0 && a.band < 0.1 && typeof a.passes === "boolean");
  assert.equal(a.outside, Array.from(a.values).filter((r) => Math.abs(r) > a.band).length);
  // Defaults: maxLag 20; a smaller one is honoured.
  assert.equal(eco.validateModel(fit.model, udds, { maxLag: 5, derivativeWindow: fit.derivativeWindow }).residualAutocorrelation.lags.length, 5);
});

test("crossValidate over two named logs gives the full table", () => {
  const short = (log, n) => ({ ...log, t: log.t.slice(0, n), v: log.v.slice(0, n), u: log.u.slice(0, n),
    alpha: log.alpha ? log.alpha.slice(0, n) : null, power: log.power.slice(0, n) });
  const cv = eco.crossValidate([{ name: "express", log: short(road, 1200) }, { name: "udds", log: short(udds, 1200) }], carReal.evPreset, {});
  assert.deepEqual(cv.names, ["express", "udds"]);
  assert.equal(cv.cells.length, 4);
  assert.equal(cv.fits.length, 2);
  for (const cell of cv.cells) {
    assert.equal(cell.error ?? null, null, cell.error);
    assert.ok(Number.isFinite(cell.fitPercent) && Number.isFinite(cell.energyErrorPercent));
  }
  assert.ok(cv.fits.every((f) => f.physics.equivalentMass > 1000));
});

test("every new error code from bad input", () => {
  // A log without power: the EV preset needs battery power as input.
  const torqueLog = eco.parseLog("t,v,u\n" + Array.from({ length: 50 }, (_, i) => `${i * 0.1},${5 + Math.sin(i / 5)},${1000 + i}`).join("\n"),
    { inputKind: { kind: "torque", radius: 0.1 } });
  throwsCode(assert, () => eco.fitEv(torqueLog, {}), "INVALID_OPTION", /input/);
  throwsCode(assert, () => eco.fitEv(road, { massMinn: 1000 }), "INVALID_OPTION", /massMinn/);
  throwsCode(assert, () => eco.fitEv(road, { massMin: -1 }), "INVALID_OPTION", /massMin/);
  throwsCode(assert, () => eco.fitEv(undefined, {}), "INVALID_OPTION", /log/);
  throwsCode(assert, () => eco.fitEv({ ...road, t: road.t.slice(0, 3), v: road.v.slice(0, 3), u: road.u.slice(0, 3), alpha: null, power: null }, {}), "TOO_FEW_ROWS");
  throwsCode(assert, () => eco.validateModel(fit.model, udds, { maxlag: 3 }), "INVALID_OPTION", /maxlag/);
  throwsCode(assert, () => eco.validateModel(fit.model, udds, { maxLag: 0 }), "INVALID_OPTION", /maxLag/);
  throwsCode(assert, () => eco.validateModel(fit.model, torqueLog, {}), "INVALID_OPTION", /input/);
  throwsCode(assert, () => eco.validateModel({ ...fit.model, theta: [1] }, udds, {}), "INVALID_MODEL");
  throwsCode(assert, () => eco.crossValidate([{ name: "a", log: udds }], {}, {}), "TOO_FEW_ROWS");
  throwsCode(assert, () => eco.crossValidate([{ name: "a", log: udds }, { name: "a", log: udds }], {}, {}), "INVALID_OPTION", /logs\[1\]\.name/);
  throwsCode(assert, () => eco.crossValidate([{ name: "a", log: udds }, { name: "b", log: udds }], { dragMaxx: 1 }, {}), "INVALID_OPTION", /dragMaxx/);
  throwsCode(assert, () => eco.crossValidate([{ name: "a", log: udds }, { name: "b", log: udds }], {}, { lag: 1 }), "INVALID_OPTION", /lag/);
  throwsCode(assert, () => eco.crossValidate([{ name: "a", lg: udds }], {}, {}), "INVALID_OPTION", /logs/);
});

test("inspectLog reads the user's BEV log as it comes: battery power found, options suggested", () => {
  // data/logs/ (not a page example): the urban log 001, with no option given.
  const text = readFileSync(new URL("../../data/logs/bev_motives_road_001_urban_2hz.csv", import.meta.url), "utf8");
  const i = eco.inspectLog(text);
  assert.equal(i.kind, "electric");
  assert.equal(i.columns.power, "batt_power_W");
  assert.equal(i.columns.elevation, "elevation_m");
  assert.equal(i.suggested.slopeFromElevation, true);
  assert.equal(i.suggested.inputKind.kind, "power");
  assert.equal(i.headers.length, i.preview[0].length);
  const log = eco.parseLog(text, i.suggested);
  assert.equal(log.t.length, i.rows);
  const ev = eco.fitEv(log, carReal.evPreset);
  assert.ok(ev.report.fitPercent > 70, `fit ${ev.report.fitPercent}`);
  // An explicit column that is absent is an error listing the headers.
  throwsCode(assert, () => eco.inspectLog(text, { columns: { power: "P_batt" } }), "MISSING_COLUMN", /batt_power_W/);
});
