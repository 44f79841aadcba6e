// What the `ecodrive` command and its batch workers share: reading routes and models, the limits
// and final time of a plan, one batch job, and errors as words with a code.
import { openSync, readFileSync } from "node:fs";
import { isAbsolute, resolve } from "node:path";
import * as eco from "../ecodrive.node.js";

export { eco };

/** Errors of the command line itself carry a code like the library's (`err.code`). */
export class CliError extends Error {
  constructor(code, message) { super(message); this.code = code; }
}

/** The default acceleration limit [m/s²] when none is given: case A's truck (the paper's 0.8). */
export const DEFAULT_ACCEL_MAX = 0.8;

/** JSON with typed arrays written as arrays. */
export const toJson = (value, indent) =>
  JSON.stringify(value, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v), indent);

const fileError = (e, path, what) => new CliError("FILE", `cannot read the ${what} ${JSON.stringify(path)}: ${
  e.code === "ENOENT" ? "no such file" : e.code === "EISDIR" ? "it is a directory" : e.code === "EACCES" ? "permission denied" : e.message}`);

/** Reads a text file ("-" is stdin); a missing or unreadable file is a CliError naming it. */
export function readText(path, what) {
  try {
    return readFileSync(path === "-" ? 0 : path, "utf8");
  } catch (e) {
    throw fileError(e, path, what);
  }
}

/** Opens a file for reading (a descriptor), or throws the CliError of readText. */
export function openFile(path, what = "jobs file") {
  try {
    return openSync(path, "r");
  } catch (e) {
    throw fileError(e, path, what);
  }
}

/** Parses JSON text, or throws a CliError saying where it is not JSON. */
export function parseJson(text, what) {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new CliError("FORMAT", `the ${what} is not valid JSON (${e.message})`);
  }
}

/** A route from a file (CSV or JSON, as `parseRoute` reads them) or an inline JSON object. */
export function loadRoute(spec, options = {}, baseDir = ".") {
  const text = typeof spec === "string" ? readText(resolvePath(spec, baseDir), "route") : JSON.stringify(spec);
  const opts = typeof spec === "string" ? options : { ...options, format: "json" };
  return eco.parseRoute(text, opts);
}

/** A model from a JSON file (what `ecodrive fit` writes) or an inline object. */
export function loadModel(spec, baseDir = ".") {
  const model = typeof spec === "string" ? parseJson(readText(resolvePath(spec, baseDir), "model"), `model ${JSON.stringify(spec)}`) : spec;
  if (model === null || typeof model !== "object" || Array.isArray(model)) {
    throw new CliError("INVALID_MODEL", "a model must be a JSON object like the output of `ecodrive fit`");
  }
  // A full fit report (from the library, or `fit --report`) is accepted for its `model`.
  return "model" in model && "theta" in (model.model ?? {}) ? model.model : model;
}

const resolvePath = (p, baseDir) => (p === "-" || isAbsolute(p) ? p : resolve(baseDir, p));

/** A slowdown "5%" (or 5 %, "12.8 %") as the fraction 0.05; anything else is an error in words. */
export function parseSlowdown(value) {
  const m = typeof value === "string" ? /^\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*%\s*$/.exec(value) : null;
  if (!m) {
    throw new CliError("INVALID_OPTION", `slowdown ${JSON.stringify(value)} is not a percentage: write it with a percent sign, e.g. "5%" for 5 % above the minimum time`);
  }
  return Number(m[1]) / 100;
}

/**
 * Plans one trip: T_f from `finalTime` [s], or (1 + slowdown) · T_min, or T_min when neither is
 * given. Returns { plan, minTime, slowdown }; a plan's solver outcome (`status`) is data.
 */
export function planTrip(route, model, { limits, finalTime, slowdown, spacing, options = {} }) {
  if (finalTime != null && slowdown != null) {
    throw new CliError("INVALID_OPTION", "give a final time or a slowdown, not both");
  }
  let minTime = null;
  let tf = finalTime ?? undefined;
  if (slowdown != null) {
    minTime = eco.minimumTime(route, model, limits, spacing ?? null).time;
    tf = (1 + slowdown) * minTime;
  }
  // Absent options are left out, not set to undefined: the library reads `spacing: undefined`
  // as a value and rejects it.
  const opts = { ...options, limits };
  if (spacing != null) opts.spacing = spacing;
  if (tf !== undefined) opts.finalTime = tf;
  const plan = eco.planSpeed(route, model, opts);
  return { plan, minTime: minTime ?? plan.minTime, slowdown };
}

/** The plan as the page exports it: one row per node, segment values blank on the last. */
export function planCsv(p) {
  const lines = ["x_m,t_s,v_mps,vdot_mps2,u,power_W"];
  for (let i = 0; i < p.x.length; i++) {
    const seg = i < p.v.length;
    lines.push([p.x[i], p.t[i], seg ? p.v[i] : "", seg ? p.vdot[i] : "", seg ? p.u[i] : "", seg ? p.power[i] : ""].join(","));
  }
  return lines.join("\n") + "\n";
}

/** One line of a result: the numbers a fleet needs, the plan's series only when asked for. */
export function summary(plan, route, minTime, slowdown, withPlan) {
  const planned = plan.status !== "infeasible";
  const out = {
    status: plan.status, finalTime: plan.finalTime, minTime: minTime ?? null,
    slowdown: slowdown ?? (minTime ? plan.finalTime / minTime - 1 : null),
    distance: route.x[route.x.length - 1] - route.x[0],
    energy: planned ? plan.energy : null, energyKwh: planned ? plan.energy / 3.6e6 : null,
    peakPower: planned ? plan.peakPower : null,
    iterations: plan.iterations, constraintViolation: plan.constraintViolation,
    solveTimeMs: plan.solveTimeMs, gap: plan.reference?.gap ?? null,
  };
  if (withPlan && planned) out.plan = { x: plan.x, t: plan.t, v: plan.v, vdot: plan.vdot, u: plan.u, power: plan.power };
  return out;
}

const JOB_FIELDS = new Set(["id", "route", "routeOptions", "model", "limits", "finalTime", "slowdown", "spacing", "options"]);

/**
 * Runs one batch job (a line of the jobs file, as text). `defaults` = { model, limits, spacing,
 * plans, baseDir }; `cache` keeps parsed route and model files by path for the worker's life.
 * Returns the result object (without `line`); throws on a bad job.
 */
export function runJob(text, defaults, cache) {
  let job;
  try {
    job = JSON.parse(text);
  } catch (e) {
    throw new CliError("INVALID_JOB", `the line is not valid JSON (${e.message})`);
  }
  if (job === null || typeof job !== "object" || Array.isArray(job)) throw new CliError("INVALID_JOB", "a job must be a JSON object");
  for (const k of Object.keys(job)) {
    if (!JOB_FIELDS.has(k)) throw new CliError("INVALID_JOB", `unknown field \`${k}\` (a job has ${[...JOB_FIELDS].join(", ")})`);
  }
  if (job.route == null) throw new CliError("INVALID_JOB", "the job has no `route` (a file name or a route object)");
  const modelSpec = job.model ?? defaults.model;
  if (modelSpec == null) throw new CliError("INVALID_JOB", "the job has no `model` and no --model was given");
  if (job.finalTime != null && (typeof job.finalTime !== "number" || !(job.finalTime > 0))) {
    throw new CliError("INVALID_JOB", `\`finalTime\` must be a number of seconds > 0, not ${JSON.stringify(job.finalTime)}`);
  }
  const base = defaults.baseDir ?? ".";
  const cached = (kind, spec, make) => {
    if (typeof spec !== "string") return make();
    const key = `${kind}\0${resolvePath(spec, base)}\0${kind === "route" ? JSON.stringify(job.routeOptions ?? {}) : ""}`;
    if (!cache.has(key)) cache.set(key, make());
    return cache.get(key);
  };
  const route = cached("route", job.route, () => loadRoute(job.route, job.routeOptions ?? {}, base));
  const model = cached("model", modelSpec, () => loadModel(modelSpec, base));
  const limits = job.limits ?? defaults.limits ?? { accelMax: DEFAULT_ACCEL_MAX };
  const slowdown = job.slowdown == null ? null : parseSlowdown(job.slowdown);
  const { plan, minTime } = planTrip(route, model, {
    limits, finalTime: job.finalTime ?? null, slowdown, spacing: job.spacing ?? defaults.spacing ?? null, options: job.options ?? {},
  });
  return summary(plan, route, minTime, slowdown, defaults.plans);
}

/** An error as data: { code, message }; errors that are not ecodrive's or the CLI's are INTERNAL. */
export function errorData(e) {
  if (e instanceof Error && typeof e.syscall === "string") return { code: "FILE", message: `${e.path ?? "a file"}: ${e.message}` };
  if (e instanceof Error && typeof e.code === "string" && !e.code.startsWith("ERR_")) return { code: e.code, message: e.message };
  return { code: "INTERNAL", message: e instanceof Error ? `${e.name}: ${e.message}` : String(e) };
}
