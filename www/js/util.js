// Shared helpers: DOM access, number formatting, errors in words, KPI elements, downloads.
import { Engine } from "../worker-client.js";

export const $ = (id) => document.getElementById(id);
export const KMH = 3.6;
export const KWH = 3.6e6;

const finite = (x) => x !== null && x !== undefined && Number.isFinite(Number(x));
/** `x` with `d` significant digits, "–" for none or a non-finite number (never "Infinity"). */
export const fmt = (x, d = 3) => (finite(x) ? Number(Number(x).toPrecision(d)).toString() : "–");
export const fixed = (x, d = 1) => (finite(x) ? Number(x).toFixed(d) : "–");
export const signed = (x, d) => (finite(x) ? `${x >= 0 ? "+" : ""}${Number(x).toFixed(d)}` : "–");

// Reader and planner option names → the words a user sees next to the control.
const WORDS = {
  mergeDuplicateTimes: "merge repeated time stamps", resampleHz: "resample to [Hz]",
  trimStandstill: "trim standstill at the ends", decimalComma: "decimal comma",
  powerFromVoltageCurrent: "battery power from voltage × current", slopeFromElevation: "slope from elevation",
  elevationWindow: "elevation window", inputScale: "input scale", currentSign: "current sign",
  accelMax: "|acceleration| limit", inputMin: "input min", inputMax: "input max", finalTime: "final time",
  spacing: "grid spacing", timeUnit: "time unit", speedUnit: "speed unit", slopeUnit: "slope unit",
  powerUnit: "power unit", inputKind: "input is", massMin: "least equivalent mass", massMax: "largest equivalent mass",
};

/** An error's message in a driver-energy engineer's words. */
export function words(err) {
  let m = String(err?.message ?? err);
  m = m.replace(/invalid type: null, expected f64/g, "a number is missing (empty field?)");
  m = m.replace(/invalid type: [^,]*, expected f64/g, "a number is expected here");
  m = m.replace(/`?\b(\w+)\b`?/g, (all, w) => (WORDS[w] ? `“${WORDS[w]}”` : all));
  m = m.replace(/missing column ``/g, "a column is not chosen");
  return m;
}

export function showError(id, err) {
  const el = $(id);
  if (!err) { el.hidden = true; el.textContent = ""; return; }
  el.hidden = false;
  el.textContent = words(err);
  if (err.code) el.dataset.code = err.code; else delete el.dataset.code;
}

let busyCount = 0;
export function busy(on) {
  busyCount += on ? 1 : -1;
  $("busy").hidden = busyCount <= 0;
}

// Workers: `engine` (reading, fitting, planning), `loopEngine` (controller and closed loop),
// `sweepEngine` (sweeps), `fitEngine` (fits; cancelled by terminating it).
export const engine = new Engine("planning worker");
export const loopEngine = new Engine("closed-loop worker");
export const sweepEngine = new Engine("sweep worker");
export const fitEngine = new Engine("fit worker");

// A worker that died: said in words (#engine-status) until dismissed; what the user entered is
// in the store and IndexedDB and stays on the page, so the step can simply be run again.
let crashes = 0;
Engine.onCrash = (eng, reason, restarted) => {
  crashes++;
  const box = $("engine-status");
  if (!box) return;
  box.hidden = false;
  box.dataset.crashes = String(crashes);
  box.dataset.restarted = restarted ? "1" : "0";
  $("engine-status-text").textContent = `The ${eng.name} stopped unexpectedly (${reason}). ` + (restarted
    ? "A new one has been started. Your log, route and settings are kept: run the step again (Plan, Fit or Run sweep)."
    : "It stopped again as it started, so it was not restarted: reload the page (your log, route and settings are kept in this browser).");
};

export async function runOn(eng, op, args, onProgress) {
  busy(true);
  try { return await eng.call(op, args, onProgress); } finally { busy(false); }
}
export const run = (op, args, onProgress) => runOn(engine, op, args, onProgress);

/** A <div><dt/><dd/></div> KPI; `name` sets data-kpi (and data-value, SI) on the dd. */
export function kpi(label, text, id, name, value) {
  const d = document.createElement("div");
  const dt = document.createElement("dt"); dt.textContent = label;
  const dd = document.createElement("dd"); dd.textContent = text; if (id) dd.id = id;
  if (name) { dd.dataset.kpi = name; dd.dataset.value = finite(value) ? String(value) : ""; }
  d.append(dt, dd);
  return d;
}

export function download(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement("a");
  a.href = url; a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export const plain = (o) => JSON.stringify(o, (k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v), 2);

export function interp(xs, ys, x) {
  let lo = 0, hi = xs.length - 1;
  if (x <= xs[0]) return ys[0];
  if (x >= xs[hi]) return ys[hi];
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (xs[m] <= x) lo = m; else hi = m; }
  const w = (x - xs[lo]) / (xs[hi] - xs[lo]);
  return ys[lo] + w * (ys[hi] - ys[lo]);
}

export function table(el, headers, rows) {
  el.innerHTML = "";
  const head = el.createTHead().insertRow();
  for (const h of headers) { const th = document.createElement("th"); th.scope = "col"; th.textContent = h; head.append(th); }
  const body = el.createTBody();
  for (const r of rows) { const tr = body.insertRow(); for (const c of r) tr.insertCell().textContent = c; }
  return body;
}
