// The wasm half of the benchmark pair: the same calls as examples/bench_pair.rs, through the
// built package in Node. Usage: node benches/node.mjs <native.json>; prints JSON with the
// wasm/native ratios and the gzipped size of pkg/ecodrive_bg.wasm (targets: ratio ≤ 2, < 450 KB).
import { readFileSync } from "node:fs";
import { gzipSync } from "node:zlib";

const eco = await import(new URL("../pkg/ecodrive.js", import.meta.url));
const bytes = readFileSync(new URL("../pkg/ecodrive_bg.wasm", import.meta.url));
eco.initSync({ module: bytes });
const native = JSON.parse(readFileSync(process.argv[2], "utf8"));
// As many timed calls as examples/bench_pair.rs (RUNS), after one warm-up call.
const RUNS = 9;
const median = (v) => v.sort((a, b) => a - b)[v.length >> 1];

const truck = eco.cases().find((c) => c.id === "truckA");
const log = eco.generateLog(truck.plant, { cycle: "wltc_class3b", duration: 1000, seed: 1 });
const fitMs = [];
let model;
// One untimed call first: V8 compiles wasm lazily and tiers hot functions up in the background.
for (let i = -1; i < RUNS; i++) { const t0 = performance.now(); model = eco.fitModel(log, {}).model; if (i >= 0) fitMs.push(performance.now() - t0); }
// Issue 20's target: the default fit (lag candidate) of 100 000 samples ≤ 300 ms, median of 5.
const long = eco.generateLog(truck.plant, { cycle: "wltc_class3b", duration: 9999.95, seed: 1 });
const fit100kMs = [];
for (let i = -1; i < 5; i++) { const t0 = performance.now(); eco.fitModel(long, {}); if (i >= 0) fit100kMs.push(performance.now() - t0); }
const limits = { accelMax: truck.accelMax, inputMin: -4000, inputMax: 4000 };
const tmin = eco.minimumTime(truck.route, model, limits, 100).time;
const planMs = [];
for (let i = -1; i < RUNS; i++) {
  const t0 = performance.now();
  eco.planSpeed(truck.route, model, { finalTime: 1.05 * tmin, limits, spacing: 100 });
  if (i >= 0) planMs.push(performance.now() - t0);
}
const wasm = { fitMs: median(fitMs), fit100kMs: median(fit100kMs), planMs: median(planMs), samples: log.t.length, samples100k: long.t.length };
console.log(JSON.stringify({
  native, wasm,
  ratio: { fit: wasm.fitMs / native.fitMs, fit100k: wasm.fit100kMs / native.fit100kMs, plan: wasm.planMs / native.planMs },
  wasmBytes: bytes.length, wasmGzipBytes: gzipSync(bytes, { level: 9 }).length,
}, null, 2));
