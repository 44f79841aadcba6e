// Every error code from a bad input, through the package; and no leak over repeated calls.
import { test } from "node:test";
import assert from "node:assert/strict";
import eco, { throwsCode, wasm } from "./helpers.mjs";

const torque = { inputKind: { kind: "torque", radius: 0.1 } };
const csv = (rows) => "t,v,u\n" + rows.map((r) => r.join(",")).join("\n") + "\n";
const good = Array.from({ length: 50 }, (_, i) => [i * 0.1, 5 + Math.sin(i / 5), 1000 + 100 * Math.cos(i / 3)]);

test("log errors name the row and column", () => {
  throwsCode(assert, () => eco.parseLog("", torque), "EMPTY");
  throwsCode(assert, () => eco.parseLog("t,speed\n0,1\n", torque), "MISSING_COLUMN", /u/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 1, 2], [0.1, "abc", 2]]), torque), "NON_NUMERIC", /row 2.*`v`.*abc/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 1, 2], [0.1, "nan", 2]]), torque), "NON_FINITE", /row 2/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 1, 2], [0.2, 1, 2], [0.1, 1, 2]]), torque), "NON_INCREASING_TIME", /row 3/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 1, 2], [0.1, 1, 2], [0.1, 1, 2]]), torque), "DUPLICATE_TIME", /row 3/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 1, 2], [0.1, -3, 2]]), torque), "OUT_OF_RANGE", /row 2/);
  throwsCode(assert, () => eco.parseLog(csv([[0, 150, 2], [0.1, 1, 2]]), torque), "OUT_OF_RANGE", /km\/h/);
  throwsCode(assert, () => eco.parseLog("t,v,u\n0,1,2\n0.1,1\n", torque), "FORMAT");
  throwsCode(assert, () => eco.parseLog(csv(good), { speedUnit: "furlongs" }), "INVALID_OPTION", /options/);
  throwsCode(assert, () => eco.parseLog(csv(good), { colums: {} }), "INVALID_OPTION", /colums/);
});

test("a text that is not a string, or an impossible plant, is a typed error and the module lives on", () => {
  // A Buffer (readFileSync without "utf8") or a number used to trap inside wasm (memory out of bounds).
  for (const text of [Buffer.from(csv(good)), 5, undefined, { t: [0] }]) {
    throwsCode(assert, () => eco.parseLog(text, torque), "INVALID_OPTION", /`text`.*string/);
    throwsCode(assert, () => eco.parseRoute(text, {}), "INVALID_OPTION", /`text`.*string/);
  }
  // Plant parameters whose model is not finite used to panic (RuntimeError: unreachable).
  const truck = eco.cases().find((c) => c.id === "truckA").plant;
  throwsCode(assert, () => eco.generateLog({ ...truck, mass: 0 }, { duration: 10 }), "INVALID_OPTION", /plant\.mass/);
  throwsCode(assert, () => eco.generateLog({ ...truck, radius: -0.1 }, { duration: 10 }), "INVALID_OPTION", /plant\.radius/);
  throwsCode(assert, () => eco.generateLog({ ...truck, airDensity: 1e308 }, { duration: 10 }), "INVALID_OPTION", /`plant`/);
  // A log whose columns disagree in length used to panic in fitEv (index out of bounds).
  const power = eco.parseLog(csv(good), { inputKind: { kind: "power" } });
  throwsCode(assert, () => eco.fitEv({ ...power, v: power.v.slice(0, 2) }, {}), "INVALID_OPTION", /`v`/);
  // A model whose θ is shorter than its terms used to panic in simulate (the plan's resampling).
  const tlog = eco.generateLog(truck, { cycle: "us06", duration: 60, seed: 1 });
  const model = eco.fitModel(tlog, {}).model;
  const route = eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n1000,60,0\n", {});
  const lim = { accelMax: 0.8, inputMin: -4000, inputMax: 4000 };
  const plan = eco.planSpeed(route, model, { limits: lim, spacing: 50 });
  const controller = eco.designController(model, { speedMin: 5, speedMax: 20 });
  throwsCode(assert, () => eco.simulate({ plant: truck, model: { ...model, theta: [] }, plan, route, controller }), "INVALID_MODEL");
  assert.equal(eco.parseLog(csv(good), torque).t.length, good.length);
});

test("fit, model and route errors", () => {
  const log = eco.parseLog(csv(good.slice(0, 3)), torque);
  throwsCode(assert, () => eco.fitModel(log, {}), "TOO_FEW_ROWS");
  const flat = eco.parseLog(csv(good.map(([t]) => [t, 5, 1000])), torque);
  throwsCode(assert, () => eco.fitModel(flat, { terms: ["u", "1"] }), "NOT_IDENTIFIABLE");
  const route = eco.cases()[1].route;
  const badModel = { terms: ["1"], theta: [1], input: { kind: "force" }, efficiency: { drive: 1.1, regen: 0.9 }, inputLag: null };
  throwsCode(assert, () => eco.minimumTime(route, badModel, { accelMax: 1 }), "INVALID_MODEL");
  const model = eco.cases()[1].plant && eco.fitModel(eco.generateLog(eco.cases()[1].plant, { duration: 120, seed: 2, slope: { kind: "flat" } }), {}).model;
  throwsCode(assert, () => eco.planSpeed({ ...route, x: [0, 10, 5] , speedLimit: [1, 1, 1], slope: [0, 0, 0] }, model, { finalTime: 100, limits: { accelMax: 1 } }), "INVALID_ROUTE");
  throwsCode(assert, () => eco.planSpeed(route, model, { finalTime: 100, limits: { accelMax: 0 } }), "INVALID_OPTION", /accelMax/);
  throwsCode(assert, () => eco.parseRoute(JSON.stringify({ segments: [{ from: 0, to: 10, limitKmh: -5 }] }), { format: "json" }), "INVALID_ROUTE");
  throwsCode(assert, () => eco.planSpeed({ ...route, stops: [1e9] }, model, { finalTime: 100, limits: { accelMax: 1 } }), "INVALID_ROUTE", /stop 0/);
  throwsCode(assert, () => eco.parseRoute(JSON.stringify({ segments: [{ from: 0, to: 100, limitKmh: 50 }], stops: [60, 40] }), { format: "json" }), "INVALID_ROUTE", /stop 1/);
  throwsCode(assert, () => eco.simulate({ plant: eco.cases()[0].plant }), "INVALID_OPTION", /args/);
  // Unknown fields are rejected at every level of data objects too, not only in options.
  throwsCode(assert, () => eco.minimumTime(route, { ...model, thetta: [1] }, { accelMax: 1 }), "INVALID_OPTION", /model.*thetta/);
  throwsCode(assert, () => eco.minimumTime({ ...route, speedLimits: [] }, model, { accelMax: 1 }), "INVALID_OPTION", /route.*speedLimits/);
  // JSON has no NaN: a NaN in a Float64Array is a type error naming the argument, not a NaN fit.
  const nanLog = eco.parseLog(csv(good), torque);
  nanLog.v = Float64Array.from(nanLog.v, (x, i) => (i === 7 ? NaN : x));
  throwsCode(assert, () => eco.fitModel(nanLog, {}), "INVALID_OPTION", /log.*null/);
});

test("1000 repeated calls do not grow wasm memory beyond 4 MiB", () => {
  const log = eco.parseLog(csv(good), torque);
  const mem = () => wasm.memory.buffer.byteLength;
  const run = () => {
    eco.parseLog(csv(good), torque);
    eco.cases();
    try { eco.parseLog("t,v,u\n0,x,1\n", torque); } catch { /* an error must not leak either */ }
    return log;
  };
  for (let i = 0; i < 50; i++) run();
  const before = mem();
  for (let i = 0; i < 1000; i++) run();
  const after = mem();
  assert.ok(after - before <= 4 * 1024 * 1024, `memory grew by ${after - before} bytes`);
});
