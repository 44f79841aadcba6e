// The wasm half of the benchmark pair: the same calls as examples/bench_pair.rs, through the
// built package in Node. Usage: node benches/node.mjs <native.json>; prints JSON with the
// wasm/native ratios and the gzipped size of pkg/ecodrive_bg.wasm (targets: ratio ≤ 2, < 450 KB).
// ECODRIVE_PKG=dir times another build of the package (before/after comparisons).
import { readFileSync } from "node:fs";
import { loadavg } from "node:os";
import { pathToFileURL } from "node:url";
import { gzipSync } from "node:zlib";

const pkg = process.env.ECODRIVE_PKG ? pathToFileURL(process.env.ECODRIVE_PKG + "/") : new URL("../pkg/", import.meta.url);
const eco = await import(new URL("ecodrive.js", pkg));
const bytes = readFileSync(new URL("ecodrive_bg.wasm", pkg));
eco.initSync({ module: bytes });
const native = JSON.parse(readFileSync(process.argv[2], "utf8"));
const loadAverageBefore = loadavg()[0];
// As many timed calls as examples/bench_pair.rs (RUNS), after a warm-up of at least WARM_MS
// (and one call): V8 runs wasm first in its baseline compiler and tiers hot functions up in the
// background, which takes several calls on a loaded machine (see benches/plan.mjs).
const RUNS = 9;
const WARM_MS = Number(process.env.WARM_MS ?? 1500);
const median = (v) => v.sort((a, b) => a - b)[v.length >> 1];
const warm = (f) => { const t0 = performance.now(); let last; do last = f(); while (performance.now() - t0 < WARM_MS); return last; };

const truck = eco.cases().find((c) => c.id === "truckA");
const log = eco.generateLog(truck.plant, { cycle: "wltc_class3b", duration: 1000, seed: 1 });
const fitMs = [];
let model;
// One untimed call first: V8 compiles wasm lazily and tiers hot functions up in the background.
model = warm(() => eco.fitModel(log, {})).model;
for (let i = 0; i < RUNS; i++) { const t0 = performance.now(); model = eco.fitModel(log, {}).model; fitMs.push(performance.now() - t0); }
// Issue 20's target: the default fit (lag candidate) of 100 000 samples ≤ 300 ms, median of 5.
const long = eco.generateLog(truck.plant, { cycle: "wltc_class3b", duration: 9999.95, seed: 1 });
const fit100kMs = [];
warm(() => eco.fitModel(long, {}));
for (let i = 0; i < 5; i++) { const t0 = performance.now(); eco.fitModel(long, {}); fit100kMs.push(performance.now() - t0); }
const limits = { accelMax: truck.accelMax, inputMin: -4000, inputMax: 4000 };
const tmin = eco.minimumTime(truck.route, model, limits, 100).time;
const planMs = [];
warm(() => eco.planSpeed(truck.route, model, { finalTime: 1.05 * tmin, limits, spacing: 100 }));
for (let i = 0; i < RUNS; i++) {
  const t0 = performance.now();
  eco.planSpeed(truck.route, model, { finalTime: 1.05 * tmin, limits, spacing: 100 });
  planMs.push(performance.now() - t0);
}
const wasm = { fitMs: median(fitMs), fit100kMs: median(fit100kMs), planMs: median(planMs), samples: log.t.length, samples100k: long.t.length };
console.log(JSON.stringify({
  native, wasm,
  ratio: { fit: wasm.fitMs / native.fitMs, fit100k: wasm.fit100kMs / native.fit100kMs, plan: wasm.planMs / native.planMs },
  wasmBytes: bytes.length, wasmGzipBytes: gzipSync(bytes, { level: 9 }).length,
  warmMs: WARM_MS, loadAverageBefore, loadAverageAfter: loadavg()[0],
}, null, 2));
