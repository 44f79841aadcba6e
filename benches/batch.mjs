// Batch throughput (issue 23): `ecodrive batch` of pkg/bin on N varied trips (1–20 km, limits
// 50–90 km/h, slopes up to ±3 %, slowdowns 0–10 %, 10 m grid) with the case A truck model fitted
// from the shipped log, once per worker count. Prints JSON: plans/s per worker count, the
// speed-up, plans per core per day. Usage (make bench runs it with BATCH_PLANS, default 2000):
//   node benches/batch.mjs [--plans N] [--workers 1,2] [--seed S]
import { spawnSync } from "node:child_process";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { cpus, loadavg } from "node:os";
import { parseArgs } from "node:util";
import { fileURLToPath } from "node:url";

const { values } = parseArgs({ options: { plans: { type: "string", default: "2000" }, workers: { type: "string", default: "1,2" }, seed: { type: "string", default: "1" } } });
const plans = Number(values.plans);
const workerCounts = values.workers.split(",").map(Number);
if (!(Number.isInteger(plans) && plans > 0) || !workerCounts.every((w) => Number.isInteger(w) && w > 0)) {
  console.error("usage: node benches/batch.mjs [--plans N] [--workers 1,2] [--seed S]");
  process.exit(2);
}
const root = fileURLToPath(new URL("..", import.meta.url));
const out = `${root}target/bench/batch/`;
mkdirSync(out, { recursive: true });
const eco = await import(`${root}pkg/ecodrive.node.js`);

// mulberry32: the same trips for a seed on every machine.
let s = Number(values.seed) >>> 0;
const rand = () => { s = (s + 0x6d2b79f5) >>> 0; let t = s; t = Math.imul(t ^ (t >>> 15), t | 1); t ^= t + Math.imul(t ^ (t >>> 7), t | 61); return ((t ^ (t >>> 14)) >>> 0) / 4294967296; };
const pick = (a) => a[Math.floor(rand() * a.length)];

const log = eco.parseLog(readFileSync(`${root}www/examples/truck_log.csv`, "utf8"), { inputKind: { kind: "torque", radius: 0.1 } });
const model = eco.fitModel(log, { inputLag: true }).model;
writeFileSync(`${out}model.json`, JSON.stringify(model, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v)));
const limits = { accelMax: 0.8, inputMin: -4000, inputMax: 4000 };

const lines = [];
let km = 0;
for (let i = 0; i < plans; i++) {
  const length = Math.round((1000 + rand() * 19000) / 10) * 10;
  km += length / 1000;
  const segments = [];
  for (let from = 0; from < length;) {
    const to = Math.min(length, from + Math.round((500 + rand() * 4500) / 10) * 10);
    segments.push({ from, to: length - to < 200 ? length : to, limitKmh: pick([50, 60, 70, 80, 90]) });
    from = segments[segments.length - 1].to;
  }
  const [a1, a2, w1, w2, ph] = [0.02 * rand(), 0.01 * rand(), 1000 + 3000 * rand(), 500 + 1500 * rand(), 6.28 * rand()];
  const slope = [];
  for (let x = 0; x <= length; x += 100) slope.push([x, a1 * Math.sin(2 * Math.PI * x / w1) + a2 * Math.sin(2 * Math.PI * x / w2 + ph)]);
  if (slope[slope.length - 1][0] !== length) slope.push([length, slope[slope.length - 1][1]]);
  lines.push(JSON.stringify({ id: i + 1, route: { segments, slope }, limits, slowdown: `${(10 * rand()).toFixed(2)}%`, spacing: 10 }));
}
const jobs = `${out}jobs-${plans}-seed${values.seed}.ndjson`;
writeFileSync(jobs, lines.join("\n") + "\n");

const runs = [];
const energies = [];
for (const workers of workerCounts) {
  const results = `${out}results-${plans}-w${workers}.ndjson`;
  const load = loadavg()[0];
  const t0 = performance.now();
  const r = spawnSync(process.execPath, [`${root}pkg/bin/ecodrive.mjs`, "batch", jobs, "--workers", String(workers), "--model", `${out}model.json`, "--out", results], { stdio: ["ignore", "inherit", "inherit"] });
  const seconds = (performance.now() - t0) / 1000;
  const rows = readFileSync(results, "utf8").trim().split("\n").map((l) => JSON.parse(l));
  const statuses = {};
  for (const row of rows) statuses[row.status ?? `error ${row.error.code}`] = (statuses[row.status ?? `error ${row.error.code}`] ?? 0) + 1;
  energies.push(rows.map((row) => row.energy));
  runs.push({
    workers, exitStatus: r.status, seconds, plansPerSecond: plans / seconds, msPerPlan: 1000 * seconds / plans,
    msPerPlanPerWorker: 1000 * seconds * workers / plans, statuses, loadAverageBefore: load, loadAverageAfter: loadavg()[0],
  });
}
const one = runs.find((r) => r.workers === 1);
console.log(JSON.stringify({
  benchmark: "ecodrive batch", date: new Date().toISOString(), plans, seed: Number(values.seed),
  routes: { kmMin: 1, kmMax: 20, kmMean: km / plans, gridM: 10, slowdownPercent: [0, 10] },
  machine: { cpus: cpus().length, cpuModel: cpus()[0]?.model ?? null, node: process.version },
  runs,
  speedup: Object.fromEntries(runs.filter((r) => r.workers !== 1 && one).map((r) => [`${r.workers}/1`, r.plansPerSecond / one.plansPerSecond])),
  plansPerCorePerDay: one ? Math.round(one.plansPerSecond * 86400) : null,
  sameResultsForEveryWorkerCount: energies.every((e) => e.length === energies[0].length && e.every((x, i) => x === energies[0][i])),
}, null, 2));
