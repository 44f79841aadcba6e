// Before/after on a shared machine: two builds of the package in one Node process, their calls
// alternated (A, B, A, B, …) so that both see the same load. Usage:
//   node benches/ab.mjs <pkgA> <pkgB> <plan_inputs.json> [names]
// (plan_inputs.json from `make bench-plan`; names: a comma list of the cases to run, from
// caseA20, longhaul20, longhaul100, longhaul200, longhaul805, carReal, sweep30, fit10k, fit100k;
// default all). Prints one JSON line per call with the medians of RUNS pairs after a warm-up of
// at least WARM_MS per build, and the load average.
import { readFileSync } from "node:fs";
import { loadavg } from "node:os";
import { pathToFileURL } from "node:url";

const [dirA, dirB, inputsPath, names] = process.argv.slice(2);
const load = async (dir) => {
  const url = pathToFileURL(dir + "/");
  const m = await import(new URL("ecodrive.js", url));
  m.initSync({ module: readFileSync(new URL("ecodrive_bg.wasm", url)) });
  return m;
};
const A = await load(dirA);
const B = await load(dirB);
const inputs = JSON.parse(readFileSync(inputsPath, "utf8"));
const RUNS = Number(process.env.RUNS ?? 9);
const WARM_MS = Number(process.env.WARM_MS ?? 1500);
const only = names ? names.split(",") : null;
const want = (n) => !only || only.includes(n);
const median = (v) => v.slice().sort((a, b) => a - b)[v.length >> 1];
const warm = (f) => { const t0 = performance.now(); do f(); while (performance.now() - t0 < WARM_MS); };

function ab(name, fa, fb) {
  const before = loadavg()[0];
  warm(fa);
  warm(fb);
  const ta = [], tb = [];
  for (let i = 0; i < RUNS; i++) {
    let t0 = performance.now(); fa(); ta.push(performance.now() - t0);
    t0 = performance.now(); fb(); tb.push(performance.now() - t0);
  }
  const a = median(ta), b = median(tb);
  console.log(JSON.stringify({ name, aMs: +a.toFixed(3), bMs: +b.toFixed(3), speedup: +(a / b).toFixed(2), runs: RUNS, load: [before, loadavg()[0]] }));
}

const seen = new Set();
for (const c of inputs.plans) {
  if (seen.has(c.name) || !want(c.name)) continue;
  seen.add(c.name);
  const opts = { finalTime: c.finalTime, limits: c.limits, spacing: c.spacing };
  ab(`${c.name}.minimumTime`, () => A.minimumTime(c.route, c.model, c.limits, c.spacing), () => B.minimumTime(c.route, c.model, c.limits, c.spacing));
  ab(`${c.name}.planSpeed`, () => A.planSpeed(c.route, c.model, opts), () => B.planSpeed(c.route, c.model, opts));
}
if (want("sweep30")) {
  const s = inputs.sweep;
  ab("sweep30", () => A.sweepFinalTime(s.route, s.model, s.options), () => B.sweepFinalTime(s.route, s.model, s.options));
}
// The fits of benches/node.mjs: the truck log (WLTC 3b) of 10 000 and 100 000 samples, default options.
const truck = A.cases().find((c) => c.id === "truckA");
for (const [name, duration] of [["fit10k", 1000], ["fit100k", 9999.95]]) {
  if (!want(name)) continue;
  const logA = A.generateLog(truck.plant, { cycle: "wltc_class3b", duration, seed: 1 });
  const logB = B.generateLog(truck.plant, { cycle: "wltc_class3b", duration, seed: 1 });
  ab(name, () => A.fitModel(logA, {}), () => B.fitModel(logB, {}));
}
