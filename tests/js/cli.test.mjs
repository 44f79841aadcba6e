// The `ecodrive` command of pkg/bin (issue 23): fit → plan → CSV on the shipped truck log and
// route, equal to the library's own results; a batch of 50 jobs with 3 bad ones on 2 workers;
// errors in words with a non-zero exit status; --help for each command.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import eco, { pkgDir } from "./helpers.mjs";

const root = fileURLToPath(new URL("../../", import.meta.url));
const bin = join(pkgDir, "bin/ecodrive.mjs");
const truckLog = join(root, "www/examples/truck_log.csv");
const truckRoute = join(root, "www/examples/truck_route.csv");
const limits = { accelMax: 0.8, inputMin: -4000, inputMax: 4000 };
let dir;
before(() => { dir = mkdtempSync(join(tmpdir(), "ecodrive-cli-")); });
after(() => rmSync(dir, { recursive: true, force: true }));

/** Runs the command; { status, stdout, stderr }. */
function cli(...args) {
  const r = spawnSync(process.execPath, [bin, ...args], { cwd: dir, encoding: "utf8", maxBuffer: 1 << 28 });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}
/** No stack trace, no "[object …]": an error a person can read. */
function inWords(stderr) {
  assert.doesNotMatch(stderr, /\n\s+at |\[object |undefined/, stderr);
}
const rel = (a, b) => Math.abs(a - b) / Math.max(Math.abs(b), 1e-300);

test("fit → plan → CSV round trip on the shipped truck log and route, equal to the library's results", () => {
  const fit = cli("fit", truckLog, "--radius", "0.1", "--lag");
  assert.equal(fit.status, 0, fit.stderr);
  const model = JSON.parse(fit.stdout);
  const expected = eco.fitModel(eco.parseLog(readFileSync(truckLog, "utf8"), { inputKind: { kind: "torque", radius: 0.1 } }), { inputLag: true });
  assert.deepEqual(model.terms, ["u", "1", "v2", "alpha"]);
  assert.deepEqual(model.theta, Array.from(expected.model.theta), "θ survives the JSON exactly");
  assert.equal(model.inputLag, expected.model.inputLag);
  assert.ok(Math.abs(model.inputLag - 1) < 0.02, `the truck's 1 s motor lag: ${model.inputLag}`);
  assert.match(fit.stderr, /speed fit 99\.\d+ %/);
  writeFileSync(join(dir, "truck.model.json"), fit.stdout);

  const route = eco.parseRoute(readFileSync(truckRoute, "utf8"), {});
  const tmin = eco.minimumTime(route, expected.model, limits, 50).time;
  const want = eco.planSpeed(route, expected.model, { finalTime: 1.05 * tmin, limits, spacing: 50 });
  const plan = cli("plan", "--route", truckRoute, "--model", "truck.model.json", "--slowdown", "5%",
    "--input-min", "-4000", "--input-max", "4000", "--spacing", "50");
  assert.equal(plan.status, 0, plan.stderr);
  const [header, ...rows] = plan.stdout.trim().split("\n");
  assert.equal(header, "x_m,t_s,v_mps,vdot_mps2,u,power_W");
  assert.equal(rows.length, 401, "20 km on a 50 m grid: 401 nodes");
  const cols = rows.map((r) => r.split(","));
  const col = (j, n = cols.length) => cols.slice(0, n).map((c) => Number(c[j]));
  const x = col(0), t = col(1), v = col(2, 400), vdot = col(3, 400), u = col(4, 400), power = col(5, 400);
  assert.equal(cols[400].slice(2).join(","), ",,,", "the last node has no segment values");
  // The CSV carries the library's plan to the last bit (JS numbers print round-trip exactly).
  assert.deepEqual(x, Array.from(want.x));
  assert.deepEqual(t, Array.from(want.t));
  assert.deepEqual(v, Array.from(want.v));
  assert.deepEqual([vdot, u, power], [Array.from(want.vdot), Array.from(want.u), Array.from(want.power)]);
  assert.ok(rel(t[400], 1.05 * tmin) < 1e-6, `T_f ${t[400]} against 1.05 T_min ${1.05 * tmin}`);
  // And what the CSV says is a plan within the limits.
  for (let i = 0; i < 400; i++) {
    const lim = route.speedLimit[route.x.findLastIndex((xi) => xi <= x[i])];
    assert.ok(v[i] <= lim + 1e-6, `v ${v[i]} at ${x[i]} m above the limit ${lim}`);
    assert.ok(Math.abs(vdot[i]) <= 0.8 + 1e-6 && Math.abs(u[i]) <= 4000 + 1e-3, `segment ${i}`);
  }
  assert.match(plan.stderr, /plan: optimal, T_f [\d.]+ s \(T_min [\d.]+ s, \+5\.00 %\), energy [\d.]+ kWh/);

  // The JSON format is the same plan.
  const json = cli("plan", "--route", truckRoute, "--model", "truck.model.json", "--final-time", String(want.finalTime),
    "--limits", JSON.stringify(limits), "--spacing", "50", "--format", "json", "--quiet");
  assert.equal(json.status, 0, json.stderr);
  assert.equal(json.stderr, "");
  const p = JSON.parse(json.stdout);
  assert.equal(p.status, "optimal");
  assert.ok(rel(p.energy, want.energy) < 1e-9, `${p.energy} J against ${want.energy} J`);
});

test("fit --ev --reader road gives the EV preset's model", () => {
  const log = join(root, "www/examples/bev_motives_road_027_expressway_2hz.csv");
  const r = cli("fit", log, "--ev", "--reader", "road");
  assert.equal(r.status, 0, r.stderr);
  const model = JSON.parse(r.stdout);
  const want = eco.fitEv(eco.parseLog(readFileSync(log, "utf8"), eco.realLogOptions("road")), {}).model;
  assert.deepEqual(model.terms, want.terms);
  assert.deepEqual(model.theta, Array.from(want.theta));
  assert.match(r.stderr, /fit \(EV preset\): m_eq \d+ kg/);
});

/** 50 jobs: short routes inline and the shipped case A route by file; lines 7, 23 and 41 bad. */
function jobs() {
  const lines = [];
  for (let i = 1; i <= 50; i++) {
    const km = 1 + (i % 5) * 0.5;
    const job = { id: `trip-${i}`, route: { segments: [{ from: 0, to: km * 400, limitKmh: 50 }, { from: km * 400, to: km * 1000, limitKmh: 60 + (i % 3) * 10 }] }, limits, spacing: 50 };
    if (i % 2) job.slowdown = `${i % 10}%`; else job.finalTime = 90 * km + 20 + i; // above T_min (about 60–75 s/km on these trips)
    if (i === 12 || i === 30) { job.route = truckRoute; delete job.finalTime; job.slowdown = "2.56%"; }
    if (i === 18) job.finalTime = 5; // infeasible: a result, not a failure
    lines.push(JSON.stringify(job));
  }
  lines[6] = `{"id": "trip-7", "route": `;                                                     // not JSON
  lines[22] = JSON.stringify({ id: "trip-23", route: { x: [0, 900, 800], speedLimit: [15, 15, 15], slope: [0, 0, 0] }, limits, finalTime: 100 });
  lines[40] = JSON.stringify({ id: "trip-41", route: { segments: [{ from: 0, to: 1000, limitKmh: 50 }] }, limits: { accelMax: 0.8, inputMax: 4000, imputMin: -4000 }, finalTime: 100 });
  return lines;
}

test("a batch of 50 jobs with 3 bad ones on 2 workers: 47 results and 3 error lines with codes, in input order", () => {
  const lines = jobs();
  writeFileSync(join(dir, "jobs.ndjson"), lines.join("\n") + "\n");
  const r = cli("batch", "jobs.ndjson", "--workers", "2", "--model", "truck.model.json");
  assert.equal(r.status, 1, "a failed job makes the exit status non-zero");
  const out = r.stdout.trim().split("\n").map((l) => JSON.parse(l));
  assert.equal(out.length, 50);
  assert.deepEqual(out.map((o) => o.line), Array.from({ length: 50 }, (_, i) => i + 1), "input order");
  const errors = out.filter((o) => o.error);
  assert.deepEqual(errors.map((o) => [o.line, o.error.code]), [[7, "INVALID_JOB"], [23, "INVALID_ROUTE"], [41, "INVALID_OPTION"]]);
  assert.match(errors[0].error.message, /not valid JSON/);
  assert.match(errors[1].error.message, /point 2/);
  assert.match(errors[2].error.message, /imputMin/);
  const ok = out.filter((o) => !o.error);
  assert.equal(ok.length, 47);
  const model = JSON.parse(readFileSync(join(dir, "truck.model.json"), "utf8"));
  for (const o of ok) {
    const i = o.line;
    assert.equal(o.id, `trip-${i}`);
    const job = JSON.parse(lines[i - 1]);
    if (i === 18) { assert.equal(o.status, "infeasible"); assert.ok(o.minTime > 5 && o.energy === null); continue; }
    assert.equal(o.status, "optimal", `line ${i}`);
    if (job.slowdown) assert.ok(rel(o.finalTime, (1 + parseFloat(job.slowdown) / 100) * o.minTime) < 1e-9, `line ${i}`);
    else assert.equal(o.finalTime, job.finalTime);
    assert.ok(o.energyKwh > 0 && rel(o.energyKwh, o.energy / 3.6e6) < 1e-12);
  }
  // The workers compute what the library computes in this thread.
  for (const i of [1, 12, 50]) {
    const job = JSON.parse(lines[i - 1]);
    const route = typeof job.route === "string" ? eco.parseRoute(readFileSync(job.route, "utf8"), {}) : eco.parseRoute(JSON.stringify(job.route), { format: "json" });
    const tf = job.finalTime ?? (1 + parseFloat(job.slowdown) / 100) * eco.minimumTime(route, model, limits, 50).time;
    const want = eco.planSpeed(route, model, { finalTime: tf, limits, spacing: 50 });
    assert.ok(rel(out[i - 1].energy, want.energy) < 1e-9, `line ${i}: ${out[i - 1].energy} against ${want.energy}`);
  }
  assert.match(r.stderr, /batch: 50\/50 done, 3 failed, [\d.]+ plans\/s in [\d.]+ s, 2 workers/);
  inWords(r.stderr);
});

test("batch --plans gives each plan's series; a batch without failures exits 0", () => {
  writeFileSync(join(dir, "two.ndjson"), jobs().slice(0, 2).join("\n"));
  const r = cli("batch", "two.ndjson", "--workers", "1", "--model", "truck.model.json", "--plans", "--quiet");
  assert.equal(r.status, 0, r.stderr);
  assert.equal(r.stderr, "");
  const [a, b] = r.stdout.trim().split("\n").map((l) => JSON.parse(l));
  assert.equal(a.plan.x.length, a.plan.v.length + 1);
  assert.ok(rel(a.plan.t[a.plan.t.length - 1], a.finalTime) < 1e-6, "the plan's last time is T_f");
  assert.equal(b.plan.x[b.plan.x.length - 1], b.distance);
});

test("errors in words with a non-zero exit status", () => {
  const cases = [
    [["fit", "missing.csv"], 1, /cannot read the log "missing\.csv": no such file \[FILE\]/],
    [["fit", truckLog], 1, /looks like a torque.*\(on the command line: --radius M\) \[INVALID_OPTION\]/],
    [["fit", truckLog, "--reader", "bus"], 2, /--reader is one of road, dyno, truck, not "bus"/],
    [["plan", "--route", truckRoute], 2, /plan needs --model MODEL/],
    [["plan", "--route", truckRoute, "--model", "truck.model.json", "--slowdown", "5"], 2, /not a percentage: write it with a percent sign/],
    [["plan", "--route", truckLog, "--model", "truck.model.json"], 1, /missing column .* \[MISSING_COLUMN\]/],
    [["plan", "--route", truckRoute, "--model", truckRoute], 1, /the model .* is not valid JSON/],
    [["plan", "--route", truckRoute, "--model", "truck.model.json", "--final-time", "500", "--spacing", "50"], 1, /final time 500\.0 s is below the minimum time \d+\.\d s/],
    [["plan", "--bogus"], 2, /Unknown option '--bogus'.*\n\(see ecodrive plan --help\)/s],
    [["batch", "nothing.ndjson"], 1, /cannot read the jobs file "nothing\.ndjson": no such file/],
    [["batch", "jobs.ndjson", "--workers", "0"], 2, /--workers needs a whole number > 0, not "0"/],
    [["launch"], 2, /unknown command "launch": the commands are fit, plan and batch/],
  ];
  for (const [args, status, re] of cases) {
    const r = cli(...args);
    assert.equal(r.status, status, `${args.join(" ")}: ${r.stderr}`);
    assert.match(r.stderr, re, args.join(" "));
    assert.equal(r.stdout, "", `${args.join(" ")} writes nothing on stdout`);
    inWords(r.stderr);
  }
});

test("--help for each command", () => {
  for (const [args, re] of [[["--help"], /Usage:[\s\S]*fit[\s\S]*plan[\s\S]*batch/], [["fit", "--help"], /--reader road\|dyno\|truck[\s\S]*--ev/],
    [["plan", "--help"], /--slowdown P%[\s\S]*--final-time S[\s\S]*--format csv\|json/], [["batch", "-h"], /one JSON object a\s+line[\s\S]*in input order[\s\S]*--workers N/], [["help", "batch"], /--workers N/]]) {
    const r = cli(...args);
    assert.equal(r.status, 0);
    assert.match(r.stdout, re, args.join(" "));
  }
  const v = cli("--version");
  assert.equal(v.stdout.trim(), eco.version());
});
