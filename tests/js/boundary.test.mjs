// The JS boundary (src/wasm/convert.rs): what it accepts, what it rejects and names, and the
// types of what it returns.
import { test } from "node:test";
import assert from "node:assert/strict";
import eco, { throwsCode } from "./helpers.mjs";

const truck = eco.cases().find((c) => c.id === "truckA");
const route = eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n500,70,0.01\n1000,60,-0.01\n2000,60,0\n", {});
const model = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 120, seed: 3 }), {}).model;
const limits = { accelMax: 0.8, inputMin: -4000, inputMax: 4000 };
const opts = { finalTime: 1.1 * eco.minimumTime(route, model, limits, 50).time, limits, spacing: 50 };
const plain = (r) => ({ ...r, x: Array.from(r.x), speedLimit: Array.from(r.speedLimit), slope: Array.from(r.slope) });

test("plain arrays, Float64Array, Float32Array and integer typed arrays read the same numbers", () => {
  const base = eco.planSpeed(route, model, opts);
  const asPlain = eco.planSpeed(plain(route), model, opts);
  assert.equal(asPlain.energy, base.energy);
  // x and the limits are integers here, so every typed array holds them exactly.
  for (const T of [Int32Array, Uint16Array, Float32Array]) {
    const r = { ...plain(route), x: T.from(route.x) };
    assert.equal(eco.planSpeed(r, model, opts).energy, base.energy, T.name);
  }
  const m = { ...model, theta: Array.from(model.theta) };
  assert.equal(eco.planSpeed(route, m, opts).energy, base.energy);
});

test("NaN and infinities are errors naming the field and the index, also in optional fields", () => {
  const r = plain(route);
  r.slope[2] = NaN;
  throwsCode(assert, () => eco.planSpeed(r, model, opts), "INVALID_OPTION", /`route\.slope\[2\]`.*NaN.*null/);
  const f = { ...route, x: Float64Array.from(route.x, (x, i) => (i === 3 ? Infinity : x)) };
  throwsCode(assert, () => eco.planSpeed(f, model, opts), "INVALID_OPTION", /`route\.x\[3\]`.*inf/);
  // An optional number read NaN as null (= absent) through JSON; now it is an error.
  throwsCode(assert, () => eco.planSpeed(route, model, { ...opts, finalTime: NaN }), "INVALID_OPTION", /`options\.finalTime`.*NaN/);
  throwsCode(assert, () => eco.planSpeed(route, model, { ...opts, limits: { ...limits, inputMax: -Infinity } }), "INVALID_OPTION", /`options\.limits\.inputMax`/);
});

test("wrong element types, holes and BigInt arrays are named", () => {
  const r = plain(route);
  r.x[1] = "500";
  throwsCode(assert, () => eco.planSpeed(r, model, opts), "INVALID_OPTION", /`route\.x\[1\]`: invalid type: string "500", expected f64/);
  const h = plain(route);
  delete h.speedLimit[1];
  throwsCode(assert, () => eco.planSpeed(h, model, opts), "INVALID_OPTION", /`route\.speedLimit\[1\]`: invalid type: null/);
  const b = { ...route, x: BigInt64Array.from([0n, 500n, 1000n, 2000n]) };
  throwsCode(assert, () => eco.planSpeed(b, model, opts), "INVALID_OPTION", /`route\.x`.*BigInt64Array/);
  throwsCode(assert, () => eco.planSpeed({ ...route, x: new DataView(new ArrayBuffer(32)) }, model, opts), "INVALID_OPTION", /route\.x/);
  throwsCode(assert, () => eco.planSpeed({ ...route, x: 5 }, model, opts), "INVALID_OPTION", /`route\.x`: invalid type: integer `5`, expected a sequence/);
  throwsCode(assert, () => eco.planSpeed(route, { ...model, terms: ["u", 1] }, opts), "INVALID_OPTION", /`model\.terms\[1\]`/);
  // A struct is an object: an array in field order (which the serde_json path accepted) is not.
  throwsCode(assert, () => eco.planSpeed(route, model, { ...opts, limits: [0.8, -4000, 4000] }), "INVALID_OPTION", /`options\.limits`: invalid type: sequence, expected struct Limits/);
  throwsCode(assert, () => eco.planSpeed(route, model, { ...opts, spacing: "50" }), "INVALID_OPTION", /`options\.spacing`: invalid type: string "50", expected f64/);
  throwsCode(assert, () => eco.generateLog(truck.plant, { duration: 10, seed: -1 }), "INVALID_OPTION", /`options\.seed`: invalid value: integer `-1`, expected u64/);
});

test("unknown fields are rejected at every level, with the path", () => {
  throwsCode(assert, () => eco.planSpeed(route, { ...model, efficiency: { drive: 1.1, regen: 0.9, drve: 1 } }, opts), "INVALID_OPTION", /`model\.efficiency`: unknown field `drve`/);
  throwsCode(assert, () => eco.planSpeed(route, model, { ...opts, limits: { ...limits, acelMax: 1 } }), "INVALID_OPTION", /`options\.limits`: unknown field `acelMax`/);
  throwsCode(assert, () => eco.planSpeed({ ...route, timeWindows: [{ x: 100, latest: 50, erliest: 1 }] }, model, opts), "INVALID_OPTION", /`route\.timeWindows\[0\]`: unknown field `erliest`/);
  throwsCode(assert, () => eco.fitModel(eco.generateLog(truck.plant, { duration: 20 }), { bounds: [{ term: "u", min: 0, max: 1, mx: 2 }] }), "INVALID_OPTION", /`spec\.bounds\[0\]`: unknown field `mx`/);
  // An imported route's drawing fields are accepted and ignored, whatever they hold.
  assert.equal(eco.planSpeed({ ...route, warnings: [{ any: "thing" }], track: { a: [1, NaN] } }, model, opts).status, "optimal");
});

test("every Vec<f64> of a result is a Float64Array, whatever its length; tuples are plain arrays", () => {
  assert.ok(model.theta instanceof Float64Array && model.theta.length < 8, "a short θ");
  const stopping = { ...route, stops: [1000] };
  const plan = eco.planSpeed(stopping, model, { ...opts, finalTime: 1.1 * eco.minimumTime(stopping, model, limits, 50).time });
  assert.equal(plan.status, "optimal");
  for (const k of ["x", "t", "v", "vdot", "u", "power", "nodeSpeed"]) assert.ok(plan[k] instanceof Float64Array, k);
  const imported = eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n1000,60,0\n", { stops: [400] });
  assert.ok(imported.x instanceof Float64Array && imported.x.length === 2);
  // stops are numbers or {x, dwell, …} objects: a plain array
  assert.ok(Array.isArray(imported.stops) && imported.stops.length === 1 && imported.stops[0] === 400);
  assert.ok(Array.isArray(truck.inputLimits) && truck.inputLimits.length === 2, "a tuple");
  assert.ok(truck.slowdowns instanceof Float64Array);
  const fit = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 60, seed: 1 }), {});
  assert.ok(Array.isArray(fit.correlation) && fit.correlation.every((row) => row instanceof Float64Array));
  assert.ok(Array.isArray(fit.terms) && Array.isArray(fit.ci95) && Array.isArray(fit.ci95[0]));
  // A result written with the package's replacer reads back as it was.
  const back = JSON.parse(JSON.stringify(model, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v)));
  assert.ok(Array.isArray(back.theta));
  assert.equal(eco.planSpeed(route, back, opts).energy, eco.planSpeed(route, model, opts).energy);
});
