#!/usr/bin/env node
// The `ecodrive` command: fit a model from a log, plan a route, plan a batch of trips on worker
// threads. Plain Node (≥ 18), nothing beyond this package. `ecodrive --help` says how.
import { parseArgs } from "node:util";
import { Worker } from "node:worker_threads";
import { availableParallelism, cpus } from "node:os";
import { dirname, resolve } from "node:path";
import { createInterface } from "node:readline";
import { closeSync, createReadStream, writeFileSync } from "node:fs";
import {
  eco, CliError, DEFAULT_ACCEL_MAX, toJson, readText, openFile, loadRoute, loadModel,
  parseSlowdown, planTrip, planCsv, errorData,
} from "./jobs.mjs";

const HELP = {
  main: `ecodrive ${eco.version()}: energy-optimal speed plans from a driving log.

Usage:
  ecodrive fit LOG [--ev] [--reader road|dyno|truck] [--radius M] ...   model JSON on stdout
  ecodrive plan --route ROUTE --model MODEL [--slowdown 5% | --final-time S] [--format csv|json]
  ecodrive batch JOBS.ndjson [--workers N] [--model MODEL]              results as NDJSON

  ecodrive COMMAND --help    the options of a command
  ecodrive --version         the package version

Files may be "-" for stdin. Errors go to stderr, in words, with their code; the exit status is
0 on success, 1 when the input or a job failed, 2 for a wrong command line.`,

  fit: `ecodrive fit LOG [options] > model.json

Fits a model v̇ = Σ θ_i φ_i(u, v, α) to a driving log (CSV with a header, or JSON) and writes
the model as JSON on stdout, ready for \`ecodrive plan --model\`. A one-line summary goes to stderr.

Options:
  --reader road|dyno|truck  read the log as the shipped real logs of that kind (battery power
                            from voltage × current for road/dyno; see realLogOptions)
  --input force|torque|power  the unit of the input column (default: from the header)
  --radius M                effective wheel radius [m] of a torque input (implies --input torque)
  --lag                     also estimate a first-order input lag (fitModel inputLag)
  --ev                      fit the electric-vehicle preset (fitEv: battery power, split
                            drive/regen, auxiliaries, road load) instead of fitModel
  --options JSON            more fit options: a FitSpec (fitModel) or EvPresetOptions (--ev)
  --log-options JSON        more LogOptions for reading the log (columns, units, …)
  --report FILE             also write the whole fit report as JSON to FILE
  -q, --quiet               no summary on stderr
  -h, --help                this text

Example:
  ecodrive fit www/examples/truck_log.csv --radius 0.1 --lag > truck.model.json`,

  plan: `ecodrive plan --route ROUTE --model MODEL [options]

Plans the energy-optimal speed profile along ROUTE (CSV or JSON: x, speed limit, slope; units
from header suffixes such as _kmh) with MODEL (the JSON of \`ecodrive fit\`), and writes it on
stdout. Without --slowdown or --final-time the plan drives the minimum time T_min.

Options:
  --slowdown P%             T_f = (1 + P/100) · T_min, e.g. --slowdown 5%
  --final-time S            T_f in seconds
  --format csv|json         csv (default): x_m,t_s,v_mps,vdot_mps2,u,power_W, one row per grid
                            node (segment values blank on the last); json: the whole plan
  --spacing M               grid spacing [m] (default 10)
  --accel-max A             |v̇| limit [m/s²] (default ${DEFAULT_ACCEL_MAX}, case A's truck)
  --input-min U, --input-max U   input limits, in the model's input unit (default none)
  --power-min W, --power-max W   mechanical power limits [W] (default none)
  --limits JSON             the limits as a JSON object (the flags above override it)
  --route-options JSON      RouteOptions for reading the route (columns, units, stops, …)
  --out FILE                write the plan to FILE instead of stdout
  -q, --quiet               no summary on stderr
  -h, --help                this text

A final time below T_min plans nothing: the command says T_min and exits with status 1.
Plans that end at the iteration limit are written, with a warning.

Example:
  ecodrive plan --route www/examples/truck_route.csv --model truck.model.json \\
    --slowdown 5% --input-min -4000 --input-max 4000 > plan.csv`,

  batch: `ecodrive batch JOBS.ndjson [options] > results.ndjson

Plans many trips on worker threads, each with its own wasm instance. JOBS has one JSON object a
line (blank lines are skipped):

  {"id": "trip-1", "route": "routes/a.csv", "model": "van.model.json",
   "limits": {"accelMax": 0.8, "inputMin": -4000, "inputMax": 4000}, "slowdown": "5%"}

Fields: route (a file, relative to the jobs file, or an inline route object), model (a file or
an object; default --model), limits (default --limits, else {"accelMax": ${DEFAULT_ACCEL_MAX}}), finalTime [s]
or slowdown ("5%"; neither: T_min), and optionally id, spacing, routeOptions, options (more
PlanOptions). Route and model files are read once per worker.

Results go to stdout as NDJSON in input order, one line per job:
  {"line": 1, "id": "trip-1", "status": "optimal", "finalTime": …, "minTime": …, "energyKwh": …, …}
A bad job gives an error line and the batch goes on:
  {"line": 7, "id": "trip-7", "error": {"code": "INVALID_ROUTE", "message": "…"}}
Progress goes to stderr. The exit status is 1 when any job failed. An infeasible final time
is a result (status "infeasible", with minTime), not a failure.

Options:
  --workers N               worker threads (default: the number of cores)
  --model MODEL             the model of jobs without one
  --limits JSON             the limits of jobs without any
  --spacing M               grid spacing [m] of jobs without one (default 10)
  --plans                   include each plan's series (x, t, v, vdot, u, power) in its line
  --out FILE                write the results to FILE instead of stdout
  -q, --quiet               no progress on stderr
  -h, --help                this text`,
};

const OPTIONS = {
  fit: {
    reader: { type: "string" }, input: { type: "string" }, radius: { type: "string" },
    lag: { type: "boolean" }, ev: { type: "boolean" }, options: { type: "string" },
    "log-options": { type: "string" }, report: { type: "string" },
    quiet: { type: "boolean", short: "q" }, help: { type: "boolean", short: "h" },
  },
  plan: {
    route: { type: "string" }, model: { type: "string" }, slowdown: { type: "string" },
    "final-time": { type: "string" }, format: { type: "string" }, spacing: { type: "string" },
    "accel-max": { type: "string" }, "input-min": { type: "string" }, "input-max": { type: "string" },
    "power-min": { type: "string" }, "power-max": { type: "string" }, limits: { type: "string" },
    "route-options": { type: "string" }, out: { type: "string" },
    quiet: { type: "boolean", short: "q" }, help: { type: "boolean", short: "h" },
  },
  batch: {
    workers: { type: "string" }, model: { type: "string" }, limits: { type: "string" },
    spacing: { type: "string" }, plans: { type: "boolean" }, out: { type: "string" },
    quiet: { type: "boolean", short: "q" }, help: { type: "boolean", short: "h" },
  },
};

/** A wrong command line: printed with a pointer to --help, exit status 2. */
class UsageError extends Error {}

const say = (line) => process.stderr.write(line + "\n");

function number(value, flag, { positive = false, integer = false } = {}) {
  const n = Number(value);
  if (value === undefined || value.trim() === "" || !Number.isFinite(n) || (positive && !(n > 0)) || (integer && !Number.isInteger(n))) {
    throw new UsageError(`${flag} needs ${integer ? "a whole number" : "a number"}${positive ? " > 0" : ""}, not ${JSON.stringify(value)}`);
  }
  return n;
}

function jsonFlag(value, flag) {
  if (value === undefined) return undefined;
  try {
    const v = JSON.parse(value);
    if (v === null || typeof v !== "object" || Array.isArray(v)) throw new Error("not an object");
    return v;
  } catch (e) {
    throw new UsageError(`${flag} needs a JSON object, e.g. ${flag} '{"accelMax": 0.8}' (${e.message})`);
  }
}

function fit(values, positionals) {
  if (positionals.length !== 1) throw new UsageError(positionals.length ? `fit takes one log, not ${positionals.length}` : "fit needs a log file: ecodrive fit LOG");
  const kinds = ["road", "dyno", "truck"];
  if (values.reader !== undefined && !kinds.includes(values.reader)) throw new UsageError(`--reader is one of ${kinds.join(", ")}, not ${JSON.stringify(values.reader)}`);
  const inputs = ["force", "torque", "power"];
  if (values.input !== undefined && !inputs.includes(values.input)) throw new UsageError(`--input is one of ${inputs.join(", ")}, not ${JSON.stringify(values.input)}`);
  if (values.radius !== undefined && values.input !== undefined && values.input !== "torque") throw new UsageError("--radius is for a torque input; leave out --input or say --input torque");
  if (values.input === "torque" && values.radius === undefined) throw new UsageError("a torque input needs --radius M (the effective wheel radius in metres)");
  const logOptions = { ...(values.reader ? eco.realLogOptions(values.reader) : {}), ...jsonFlag(values["log-options"], "--log-options") };
  if (values.radius !== undefined) logOptions.inputKind = { kind: "torque", radius: number(values.radius, "--radius", { positive: true }) };
  else if (values.input) logOptions.inputKind = { kind: values.input };
  const text = readText(positionals[0], "log");
  let log;
  try {
    log = eco.parseLog(text, logOptions);
  } catch (e) {
    if (e.code === "INVALID_OPTION" && /inputKind/.test(e.message) && /torque/.test(e.message)) {
      e.message += " (on the command line: --radius M)";
    }
    throw e;
  }
  const extra = jsonFlag(values.options, "--options") ?? {};
  let model, report, line;
  if (values.ev) {
    if (values.lag) throw new UsageError("--lag is for fitModel; the EV preset (--ev) has no input lag");
    const ev = eco.fitEv(log, extra);
    model = ev.model; report = ev;
    const p = ev.physics;
    line = `fit (EV preset): m_eq ${p.equivalentMass.toFixed(0)} kg, road load A ${p.roadLoadA.toFixed(1)} N, B ${p.roadLoadB.toFixed(2)} N/(m/s), C ${p.roadLoadC.toFixed(3)} N/(m/s)², aux ${p.auxPower.toFixed(0)} W; speed fit ${ev.report.fitPercent.toFixed(2)} %`;
  } else {
    const r = eco.fitModel(log, { ...(values.lag ? { inputLag: true } : {}), ...extra });
    model = r.model; report = r;
    line = `fit: terms ${r.terms.join(", ")}; speed fit ${r.fitPercent.toFixed(2)} %; ${r.status}` +
      (r.inputLag ? `; input lag ${r.inputLag.value.toFixed(3)} ± ${r.inputLag.stderr.toFixed(3)} s` : "") +
      `; ${r.samplesUsed} samples` + (r.dropped.length ? `; dropped ${r.dropped.map((d) => d.term).join(", ")}` : "");
  }
  for (const w of log.warnings) say(`warning: ${w}`);
  if (values.report) writeFileSync(values.report, toJson(report, 2) + "\n");
  process.stdout.write(toJson(model, 2) + "\n");
  if (!values.quiet) say(line);
  return 0;
}

function limitsFrom(values) {
  const limits = { accelMax: DEFAULT_ACCEL_MAX, ...jsonFlag(values.limits, "--limits") };
  const flags = [["accel-max", "accelMax"], ["input-min", "inputMin"], ["input-max", "inputMax"], ["power-min", "powerMin"], ["power-max", "powerMax"]];
  for (const [flag, key] of flags) if (values[flag] !== undefined) limits[key] = number(values[flag], `--${flag}`);
  return limits;
}

function plan(values, positionals) {
  if (positionals.length) throw new UsageError(`plan takes no positional arguments (got ${positionals.map((p) => JSON.stringify(p)).join(" ")}); use --route and --model`);
  if (!values.route) throw new UsageError("plan needs --route ROUTE");
  if (!values.model) throw new UsageError("plan needs --model MODEL (the output of ecodrive fit)");
  const format = values.format ?? "csv";
  if (!["csv", "json"].includes(format)) throw new UsageError(`--format is csv or json, not ${JSON.stringify(format)}`);
  if (values.slowdown !== undefined && values["final-time"] !== undefined) throw new UsageError("give --slowdown or --final-time, not both");
  let slowdown = null;
  if (values.slowdown !== undefined) {
    try { slowdown = parseSlowdown(values.slowdown); } catch (e) { throw new UsageError(`--slowdown: ${e.message}`); }
  }
  const finalTime = values["final-time"] === undefined ? null : number(values["final-time"], "--final-time", { positive: true });
  const spacing = values.spacing === undefined ? null : number(values.spacing, "--spacing", { positive: true });
  const limits = limitsFrom(values);
  const route = loadRoute(values.route, jsonFlag(values["route-options"], "--route-options") ?? {});
  const model = loadModel(values.model);
  const t0 = performance.now();
  const { plan: p, minTime } = planTrip(route, model, { limits, finalTime, slowdown, spacing });
  const seconds = (performance.now() - t0) / 1000;
  const write = (text) => (values.out ? writeFileSync(values.out, text) : process.stdout.write(text));
  if (p.status === "infeasible") {
    if (format === "json") write(toJson(p, 2) + "\n");
    throw new CliError("INFEASIBLE", `no plan: the final time ${p.finalTime.toFixed(1)} s is below the minimum time ${p.minTime.toFixed(1)} s within these limits`);
  }
  write(format === "json" ? toJson(p, 2) + "\n" : planCsv(p));
  if (p.status !== "optimal") say(`warning: the plan is ${p.status} (constraint violation ${p.constraintViolation.toExponential(1)}), not optimal`);
  if (!values.quiet) {
    const tmin = minTime ?? null;
    say(`plan: ${p.status}, T_f ${p.finalTime.toFixed(1)} s` + (tmin ? ` (T_min ${tmin.toFixed(1)} s, +${(100 * (p.finalTime / tmin - 1)).toFixed(2)} %)` : "") +
      `, energy ${(p.energy / 3.6e6).toFixed(3)} kWh, ${p.iterations} iterations, ${seconds.toFixed(1)} s`);
  }
  return 0;
}

async function batch(values, positionals) {
  if (positionals.length !== 1) throw new UsageError(positionals.length ? `batch takes one jobs file, not ${positionals.length}` : "batch needs a jobs file: ecodrive batch JOBS.ndjson");
  const cores = typeof availableParallelism === "function" ? availableParallelism() : cpus().length;
  const workers = values.workers === undefined ? cores : number(values.workers, "--workers", { positive: true, integer: true });
  const file = positionals[0];
  const defaults = {
    baseDir: file === "-" ? process.cwd() : dirname(resolve(file)),
    model: values.model === undefined ? undefined : resolve(values.model),
    limits: jsonFlag(values.limits, "--limits"),
    spacing: values.spacing === undefined ? undefined : number(values.spacing, "--spacing", { positive: true }),
    plans: Boolean(values.plans),
  };
  if (defaults.model) loadModel(defaults.model); // a bad --model is a usage-level failure, said once
  if (file !== "-") closeSync(openFile(file)); // says "no such file" before any worker starts

  const out = values.out ? { lines: [], write(s) { this.lines.push(s); } } : { write: (s) => process.stdout.write(s) };
  const tty = process.stderr.isTTY && !values.quiet;
  const t0 = performance.now();
  let total = 0, doneCount = 0, failed = 0, lastProgress = 0, inputDone = false;
  const queue = [];                  // jobs read and not yet handed to a worker
  const results = new Map();         // finished out of order, waiting for their turn
  let nextOut = 0;
  const lineOf = [];                 // input line number of each job
  const idOf = [];

  const progress = (final) => {
    if (values.quiet) return;
    const s = (performance.now() - t0) / 1000;
    const rate = doneCount / Math.max(s, 1e-9);
    const left = inputDone ? total - doneCount : NaN;
    const text = `batch: ${doneCount}${inputDone ? `/${total}` : ""} done, ${failed} failed, ${rate.toFixed(2)} plans/s` +
      (final ? ` in ${s.toFixed(1)} s, ${pool.length} worker${pool.length === 1 ? "" : "s"}` : Number.isFinite(left) && rate > 0 ? `, about ${Math.ceil(left / rate)} s left` : "");
    if (tty) process.stderr.write(`\r${text}\x1b[K${final ? "\n" : ""}`);
    else if (final || s - lastProgress >= 5) { say(text); lastProgress = s; }
  };

  let finish;
  const finished = new Promise((ok) => { finish = ok; });
  const pool = [];
  const flush = () => {
    while (results.has(nextOut)) {
      const r = results.get(nextOut);
      results.delete(nextOut);
      out.write(toJson({ line: lineOf[nextOut], ...(idOf[nextOut] !== undefined ? { id: idOf[nextOut] } : {}), ...r }) + "\n");
      nextOut++;
    }
    if (inputDone && nextOut === total) finish();
  };
  const give = (w) => {
    const job = queue.shift();
    w.job = job?.index;
    if (job !== undefined) w.thread.postMessage(job);
  };
  const spawn = () => {
    const w = { thread: new Worker(new URL("./worker.mjs", import.meta.url), { workerData: defaults }), job: undefined };
    w.thread.on("message", ({ index, result, error, fatal }) => {
      doneCount++;
      if (error) failed++;
      results.set(index, error ? { error } : result);
      w.job = undefined;
      if (fatal) replace(w); else give(w);
      flush();
      progress(false);
    });
    w.thread.on("error", (e) => {
      // The worker died outside the library (e.g. out of memory): its job fails, a fresh worker goes on.
      if (w.job !== undefined) { doneCount++; failed++; results.set(w.job, { error: errorData(e) }); w.job = undefined; flush(); }
      replace(w);
    });
    return w;
  };
  const replace = (w) => {
    w.thread.removeAllListeners();
    w.thread.terminate();
    const fresh = spawn();
    pool[pool.indexOf(w)] = fresh;
    give(fresh);
  };

  const rl = createInterface({ input: file === "-" ? process.stdin : createReadStream(file), crlfDelay: Infinity });
  let lineNo = 0;
  for await (const text of rl) {
    lineNo++;
    if (text.trim() === "") continue;
    const index = total++;
    lineOf[index] = lineNo;
    try { const id = JSON.parse(text)?.id; if (typeof id === "string" || typeof id === "number") idOf[index] = id; } catch { /* the worker says why */ }
    queue.push({ index, text });
    if (pool.length < workers) pool.push(spawn());
    const idle = pool.find((w) => w.job === undefined);
    if (idle) give(idle);
  }
  inputDone = true;
  flush();
  if (total === 0) say("batch: the jobs file has no jobs");
  else await finished;
  progress(true);
  await Promise.all(pool.map((w) => w.thread.terminate()));
  if (values.out) writeFileSync(values.out, out.lines.join(""));
  return failed > 0 ? 1 : 0;
}

const COMMANDS = { fit, plan, batch };

async function main(argv) {
  const [command, ...rest] = argv;
  if (command === undefined) { process.stderr.write(HELP.main + "\n"); return 2; }
  if (command === "--help" || command === "-h" || command === "help") {
    const topic = command === "help" ? rest[0] : undefined;
    process.stdout.write((HELP[topic] ?? HELP.main) + "\n");
    return 0;
  }
  if (command === "--version" || command === "-v") { process.stdout.write(eco.version() + "\n"); return 0; }
  if (!(command in COMMANDS)) throw new UsageError(`unknown command ${JSON.stringify(command)}: the commands are fit, plan and batch`);
  // `--input-min -4000`: a negative number is the value of a string option, not a flag.
  const args = [];
  for (let i = 0; i < rest.length; i++) {
    const name = rest[i].startsWith("--") ? rest[i].slice(2) : null;
    if (name && OPTIONS[command][name]?.type === "string" && /^-(\d|\.\d)/.test(rest[i + 1] ?? "")) args.push(`${rest[i]}=${rest[++i]}`);
    else args.push(rest[i]);
  }
  let parsed;
  try {
    parsed = parseArgs({ args, options: OPTIONS[command], allowPositionals: true, strict: true });
  } catch (e) {
    throw new UsageError(e.message.replace(/\. To specify a positional argument.*$/s, ""));
  }
  if (parsed.values.help) { process.stdout.write(HELP[command] + "\n"); return 0; }
  return COMMANDS[command](parsed.values, parsed.positionals);
}

const command = process.argv[2];
main(process.argv.slice(2)).then((code) => { process.exitCode = code; }, (e) => {
  const where = COMMANDS[command] ? `ecodrive ${command}` : "ecodrive";
  if (e instanceof UsageError) {
    say(`${where}: ${e.message}\n(see ${COMMANDS[command] ? `ecodrive ${command} --help` : "ecodrive --help"})`);
    process.exitCode = 2;
  } else {
    const { code, message } = errorData(e);
    say(`${where}: ${message} [${code}]`);
    process.exitCode = 1;
  }
});
