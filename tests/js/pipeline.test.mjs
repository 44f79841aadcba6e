// The truck pipeline end to end through the built package, as a user would call it.
import { test } from "node:test";
import assert from "node:assert/strict";
import eco from "./helpers.mjs";

const truck = eco.cases().find((c) => c.id === "truckA");
const limits = { accelMax: truck.accelMax, inputMin: truck.inputLimits[0], inputMax: truck.inputLimits[1] };
// A 3 km route with the case A slope and two limit changes (the full 20 km case is in the native tests).
const slope = Array.from({ length: 151 }, (_, i) => [i * 20, 0.02 * Math.sin((2 * Math.PI * i * 20) / 3000)]);
const route = eco.parseRoute(JSON.stringify({
  segments: [{ from: 0, to: 1000, limitKmh: 50 }, { from: 1000, to: 2200, limitKmh: 80 }, { from: 2200, to: 3000, limitKmh: 60 }],
  slope,
}), { format: "json" });

test("generateLog → fitModel → planSpeed → designController → simulate", () => {
  const log = eco.generateLog(truck.plant, { cycle: "us06", duration: 200, seed: 3 });
  assert.ok(log.t instanceof Float64Array && log.t.length === 2001);
  const fit = eco.fitModel(log, { inputLag: true });
  assert.equal(fit.status, "converged");
  assert.deepEqual([...fit.terms].sort(), ["1", "alpha", "u", "v2"]);
  assert.ok(fit.fitPercent > 95, `fit ${fit.fitPercent}`);
  const truth = { u: 1 / 4000, "1": -0.006 * 9.81, v2: -(1.29 * 0.5 * 10) / 80000, alpha: -9.81 };
  fit.terms.forEach((t, i) => assert.ok(Math.abs(fit.theta[i] / truth[t] - 1) < 0.01, `${t}: ${fit.theta[i]}`));

  const tmin = eco.minimumTime(route, fit.model, limits, 20);
  assert.ok(tmin.time > 3000 / (80 / 3.6) && tmin.time < 400, `T_min ${tmin.time}`);
  const plan = eco.planSpeed(route, fit.model, { finalTime: tmin.time * 1.05, limits, spacing: 20 });
  assert.ok(["optimal", "iterationLimit"].includes(plan.status), plan.status);
  assert.ok(Math.abs(plan.t[plan.t.length - 1] - tmin.time * 1.05) < 1e-6 * tmin.time);
  for (let k = 0; k < plan.v.length; k++) {
    const lim = plan.x[k] < 1000 ? 50 / 3.6 : plan.x[k] < 2200 ? 80 / 3.6 : 60 / 3.6;
    assert.ok(plan.v[k] <= lim * (1 + 1e-6), `segment ${k}: ${plan.v[k]} > ${lim}`);
  }
  assert.ok(plan.energy > 0 && Number.isFinite(plan.energy));
  assert.ok(tmin.plan.energy > plan.energy, "more time must save energy");

  const controller = eco.designController(fit.model, { inputMin: limits.inputMin, inputMax: limits.inputMax });
  assert.equal(controller.status, "ok");
  const trace = eco.simulate({ plant: truck.plant, model: fit.model, controller, plan, route, seed: 1 });
  assert.equal(trace.status, "completed");
  // The plan at 1.05 T_min uses the full torque on this short route, so the feedback saturates
  // at times (about 8 % of steps): tracking is looser than on the paper's 20 km case.
  assert.ok(trace.metrics.rmsError < 0.5, `rms ${trace.metrics.rmsError}`);
  assert.ok(Math.abs(trace.metrics.energy / plan.energy - 1) < 0.05, `${trace.metrics.energy} vs ${plan.energy}`);
  assert.ok(trace.metrics.maxLimitExcess < 0.6, `excess ${trace.metrics.maxLimitExcess} m/s`); // plan at the limit, input saturating
});

test("a final time below T_min is a status with T_min, not an exception", () => {
  const model = truck.plant && eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 120, seed: 5 }), { inputLag: true }).model;
  const tmin = eco.minimumTime(route, model, limits, 20).time;
  const plan = eco.planSpeed(route, model, { finalTime: 0.9 * tmin, limits, spacing: 20 });
  assert.equal(plan.status, "infeasible");
  assert.ok(Math.abs(plan.minTime - tmin) < 1e-6 * tmin);
  assert.equal(plan.v.length, 0);
  // Absent values are null, as the .d.ts types say (Plan.reference: ... | null).
  assert.strictEqual(plan.reference, null);
});

test("sweepFinalTime reports progress and falling energy", () => {
  const model = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 120, seed: 6 }), { inputLag: true }).model;
  const seen = [];
  const sweep = eco.sweepFinalTime(route, model, { limits, spacing: 20, slowdowns: [0, 0.05, 0.1] }, (d, n) => seen.push([d, n]));
  const [done, total] = seen.at(-1);
  assert.ok(done === total && total >= 3, `progress ${seen}`);
  assert.ok(seen.every(([d], i) => i === 0 || d >= seen[i - 1][0]), "progress only grows");
  assert.equal(sweep.rows.length, 3);
  assert.ok(sweep.rows[1].energy < sweep.rows[0].energy && sweep.rows[2].energy < sweep.rows[1].energy);
  assert.equal(sweep.rows[0].relativeEnergy, 1);
});

test("a stop on the route: the plan comes to rest there, through parseRoute and a plain object", () => {
  const model = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 120, seed: 7 }), { inputLag: true }).model;
  const stopping = eco.parseRoute(JSON.stringify({
    segments: [{ from: 0, to: 1000, limitKmh: 50 }, { from: 1000, to: 2200, limitKmh: 80 }, { from: 2200, to: 3000, limitKmh: 60 }],
    slope,
  }), { format: "json", stops: [1500] });
  assert.deepEqual([...stopping.stops], [1500]);
  const free = eco.minimumTime(route, model, limits, 20).time;
  const tmin = eco.minimumTime(stopping, model, limits, 20).time;
  assert.ok(tmin > free + 10, `T_min ${tmin} with the stop, ${free} without`);
  const plan = eco.planSpeed(stopping, model, { finalTime: 1.05 * tmin, limits, spacing: 20 });
  assert.equal(plan.status, "optimal");
  const k = Array.from(plan.x).indexOf(1500);
  assert.ok(k > 0, "the stop is a node");
  const reach = Math.sqrt(limits.accelMax * (plan.x[k] - plan.x[k - 1])) * (1 + 1e-6);
  assert.ok(plan.v[k - 1] <= reach && plan.v[k] <= reach, `${plan.v[k - 1]} ${plan.v[k]} > ${reach}`);
  assert.ok(plan.constraintViolation <= 1e-6);
  // the same stop given on a plain route object plans the same
  const again = eco.planSpeed({ ...route, stops: [1500] }, model, { finalTime: 1.05 * tmin, limits, spacing: 20 });
  assert.ok(Math.abs(again.energy / plan.energy - 1) < 1e-9);
});

test("the fitted model as the simulated vehicle: { kind: 'model' } follows its plan within 5 %", () => {
  // A truck that is not case A's (heavier, more drag, a 0.5 s lag): the user's vehicle is known
  // only through its log; the closed loop runs on the model fitted to that log.
  const other = { ...truck.plant, mass: 28000, dragCoefficient: 0.62, motorLag: 0.5 };
  const fit = eco.fitModel(eco.generateLog(other, { cycle: "us06", duration: 300, seed: 11 }), { inputLag: true });
  const tmin = eco.minimumTime(route, fit.model, limits, 20).time;
  const plan = eco.planSpeed(route, fit.model, { finalTime: tmin * 1.1, limits, spacing: 20 });
  assert.equal(plan.status, "optimal");
  const controller = eco.designController(fit.model, { inputMin: limits.inputMin, inputMax: limits.inputMax });
  const plant = { kind: "model", model: fit.model };
  const mine = eco.simulate({ plant, model: fit.model, controller, plan, route });
  assert.equal(mine.status, "completed");
  assert.ok(Math.abs(mine.metrics.energy / plan.energy - 1) < 0.05, `${mine.metrics.energy} vs ${plan.energy}`);
  // Case A's truck is another vehicle: its realised energy is far from this plan's.
  const wrong = eco.simulate({ plant: truck.plant, model: fit.model, controller, plan, route });
  assert.ok(Math.abs(wrong.metrics.energy / plan.energy - 1) > 0.1, `${wrong.metrics.energy} vs ${plan.energy}`);
  // A disturbance acts on the model plant: 20 % more mass costs energy.
  const heavy = eco.simulate({ plant, model: fit.model, controller, plan, route, disturbance: { massFactor: 1.2 } });
  assert.ok(heavy.metrics.energy > 1.05 * mine.metrics.energy);
  assert.throws(() => eco.simulate({ plant: { kind: "model", model: fit.model, inputLimits: [1, -1] }, model: fit.model, controller, plan, route }),
    (e) => e.code === "INVALID_OPTION" && /plant\.inputLimits/.test(e.message));
});

test("the Clarabel certificate is native only: reference requests are errors that say so", () => {
  const model = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 120, seed: 5 }), { inputLag: true }).model;
  for (const o of [{ reference: true }, { method: "reference" }]) {
    assert.throws(() => eco.planSpeed(route, model, { limits, spacing: 20, ...o }),
      (e) => e.code === "INVALID_OPTION" && /not in the npm package/.test(e.message), JSON.stringify(o));
  }
  assert.throws(() => eco.sweepFinalTime(route, model, { limits, spacing: 20, slowdowns: [0.1], reference: true }),
    (e) => e.code === "INVALID_OPTION" && /not in the npm package/.test(e.message));
});
