// The planner benchmark, wasm half: the calls of examples/bench_plan.rs on the inputs it wrote,
// through the built package in Node. Usage: node benches/plan.mjs <inputs.json> <native.json>;
// prints JSON with both sides and the wasm/native ratios. Each figure is the median of RUNS
// calls after a warm-up of at least WARM_MS (and 2 calls): V8 runs wasm first in its baseline
// compiler (Liftoff) and tiers hot functions up in the background, which on a loaded 2-core
// machine takes several calls; one warm-up call measured partly baseline code (case A at 20 m:
// 17-25 ms instead of 7-12 ms). The first call of each is reported as `firstMs`.
import { readFileSync } from "node:fs";
import { loadavg } from "node:os";
import { pathToFileURL } from "node:url";

// ECODRIVE_PKG=dir times another build of the package (before/after comparisons).
const pkg = process.env.ECODRIVE_PKG ? pathToFileURL(process.env.ECODRIVE_PKG + "/") : new URL("../pkg/", import.meta.url);
const eco = await import(new URL("ecodrive.js", pkg));
eco.initSync({ module: readFileSync(new URL("ecodrive_bg.wasm", pkg)) });
const inputs = JSON.parse(readFileSync(process.argv[2], "utf8"));
const native = JSON.parse(readFileSync(process.argv[3], "utf8"));
const RUNS = 9;
const WARM_MS = Number(process.env.WARM_MS ?? 1500);
const loadAverageBefore = loadavg()[0];
const median = (v) => v.slice().sort((a, b) => a - b)[v.length >> 1];
const timed = (f) => {
  let t0 = performance.now();
  let last = f();
  const first = performance.now() - t0;
  for (let n = 1; n < 2 || performance.now() - t0 < WARM_MS; n++) last = f();
  const ms = [];
  for (let i = 0; i < RUNS; i++) {
    t0 = performance.now();
    last = f();
    ms.push(performance.now() - t0);
  }
  return [median(ms), last, first];
};

const plans = inputs.plans.map((c) => {
  const [minMs, , minFirst] = timed(() => eco.minimumTime(c.route, c.model, c.limits, c.spacing));
  const opts = { finalTime: c.finalTime, limits: c.limits, spacing: c.spacing };
  const [ms, p, first] = timed(() => eco.planSpeed(c.route, c.model, opts));
  return {
    name: c.name, segments: p.v.length, minTimeMs: minMs, minTimeFirstMs: minFirst, planMs: ms, planFirstMs: first,
    msPerSegment: ms / p.v.length, status: p.status, iterations: p.iterations, energy: p.energy,
  };
});
const s = inputs.sweep;
const [sweepMs, sweep, sweepFirst] = timed(() => eco.sweepFinalTime(s.route, s.model, s.options));
const wasm = {
  plans: plans.filter((p) => p.name !== "carReal"),
  sweep30: { ms: sweepMs, firstMs: sweepFirst, rows: sweep.rows.length, statuses: sweep.rows.map((r) => r.status) },
  carReal: plans.filter((p) => p.name === "carReal"),
};
const ratio = native.plans.map((n, i) => ({ name: n.name, plan: wasm.plans[i].planMs / n.planMs }));
const energyAgreement = Math.max(
  ...[...native.plans, ...native.carReal].map((n, i) => {
    const w = [...wasm.plans, ...wasm.carReal][i];
    return Math.abs(w.energy - n.energy) / Math.abs(n.energy);
  }),
);
console.log(JSON.stringify({ native, wasm, ratio, energyAgreement, warmMs: WARM_MS, loadAverageBefore, loadAverageAfter: loadavg()[0] }, null, 2));
