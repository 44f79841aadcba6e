// Section 1: the driving log. The file is inspected by the package (inspectLog: format,
// separator, decimal comma, headers, the column each field resolves to, the vehicle kind and
// suggested reader options); the mapping shows every reader option of LogOptions; "Read log"
// re-reads the current file, which is kept in memory and in IndexedDB.
import { store, putFile, getFile } from "./store.js";
import { $, run, showError, fixed, words } from "./util.js";

const { saved, live } = store;
export const FIELDS = [
  ["time", "time", false], ["speed", "speed", false], ["input", "input u", true], ["alpha", "slope", true],
  ["power", "battery power", true], ["voltage", "battery voltage", true], ["current", "battery current", true],
  ["voltage2", "second voltage", true], ["current2", "second current", true], ["elevation", "elevation", true],
];

export function buildColumnControls() {
  const grid = $("col-grid");
  grid.innerHTML = "";
  for (const [k, label, none] of FIELDS) {
    const l = document.createElement("label");
    l.textContent = `${label} column `;
    const s = document.createElement("select");
    s.id = `col-${k}`; s.dataset.none = none ? "1" : "";
    l.append(s);
    grid.append(l);
  }
}

function fillColumns(headers, columns) {
  for (const [k, , none] of FIELDS) {
    const s = $(`col-${k}`);
    s.innerHTML = "";
    s.append(new Option(none ? "(none)" : "(detect)", ""));
    for (const h of headers) s.append(new Option(h, h));
    s.value = columns?.[k] && headers.includes(columns[k]) ? columns[k] : "";
  }
}

/** Sets every reader control from LogOptions `o` (a suggestion or a saved mapping). */
export function setControls(o) {
  $("unit-time").value = o.timeUnit ?? "";
  $("unit-speed").value = o.speedUnit ?? "";
  $("unit-input").value = o.inputKind?.kind ?? "";
  if (o.inputKind?.radius) $("unit-radius").value = o.inputKind.radius;
  $("input-scale").value = o.inputScale ?? "";
  $("unit-slope").value = o.slopeUnit ?? "";
  $("unit-power").value = o.powerUnit ?? "";
  $("opt-format").value = o.format ?? "auto";
  $("opt-decimal").value = o.decimalComma === true ? "yes" : o.decimalComma === false ? "no" : "";
  $("opt-current-sign").value = String(o.currentSign ?? -1);
  $("opt-elev-window").value = o.elevationWindow ?? 200;
  $("opt-resample").value = o.resampleHz ?? "";
  $("opt-vi").checked = !!o.powerFromVoltageCurrent;
  $("opt-elev").checked = !!o.slopeFromElevation;
  $("opt-merge").checked = !!o.mergeDuplicateTimes;
  $("opt-trim").checked = !!o.trimStandstill;
}

const num = (id) => { const v = $(id).value.trim(); return v === "" ? null : Number(v); };

/** The LogOptions the controls describe (options left at "from the header" are omitted). */
export function readerOptions() {
  const columns = {};
  for (const [k] of FIELDS) { const v = $(`col-${k}`).value; if (v) columns[k] = v; }
  const o = { columns, format: $("opt-format").value };
  for (const [key, id] of [["timeUnit", "unit-time"], ["speedUnit", "unit-speed"], ["slopeUnit", "unit-slope"], ["powerUnit", "unit-power"]]) {
    if ($(id).value) o[key] = $(id).value;
  }
  const kind = $("unit-input").value;
  if (kind) o.inputKind = kind === "torque" ? { kind, radius: Number($("unit-radius").value) } : { kind };
  if (num("input-scale") !== null) o.inputScale = num("input-scale");
  const dc = $("opt-decimal").value;
  if (dc) o.decimalComma = dc === "yes";
  o.currentSign = Number($("opt-current-sign").value);
  if (num("opt-elev-window") !== null) o.elevationWindow = num("opt-elev-window");
  if (num("opt-resample")) o.resampleHz = num("opt-resample");
  o.powerFromVoltageCurrent = $("opt-vi").checked;
  o.slopeFromElevation = $("opt-elev").checked;
  o.mergeDuplicateTimes = $("opt-merge").checked;
  o.trimStandstill = $("opt-trim").checked;
  return o;
}

/** The input the vehicle kind reads: electric → the battery power column as the power input;
 * road → the input column the package found, a torque where the package's notes say so. */
export function applyKind(k) {
  const ins = live.inspection;
  if (k === "electric") {
    $("unit-input").value = "power";
    const p = $("col-power").value || ins?.columns.power || "";
    if (p) $("col-input").value = p;
  } else if (ins) {
    $("col-input").value = ins.columns.input && ins.columns.input !== ins.columns.power ? ins.columns.input : "";
    if (ins.notes.some((n) => /is a torque/.test(n))) $("unit-input").value = "torque";
    else if ($("unit-input").value === "power" && ins.columns.input && ins.columns.input !== ins.columns.power) $("unit-input").value = "";
  }
}

export const kind = () => document.querySelector("input[name=kind]:checked").value;
export function setKind(k) { document.querySelector(`input[name=kind][value=${k}]`).checked = true; }

function preview(ins) {
  const pv = $("log-preview");
  pv.querySelectorAll("thead, tbody").forEach((e) => e.remove());
  const tr = pv.createTHead().insertRow();
  const th0 = document.createElement("th"); th0.scope = "col"; th0.textContent = "row"; tr.append(th0);
  for (const c of ins.headers) { const th = document.createElement("th"); th.scope = "col"; th.textContent = c; tr.append(th); }
  const body = pv.createTBody();
  ins.preview.forEach((r, i) => {
    const row = body.insertRow();
    row.insertCell().textContent = String(i + 1);
    for (const c of r) row.insertCell().textContent = c;
  });
}

/**
 * Inspects `text` and sets the mapping: the saved mapping when the file has the same headers
 * (a reload, or "Read log" after an edit), else the package's suggestion and its vehicle kind.
 */
export async function inspect(text, name, inspected = null) {
  const ins = inspected ?? (await run("inspectLog", [text]));
  live.inspection = ins;
  const same = saved.mapping && Array.isArray(saved.headers) && saved.headers.join("\u0000") === ins.headers.join("\u0000");
  const o = same ? saved.mapping : ins.suggested;
  fillColumns(ins.headers, same ? o.columns : ins.columns);
  setControls(o);
  setKind(same && saved.kind ? saved.kind : ins.kind);
  if (!same) applyKind(kind());
  saved.headers = ins.headers;
  const sep = ins.delimiter === "\t" ? "tab" : ins.delimiter ? `“${ins.delimiter}”` : null;
  $("log-inspection").textContent = `${name}: ${ins.format.toUpperCase()}${sep ? `, separated by ${sep}` : ""}` +
    `${ins.decimalComma ? ", decimal comma" : ""}, ${ins.rows} data rows, ${ins.headers.length} columns; ` +
    `${ins.kind === "electric" ? "electric vehicle (battery power)" : "road vehicle"}. ${ins.notes.join("; ")}.`;
  preview(ins);
  return ins;
}

/** Keeps the log file (memory and IndexedDB; a storage failure is said, never silent). */
export async function keepFile(slot, name, text) {
  if (slot === "log") { live.logText = text; saved.logName = name; } else { live.testText = text; saved.testName = name; }
  const ok = await putFile(slot, { name, text });
  if (!ok) {
    const w = $("store-warning");
    w.hidden = false;
    w.textContent = `${name} (${fixed(text.length / 1e6, 1)} MB) could not be stored in this browser: it stays in use until the page is reloaded.`;
  }
}

export async function storedFile(slot) { return getFile(slot); }

/** Reads the current log with the mapping; a failure keeps the previous log and results. */
export async function readCurrent() {
  if (!live.logText) { showError("log-error", new Error("No log loaded yet: choose a file or an example.")); return false; }
  const options = readerOptions();
  let log;
  try {
    log = await run("parseLog", [live.logText, options]);
  } catch (e) {
    showError("log-error", e);
    return false;
  }
  showError("log-error", null);
  saved.mapping = options;
  saved.kind = kind();
  store.save();
  live.log = log;
  const dur = log.t[log.t.length - 1] - log.t[0];
  const what = log.input.kind === "power" ? "battery power input" : `${log.input.kind} input`;
  $("log-summary").textContent = `${saved.logName}: ${log.t.length} samples over ${fixed(dur, 1)} s, ${what}` +
    `${log.alpha ? ", with slope" : ", no slope (flat)"}${log.power ? ", with measured battery power" : ""}` +
    (log.warnings?.length ? ` — notes: ${log.warnings.map(words).join("; ")}` : "");
  return true;
}

/** Reads a second (validation) log with the reader options its own inspection suggests, and the
 * user's resampling, trimming, merging and decimal-comma choices. */
export async function readTest(text) {
  const ins = await run("inspectLog", [text]);
  const o = readerOptions();
  const opts = { ...ins.suggested };
  for (const k of ["resampleHz", "trimStandstill", "mergeDuplicateTimes", "decimalComma", "currentSign", "elevationWindow"]) if (k in o) opts[k] = o[k];
  if (o.inputKind) opts.inputKind = o.inputKind;
  return run("parseLog", [text, opts]);
}
