// Issue 22, item 5, across targets: the computations of tests/determinism.rs (a generated log,
// the default fit, the EV preset on the real log, minimum time, a plan, a warm re-plan, a
// sweep, the closed loop) through the npm package, compared number by number with the native
// results that test writes to target/determinism/native.json (`make test` runs the native
// tests first; skipped when the file is absent). serde_json writes each f64 as its shortest
// round-trip decimal and JSON.parse reads it exactly, so Object.is compares bits.
import { test } from "node:test";
import assert from "node:assert/strict";
import { existsSync, readFileSync } from "node:fs";
import eco from "./helpers.mjs";

const file = new URL("../../target/determinism/native.json", import.meta.url);

/** [max relative difference, count of numbers, count of differing numbers, first difference]. */
function compare(a, b, path = "") {
  if (a === null || a === undefined) a = null;
  if (b === null || b === undefined) b = null;
  if (typeof a === "number" && b === null && !Number.isFinite(a)) b = a; // NaN → null in JSON
  if (typeof a === "number" || typeof b === "number") {
    if (Object.is(a, b)) return [0, 1, 0, null];
    const d = Math.abs(a - b) / Math.max(Math.abs(a), Math.abs(b), 1e-300);
    return [Number.isFinite(d) ? d : Infinity, 1, 1, `${path}: wasm ${a}, native ${b}`];
  }
  if (ArrayBuffer.isView(a)) a = Array.from(a);
  if (ArrayBuffer.isView(b)) b = Array.from(b);
  if (Array.isArray(a) && Array.isArray(b)) {
    if (a.length !== b.length) return [Infinity, 0, 1, `${path}: length ${a.length} vs ${b.length}`];
    return a.reduce((m, x, i) => merge(m, compare(x, b[i], `${path}[${i}]`)), [0, 0, 0, null]);
  }
  if (a && b && typeof a === "object" && typeof b === "object") {
    const keys = new Set([...Object.keys(a), ...Object.keys(b)].filter((k) => !k.endsWith("TimeMs")));
    return [...keys].reduce((m, k) => merge(m, compare(a[k], b[k], `${path}.${k}`)), [0, 0, 0, null]);
  }
  return Object.is(a, b) ? [0, 0, 0, null] : [Infinity, 0, 1, `${path}: ${a} vs ${b}`];
}
const merge = (m, d) => [Math.max(m[0], d[0]), m[1] + d[1], m[2] + d[2], m[3] ?? d[3]];

test("wasm gives the native results bit for bit (tests/determinism.rs's computations)", { skip: !existsSync(file) && "run cargo test --release --test determinism first" }, () => {
  const native = JSON.parse(readFileSync(file, "utf8"));
  const truck = eco.cases().find((c) => c.id === "truckA");
  const carReal = eco.cases().find((c) => c.id === "carReal");
  const log = eco.generateLog(truck.plant, { cycle: "wltc_class3b", duration: 600, seed: 5 });
  const fit = eco.fitModel(log, {});
  const road = eco.parseLog(readFileSync(new URL("../../data/logs/bev_motives_road_027_expressway_2hz.csv", import.meta.url), "utf8"), eco.realLogOptions("road"));
  const ev = eco.fitEv(road, carReal.evPreset);
  const route = truck.route;
  const limits = { accelMax: 0.8, inputMin: -4000, inputMax: 4000 };
  const mt = eco.minimumTime(route, fit.model, limits, 10);
  const plan = eco.planSpeed(route, fit.model, { finalTime: 1.05 * mt.time, limits });
  const warm = eco.planSpeed(route, fit.model, { finalTime: 1.08 * mt.time, limits, warmStart: plan.nodeSpeed });
  const sweep = eco.sweepFinalTime(route, fit.model, { limits });
  const controller = eco.designController(fit.model, { inputMin: -4000, inputMax: 4000 });
  const trace = eco.simulate({ plant: truck.plant, model: fit.model, controller, plan, route, noiseSpeed: 0.05, seed: 3 });
  const wasm = { log, fit, fitEv: ev, minimumTime: mt, plan, warmPlan: warm, sweep, simulate: trace };
  const rows = Object.entries(wasm).map(([name, w]) => {
    const [rel, numbers, differ, first] = compare(w, native[name], name);
    return { name, numbers, differ, maxRel: rel, first };
  });
  console.log(JSON.stringify({ determinism: rows.map(({ name, numbers, differ, maxRel }) => ({ name, numbers, bitIdentical: differ === 0, maxRel })) }));
  for (const r of rows) {
    assert.ok(r.numbers > 10, `${r.name}: nothing compared`);
    assert.equal(r.differ, 0, `${r.name}: ${r.differ} of ${r.numbers} numbers differ (max relative ${r.maxRel}); first ${r.first}`);
  }
});
