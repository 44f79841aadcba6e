// Memory of the wasm instance under repeated calls (issue 22, item 2): each heavy function
// (fitModel, planSpeed, sweepFinalTime, simulate, fitEv) called CALLS times on small inputs.
// WebAssembly.Memory only grows, so a leak shows as growth after the first WARMUP calls (by
// then the allocator holds its working set). Target: growth within 2 MB. Prints JSON (bytes,
// ms per call). Usage: node benches/memory.mjs [--calls 10000] (`make bench`: 10 000, 526 s on
// the 2-core machine under a load of 4–6, most of it the 10⁴ default fits); tests/js/memory.test.mjs
// runs measure() on 1 000 calls of the `tiny` inputs.
import { readFileSync } from "node:fs";
import { pathToFileURL } from "node:url";

export const WARMUP = 100;
export const LIMIT_BYTES = 2 * 1024 * 1024;

/** The inputs of every call, built once. Default: the default fit options on a 60 s truck
 * log at 2 Hz (121 samples), the EV preset on 20 s of the shipped real BEV log, plans and a
 * sweep on a 1 km route at 50 m, the closed loop of that plan. `tiny` (the test): the fits
 * with `{ inputLag: false, selection: "aic" }` and `maxIterations: 5`, the closed loop on
 * 400 m. */
export function inputs(eco, tiny = false) {
  const truck = eco.cases().find((c) => c.id === "truckA");
  const carReal = eco.cases().find((c) => c.id === "carReal");
  const log = eco.generateLog(truck.plant, { cycle: "us06", duration: 60, seed: 1 });
  const model = eco.fitModel(log, {}).model;
  const fitLog = eco.generateLog(truck.plant, { cycle: "us06", duration: 60, sampleRate: 2, seed: 2 });
  const rows = readFileSync(new URL("../www/examples/bev_motives_road_027_expressway_2hz.csv", import.meta.url), "utf8").split("\n");
  const carLog = eco.parseLog([rows[0], ...rows.slice(400, 440)].join("\n"), eco.realLogOptions("road"));
  const route = eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n", {});
  const simRoute = tiny ? eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n400,50,0\n", {}) : route;
  const limits = { accelMax: truck.accelMax, inputMin: -4000, inputMax: 4000 };
  const spacing = 50;
  const tmin = eco.minimumTime(route, model, limits, spacing).time;
  const simPlan = eco.planSpeed(simRoute, model, { finalTime: 1.05 * eco.minimumTime(simRoute, model, limits, spacing).time, limits, spacing });
  const controller = eco.designController(model, { inputMin: -4000, inputMax: 4000 });
  const fitSpec = tiny ? { inputLag: false, selection: "aic" } : {};
  const evSpec = tiny ? { ...carReal.evPreset, maxIterations: 5 } : carReal.evPreset;
  return { truck, model, fitLog, fitSpec, carLog, evSpec, route, simRoute, limits, spacing, tmin, simPlan, controller };
}

/** [name, call] for each heavy function. */
export function calls(eco, x) {
  return [
    ["fitModel", () => eco.fitModel(x.fitLog, x.fitSpec)],
    ["planSpeed", () => eco.planSpeed(x.route, x.model, { finalTime: 1.05 * x.tmin, limits: x.limits, spacing: x.spacing })],
    ["sweepFinalTime", () => eco.sweepFinalTime(x.route, x.model, { limits: x.limits, spacing: x.spacing, slowdowns: [0, 0.05] })],
    ["simulate", () => eco.simulate({ plant: x.truck.plant, model: x.model, controller: x.controller, plan: x.simPlan, route: x.simRoute })],
    ["fitEv", () => eco.fitEv(x.carLog, x.evSpec)],
  ];
}

/** Calls each function `n` times; the memory after WARMUP calls and at the end. */
export function measure(eco, wasm, n, { only, tiny = false } = {}) {
  const x = inputs(eco, tiny);
  const mem = () => wasm.memory.buffer.byteLength;
  const rows = [];
  for (const [name, f] of calls(eco, x)) {
    if (only && !only.includes(name)) continue;
    for (let i = 0; i < WARMUP; i++) f();
    const afterWarmup = mem();
    const t0 = performance.now();
    for (let i = WARMUP; i < n; i++) f();
    const ms = performance.now() - t0;
    const end = mem();
    rows.push({
      name, calls: n, bytesAfterWarmup: afterWarmup, bytesAtEnd: end, growthBytes: end - afterWarmup,
      withinLimit: end - afterWarmup <= LIMIT_BYTES, msPerCall: +(ms / Math.max(1, n - WARMUP)).toFixed(3),
    });
  }
  return rows;
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const eco = await import(new URL("../pkg/ecodrive.js", import.meta.url));
  const wasm = eco.initSync({ module: readFileSync(new URL("../pkg/ecodrive_bg.wasm", import.meta.url)) });
  const i = process.argv.indexOf("--calls");
  const n = i > 0 ? Number(process.argv[i + 1]) : 10_000;
  const t0 = performance.now();
  const start = wasm.memory.buffer.byteLength;
  const rows = measure(eco, wasm, n);
  console.log(JSON.stringify({
    memory: {
      calls: n, warmup: WARMUP, limitBytes: LIMIT_BYTES, allWithinLimit: rows.every((r) => r.withinLimit),
      wasmBytesAtStart: start, wasmBytesAtEnd: wasm.memory.buffer.byteLength, jsHeapBytes: process.memoryUsage().heapUsed,
      seconds: +((performance.now() - t0) / 1e3).toFixed(1), functions: rows,
    },
  }, null, 2));
}
