// Signals, stops with dwell and the bus185 case through the built package (issue 21).
import { test } from "node:test";
import assert from "node:assert/strict";
import eco, { throwsCode } from "./helpers.mjs";

const bus = eco.cases().find((c) => c.id === "bus185");

/** Green at t by the definition (independent of the library). */
const green = (g, t) => {
  const phase = (((t - g.greenStart) % g.cycle) + g.cycle) % g.cycle;
  return phase <= g.greenDuration + 1e-6 || phase >= g.cycle - 1e-6;
};

test("the bus185 case: 34 signals, 28 stops with dwell, the source's bus and the recorded run", () => {
  assert.ok(bus, "bus185 in cases()");
  assert.equal(bus.route.signals.length, 34);
  assert.equal(bus.route.stops.length, 28);
  assert.ok(bus.route.stops.every((s) => s.dwell > 0));
  assert.equal(bus.model.efficiency.regen, 0);
  assert.ok(Math.abs(1 / bus.model.theta[bus.model.terms.indexOf("u")] - 19000) < 1e-6);
  assert.equal(bus.recorded.t.length, 3761);
  assert.ok(Math.abs(bus.recorded.x[3760] - 15896.43) < 1e-6);
});

test("a route with a signal and a stop from JSON: crossed on green, the dwell held, in the final time", () => {
  const doc = {
    segments: [{ from: 0, to: 2000, limitKmh: 50 }],
    stops: [{ x: 700, dwell: 20 }],
    signals: [{ x: 1200, cycle: 60, greenStart: 30, greenDuration: 20 }],
  };
  const route = eco.parseRoute(JSON.stringify(doc), { format: "json" });
  const limits = { accelMax: 1 };
  const plan = eco.planSpeed(route, bus.model, { finalTime: 300, limits });
  assert.equal(plan.status, "optimal", plan.reason);
  assert.ok(plan.t instanceof Float64Array || Array.isArray(plan.t));
  const j = Array.from(plan.x).findIndex((x) => Math.abs(x - 700) < 1e-6);
  assert.ok(Math.abs(plan.dwell[j] - 20) < 1e-9, `dwell ${plan.dwell[j]}`);
  assert.ok(Math.abs(plan.t[plan.t.length - 1] - 300) < 1e-3, "the final time includes the dwell");
  // the crossing from the node times, against the timing re-derived here
  const k = Array.from(plan.x).findIndex((x) => Math.abs(x - 1200) < 1e-6);
  assert.ok(green(doc.signals[0], plan.t[k]), `crossed at ${plan.t[k]}`);
  assert.equal(plan.signals.length, 1);
  assert.ok(plan.signals[0].onGreen && Math.abs(plan.signals[0].time - plan.t[k]) < 1e-6);
  const tmin = eco.minimumTime(route, bus.model, limits, 10);
  assert.ok(tmin.time > 20 && tmin.time < 300 && tmin.plan.status === "optimal", tmin.plan.reason);
});

test("bad signals and stops are errors naming them; an unreachable green is a status", () => {
  const base = { segments: [{ from: 0, to: 1000, limitKmh: 50 }] };
  const read = (extra) => eco.parseRoute(JSON.stringify({ ...base, ...extra }), { format: "json" });
  throwsCode(assert, () => read({ signals: [{ x: 500, cycle: 0, greenStart: 0, greenDuration: 1 }] }), "INVALID_ROUTE", /signal 0.*cycle/);
  throwsCode(assert, () => read({ signals: [{ x: 500, cycle: 60, greenStart: 0, greenDuration: 90 }] }), "INVALID_ROUTE", /signal 0.*greenDuration/);
  throwsCode(assert, () => read({ stops: [{ x: 1500, dwell: 5 }] }), "INVALID_ROUTE", /stop 0/);
  throwsCode(assert, () => read({ stops: [{ x: 500, dwel: 5 }] }), "FORMAT", /stop: unknown field `dwel`/);
  const never = read({ signals: [{ x: 500, cycle: 1e6, greenStart: 5, greenDuration: 1 }] });
  const plan = eco.planSpeed(never, bus.model, { finalTime: 200, limits: { accelMax: 1 } });
  assert.equal(plan.status, "infeasible");
  assert.match(plan.reason, /signal/);
});

test("a payload on a plan: the bus with 5 t more, the mass the model implies and the assumption stated", () => {
  const route = eco.parseRoute(JSON.stringify({ segments: [{ from: 0, to: 2000, limitKmh: 50 }] }), { format: "json" });
  const limits = { accelMax: 1 };
  const empty = eco.planSpeed(route, bus.model, { finalTime: 250, limits });
  const loaded = eco.planSpeed(route, bus.model, { finalTime: 250, limits, payload: 5000 });
  assert.equal(loaded.status, "optimal", loaded.reason);
  assert.ok(Math.abs(loaded.payload.vehicleMass - 19000) < 1e-6);
  assert.ok(Math.abs(loaded.payload.massFactor - 24000 / 19000) < 1e-12);
  assert.match(loaded.payload.assumption, /1\/θ_u/);
  assert.ok(loaded.energy > 1.2 * empty.energy);
  throwsCode(assert, () => eco.planSpeed(route, bus.model, { finalTime: 250, limits, payload: -20000 }), "INVALID_OPTION", /payload/);
});
