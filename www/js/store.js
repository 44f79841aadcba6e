// The page's one store: `saved` (what the user entered or chose, kept in localStorage: mapping,
// kind, route table with its slope, limits, T_f, scenarios …), `live` (results of this session),
// and the files themselves in IndexedDB (any size; never silently dropped).
//
// The saved state carries `version`; a state from another version, or one whose fields are not
// what this page reads (an older page's, or damaged), is dropped with a notice (`store.notice`,
// shown in #store-warning) instead of breaking the page. So are the keys of older versions.
const KEY = "ecodrive.state.v2";
export const STATE_VERSION = 2;
const OLD_KEYS = ["ecodrive.state.v1", "ecodrive.state"];

const num = (x) => typeof x === "number" && Number.isFinite(x);
const optNum = (x) => x === null || x === undefined || num(x);
const arrayOf = (x, ok) => Array.isArray(x) && x.every(ok);
const obj = (x) => x !== null && typeof x === "object" && !Array.isArray(x);
const oneOf = (...vals) => (x) => x === undefined || x === null || vals.includes(x);
const str = (x) => x === undefined || x === null || typeof x === "string";

// What each saved field must be for the page to use it (absent is always fine).
const FIELDS = {
  version: (x) => x === STATE_VERSION,
  source: oneOf("truck", "real", "upload", "bus"),
  caseId: str, routeName: str, logName: str, testName: str, stops: str, slowdowns: str,
  kind: oneOf("road", "electric"), structure: oneOf("auto", "manual"), validation: oneOf("none", "holdout", "second"),
  slopeSource: oneOf("file", "flat"),
  tf: optNum, spacing: optNum,
  segments: (x) => arrayOf(x, (s) => obj(s) && num(s.from) && num(s.to) && num(s.kmh)),
  slope: (x) => arrayOf(x, (p) => Array.isArray(p) && p.length === 2 && num(p[0]) && num(p[1])),
  limits: (x) => obj(x) && num(x.accelMax) && num(x.inputMin) && num(x.inputMax),
  scenarios: (x) => arrayOf(x, (r) => obj(r) && typeof r.name === "string" && num(r.finalTime)),
  headers: (x) => arrayOf(x, (h) => typeof h === "string"),
  terms: (x) => arrayOf(x, (h) => typeof h === "string"),
  mapping: (x) => obj(x) && obj(x.columns),
  disturbance: (x) => obj(x) && num(x.massFactor) && num(x.extraMotorLag),
  ev: (x) => obj(x) && num(x.massMin) && num(x.massMax) && num(x.eta),
  trip: (x) => obj(x) && num(x.movingTime) && num(x.duration),
  tripRoute: (x) => typeof x === "boolean", inputLag: (x) => typeof x === "boolean" || x === "auto", fitGrade: (x) => typeof x === "boolean",
  model: obj,
  signals: (x) => arrayOf(x, (g) => obj(g) && num(g.x) && num(g.cycle) && num(g.greenStart) && num(g.greenDuration)),
  stopDetails: (x) => arrayOf(x, (d) => obj(d) && num(d.x) && num(d.dwell)),
  geometry: (x) => obj(x) && ["x", "lat", "lon"].every((k) => arrayOf(x[k], num)) && x.x.length >= 2 &&
    x.lat.length === x.x.length && x.lon.length === x.x.length && (x.elevation === null || arrayOf(x.elevation, num)),
  routeWarnings: (x) => arrayOf(x, (w) => obj(w) && typeof w.message === "string"),
};

/** Why `o` cannot be this page's saved state (null: it can). */
export function stateProblem(o) {
  if (!obj(o)) return "it is not an object";
  if ("version" in o && o.version !== STATE_VERSION) return `it was written by version ${JSON.stringify(o.version)} of the page, this is version ${STATE_VERSION}`;
  for (const [k, ok] of Object.entries(FIELDS)) {
    if (o[k] !== undefined && o[k] !== null && !ok(o[k])) return `its field “${k}” is not what this version reads`;
  }
  return null;
}

const notices = [];
function load() {
  for (const k of OLD_KEYS) {
    try {
      if (localStorage.getItem(k) !== null) {
        localStorage.removeItem(k);
        notices.push("Settings saved by an older version of this page were found and dropped; this version starts from its defaults.");
      }
    } catch { /* storage unavailable */ }
  }
  let raw;
  try { raw = localStorage.getItem(KEY); } catch { return { version: STATE_VERSION }; }
  if (raw === null) return { version: STATE_VERSION };
  let o, why;
  try { o = JSON.parse(raw); why = stateProblem(o); } catch { why = "it is not readable JSON"; }
  if (why) {
    try { localStorage.removeItem(KEY); } catch { /* nothing to remove */ }
    notices.push(`The settings saved in this browser could not be used (${why}), so they were dropped and the page starts from its defaults; files you loaded before are not used.`);
    return { version: STATE_VERSION };
  }
  o.version = STATE_VERSION;
  return o;
}

export const store = {
  saved: load(),
  /** What was dropped on load, in words (shown in #store-warning). */
  notices,
  live: {
    cases: [], case: null, inspection: null, logText: null, testText: null,
    log: null, testLog: null, fit: null, evFit: null, validation: null, trip: null,
    route: null, routeKey: null, routeRev: 0, tmin: null, tminEnergy: null, plan: null, trace: null,
    controller: null, controllerModel: null, controllerKey: null,
  },
  /** Saves `saved` now; returns false (and says so in #store-warning) when the browser refuses. */
  save() {
    try { localStorage.setItem(KEY, JSON.stringify(this.saved)); return true; } catch (e) {
      const w = document.getElementById("store-warning");
      if (w) { w.hidden = false; w.textContent = `Your settings could not be stored in this browser (${e.name}); they will be lost on reload.`; }
      return false;
    }
  },
  saveSoon() { clearTimeout(this.timer); this.timer = setTimeout(() => this.save(), 400); },
  /** Forgets what belonged to the previous vehicle (a new log was loaded). */
  resetVehicle() {
    Object.assign(this.live, { log: null, testLog: null, fit: null, evFit: null, validation: null, trip: null,
      tmin: null, tminEnergy: null, plan: null, trace: null, controller: null, controllerModel: null });
    this.saved.tf = null;
  },
};

// ---------------------------------------------------------------- files in IndexedDB
const DB = "ecodrive-files";
function db() {
  return new Promise((ok, fail) => {
    const r = indexedDB.open(DB, 1);
    r.onupgradeneeded = () => r.result.createObjectStore("files");
    r.onsuccess = () => ok(r.result);
    r.onerror = () => fail(r.error);
  });
}

/** Keeps `{name, text}` under `slot` ("log", "test"); resolves false when storage fails. */
export async function putFile(slot, file) {
  try {
    const d = await db();
    await new Promise((ok, fail) => {
      const tx = d.transaction("files", "readwrite");
      tx.objectStore("files").put(file, slot);
      tx.oncomplete = ok; tx.onerror = () => fail(tx.error);
    });
    return true;
  } catch { return false; }
}

/** The file kept under `slot`, or null; a record that is not {name, text} strings (another
 * version's) is dropped with a notice. */
export async function getFile(slot) {
  let f;
  try {
    const d = await db();
    f = await new Promise((ok, fail) => {
      const r = d.transaction("files").objectStore("files").get(slot);
      r.onsuccess = () => ok(r.result ?? null); r.onerror = () => fail(r.error);
    });
  } catch { return null; }
  if (f === null || (obj(f) && typeof f.name === "string" && typeof f.text === "string")) return f;
  await dropFile(slot);
  notices.push(`The ${slot === "log" ? "driving log" : "validation log"} kept in this browser was stored by another version of the page and could not be read; it was dropped: load it again.`);
  return null;
}

export async function dropFile(slot) {
  try {
    const d = await db();
    d.transaction("files", "readwrite").objectStore("files").delete(slot);
  } catch { /* nothing stored */ }
}
