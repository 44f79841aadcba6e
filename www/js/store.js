// The page's one store: `saved` (what the user entered or chose, kept in localStorage: mapping,
// kind, route table with its slope, limits, T_f, scenarios …), `live` (results of this session),
// and the files themselves in IndexedDB (any size; never silently dropped).
const KEY = "ecodrive.state.v2";

function load() {
  try { return JSON.parse(localStorage.getItem(KEY) ?? "{}") ?? {}; } catch { return {}; }
}

export const store = {
  saved: load(),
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

export async function getFile(slot) {
  try {
    const d = await db();
    return await new Promise((ok, fail) => {
      const r = d.transaction("files").objectStore("files").get(slot);
      r.onsuccess = () => ok(r.result ?? null); r.onerror = () => fail(r.error);
    });
  } catch { return null; }
}

export async function dropFile(slot) {
  try {
    const d = await db();
    d.transaction("files", "readwrite").objectStore("files").delete(slot);
  } catch { /* nothing stored */ }
}
