// The planner benchmark, wasm half: the calls of examples/bench_plan.rs on the inputs it wrote,
// through the built package in Node. Usage: node benches/plan.mjs <inputs.json> <native.json>;
// prints JSON with both sides and the wasm/native ratios. Each figure is the median of RUNS
// calls after one untimed warm-up call (V8 tiers hot wasm functions up in the background).
import { readFileSync } from "node:fs";

const eco = await import(new URL("../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../pkg/ecodrive_bg.wasm", import.meta.url)) });
const inputs = JSON.parse(readFileSync(process.argv[2], "utf8"));
const native = JSON.parse(readFileSync(process.argv[3], "utf8"));
const RUNS = 9;
const median = (v) => v.slice().sort((a, b) => a - b)[v.length >> 1];
const timed = (f) => {
  let last = f();
  const ms = [];
  for (let i = 0; i < RUNS; i++) {
    const t0 = performance.now();
    last = f();
    ms.push(performance.now() - t0);
  }
  return [median(ms), last];
};

const plans = inputs.plans.map((c) => {
  const [minMs] = timed(() => eco.minimumTime(c.route, c.model, c.limits, c.spacing));
  const opts = { finalTime: c.finalTime, limits: c.limits, spacing: c.spacing };
  const [ms, p] = timed(() => eco.planSpeed(c.route, c.model, opts));
  return {
    name: c.name, segments: p.v.length, minTimeMs: minMs, planMs: ms,
    msPerSegment: ms / p.v.length, status: p.status, iterations: p.iterations, energy: p.energy,
  };
});
const s = inputs.sweep;
const [sweepMs, sweep] = timed(() => eco.sweepFinalTime(s.route, s.model, s.options));
const wasm = {
  plans: plans.filter((p) => p.name !== "carReal"),
  sweep30: { ms: sweepMs, rows: sweep.rows.length, statuses: sweep.rows.map((r) => r.status) },
  carReal: plans.filter((p) => p.name === "carReal"),
};
const ratio = native.plans.map((n, i) => ({ name: n.name, plan: wasm.plans[i].planMs / n.planMs }));
const energyAgreement = Math.max(
  ...[...native.plans, ...native.carReal].map((n, i) => {
    const w = [...wasm.plans, ...wasm.carReal][i];
    return Math.abs(w.energy - n.energy) / Math.abs(n.energy);
  }),
);
console.log(JSON.stringify({ native, wasm, ratio, energyAgreement }, null, 2));
