// The ecodrive page: a consumer of the npm package (through Web Workers), never a second
// implementation. Sections are modules (www/js/), sharing one store (www/js/store.js).
import { store, dropFile } from "./js/store.js";
import { $, run, showError, download, plain } from "./js/util.js";
import { buildColumnControls, inspect, keepFile, storedFile, readCurrent, readTest, setControls, setKind, kind, applyKind } from "./js/log.js";
import { doFit, cancelFit, renderTermChoices, clearFit, useGivenModel } from "./js/fit.js";
import { useTrip, setRouteFrom, syncRouteControls, routeSummary, renderSegments, addSegment, pageSegments, importRoute } from "./js/route.js";
import { engine, loopEngine, fitEngine } from "./js/util.js";
import { doPlan, replan, syncTf, clearPlan, runLoop, cancelLoop, LOOP_DELAY } from "./js/plan.js";
import { doSweep } from "./js/sweep.js";
import { keepScenario, renderScenarios, exportScenarios, clearScenarios } from "./js/scenarios.js";
import { sweepEngine } from "./js/util.js";

const { saved, live } = store;
const REAL_TRAIN = { file: "examples/bev_motives_road_027_expressway_2hz.csv", name: "real BEV log, expressway 027" };
const REAL_TEST = { file: "examples/bev_motives_dyno_udds_2hz.csv", name: "UDDS on the chassis dyno" };

const setValidation = (v) => { document.querySelector(`input[name=validation][value=${v}]`).checked = true; };

/** Makes case `c` the one whose route, limits and plant the built-in examples use. */
function useCase(c, force) {
  const switching = saved.caseId !== c.id || force;
  live.case = c;
  saved.caseId = c.id;
  if (!switching && saved.segments) return;
  setRouteFrom(c.route, `case ${c.id}`);
  saved.limits = { accelMax: c.accelMax, inputMin: c.inputLimits[0], inputMax: c.inputLimits[1] };
  saved.tf = null;
  syncRouteControls();
  store.save();
}

/** A new vehicle: what belonged to the previous one goes (fit, validation, plan, results). */
function newVehicle() {
  store.resetVehicle();
  clearFit();
  clearPlan();
  $("plan-status").textContent = ""; delete $("plan-status").dataset.status;
  $("tmin").textContent = "–"; $("tmin").dataset.value = "";
}

/** The pipeline after a log is read: fit (and validate) → route → T_min → plan → closed loop. */
async function pipeline() {
  renderTermChoices();
  $("road-structure").hidden = kind() === "electric";
  $("ev-options").hidden = kind() !== "electric";
  if (!(await doFit())) return false;
  if (saved.source === "upload" && saved.tripRoute && !live.trip) {
    // A reload: the saved route (segments, slope, stops) stays as it was; the trip gives the
    // recorded speed and energy beside the plan.
    try { live.trip = await run("tripFromLog", [live.log, {}]); } catch { live.trip = null; }
  }
  await doPlan();
  return true;
}

async function loadTruckExample(tf = null) {
  newVehicle();
  saved.source = "truck";
  useCase(live.cases.find((c) => c.id === "truckA"));
  if (tf) saved.tf = tf;
  const text = await (await fetch("examples/truck_log.csv")).text();
  await keepFile("log", "example truck log (case A)", text);
  saved.headers = null; saved.mapping = null;
  await inspect(text, saved.logName);
  setKind("road");
  applyKind("road");
  $("unit-radius").value = live.case.plant.radius;
  setValidation("none");
  if (!(await readCurrent())) return false;
  return pipeline();
}

async function loadRealExample() {
  const real = live.cases.find((c) => c.id === "carReal");
  const texts = await Promise.all([REAL_TRAIN, REAL_TEST].map(async (f) => (await fetch(f.file)).text()));
  newVehicle();
  saved.source = "real";
  useCase(real);
  await keepFile("log", REAL_TRAIN.name, texts[0]);
  saved.headers = null;
  await inspect(texts[0], REAL_TRAIN.name);
  setControls(real.logOptions.road);
  setKind("electric");
  if (!(await readCurrent())) return false;
  live.testText = texts[1]; saved.testName = REAL_TEST.name;
  live.testLog = await run("parseLog", [texts[1], real.logOptions.dyno]);
  setValidation("second");
  $("val-name").textContent = REAL_TEST.name;
  return pipeline();
}

/** A built-in case with its own model and no log (bus185: a bus route with traffic signals and
 * stops with dwell): planned at the recorded run's time, the recorded run beside the plan. */
async function loadBusExample(tf = null) {
  const bus = live.cases.find((c) => c.id === "bus185");
  if (!bus) return loadTruckExample();
  newVehicle();
  saved.source = "bus";
  useCase(bus);
  useGivenModel(bus);
  store.save();
  const recorded = bus.recorded?.t?.length ? bus.recorded.t[bus.recorded.t.length - 1] : null;
  saved.tf = tf ?? recorded;
  await doPlan();
  return true;
}

/** A log of the user's: inspected, mapped as the package suggests, read, fitted, planned on its
 * own trip, simulated on the fitted vehicle. */
async function takeLog(file) {
  const text = await file.text();
  let inspected;
  try { inspected = await run("inspectLog", [text]); } catch (e) { showError("log-error", e); return false; }
  await keepFile("log", file.name, text);
  const ins = await inspect(text, file.name, inspected);
  setValidation(ins.kind === "electric" ? "holdout" : "none");
  live.pendingUpload = true;
  // A file that cannot be read keeps the previous vehicle and its results (fix the mapping and
  // press Read log); one that can replaces them.
  if (!(await readCurrent())) return false;
  return adoptUpload();
}

/** The log just read is the user's new vehicle: the previous one's results go, its trip is the route. */
async function adoptUpload() {
  const log = live.log;
  newVehicle();
  live.log = log;
  live.pendingUpload = false;
  saved.source = "upload";
  saved.caseId = null;
  await dropFile("test");
  live.testText = null; saved.testName = null; $("val-name").textContent = "";
  if (!(await useTrip())) return false;
  return pipeline();
}

async function takeTestLog(file) {
  const text = await file.text();
  try {
    live.testLog = await readTest(text);
  } catch (e) { showError("fit-error", e); return false; }
  await keepFile("test", file.name, text);
  $("val-name").textContent = file.name;
  setValidation("second");
  return pipeline();
}

/** A route file (dropped or chosen): imported, drawn, then planned (when a model is fitted). */
async function takeRoute(file) {
  try { await importRoute(file); } catch (err) { showError("route-error", err); return false; }
  showError("route-error", null);
  saved.tf = null;
  await doPlan();
  return true;
}

// One step at a time: a file chosen while the previous one is still being fitted waits for it.
let chain = Promise.resolve();
const serial = (fn) => (...args) => (chain = chain.then(() => fn(...args)).catch((e) => showError("log-error", e)));

function wire() {
  const drop = $("drop");
  const take = serial(takeLog);
  $("log-file").addEventListener("change", (e) => e.target.files[0] && take(e.target.files[0]));
  drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => { e.preventDefault(); drop.classList.remove("over"); if (e.dataTransfer.files[0]) take(e.dataTransfer.files[0]); });
  $("use-example").addEventListener("click", serial(() => loadTruckExample()));
  $("use-real").addEventListener("click", serial(() => loadRealExample()));
  $("use-bus").addEventListener("click", serial(() => loadBusExample()));
  $("apply-mapping").addEventListener("click", serial(async () => {
    // Re-reads the current file with the mapping as it is now (the file is kept in memory).
    if (await readCurrent()) {
      if (live.pendingUpload) { await adoptUpload(); return; }
      if (saved.source === "upload" && !(await useTrip())) return;
      await pipeline();
    }
  }));
  const takeTest = serial(takeTestLog);
  $("val-file").addEventListener("change", (e) => e.target.files[0] && takeTest(e.target.files[0]));
  $("fit-run").addEventListener("click", serial(async () => (saved.source === "bus" ? loadBusExample(saved.tf) : pipeline())));
  $("fit-cancel").addEventListener("click", cancelFit);
  $("fit-grade").addEventListener("change", () => { saved.fitGrade = $("fit-grade").checked; store.save(); pipeline(); });
  for (const r of document.querySelectorAll("input[name=kind]")) r.addEventListener("change", () => { applyKind(kind()); saved.kind = kind(); store.save(); });
  $("add-segment").addEventListener("click", addSegment);
  $("segments-prev").addEventListener("click", () => pageSegments(-1));
  $("segments-next").addEventListener("click", () => pageSegments(1));
  $("use-trip").addEventListener("click", async () => { if (await useTrip()) await doPlan(); });
  $("apply-route").addEventListener("click", doPlan);
  $("plan-run").addEventListener("click", doPlan);
  $("slope-source").addEventListener("change", () => { saved.slopeSource = $("slope-source").value; store.save(); routeSummary(); });
  $("tf").addEventListener("change", (e) => { saved.tf = Number($("tf").value); syncTf(false); replan(e.timeStamp, 0); });
  $("tf-slider").addEventListener("input", (e) => { syncTf(true); replan(e.timeStamp, LOOP_DELAY); });
  for (const id of ["dist-mass", "dist-lag", "dist-slope"]) $(id).addEventListener("change", () => { store.save(); cancelLoop(); runLoop(); });
  $("sweep-run").addEventListener("click", doSweep);
  $("sweep-cancel").addEventListener("click", () => sweepEngine.cancel());
  const route = serial(takeRoute);
  const routeDrop = $("route-drop");
  $("route-file").addEventListener("change", (e) => e.target.files[0] && route(e.target.files[0]));
  routeDrop.addEventListener("dragover", (e) => { e.preventDefault(); routeDrop.classList.add("over"); });
  routeDrop.addEventListener("dragleave", () => routeDrop.classList.remove("over"));
  routeDrop.addEventListener("drop", (e) => { e.preventDefault(); routeDrop.classList.remove("over"); if (e.dataTransfer.files[0]) route(e.dataTransfer.files[0]); });
  $("engine-status-dismiss").addEventListener("click", () => { $("engine-status").hidden = true; });
  $("keep-scenario").addEventListener("click", keepScenario);
  $("export-scenarios").addEventListener("click", exportScenarios);
  $("clear-scenarios").addEventListener("click", clearScenarios);
  $("export-model").addEventListener("click", () => live.fit && download("model.json", plain({ model: live.fit.model, fit: live.fit }), "application/json"));
  $("export-plan-json").addEventListener("click", () => live.plan && download("plan.json", plain(live.plan), "application/json"));
  $("export-plan-csv").addEventListener("click", () => {
    const p = live.plan;
    if (!p || p.status === "infeasible") return;
    const lines = ["x_m,t_s,v_mps,vdot_mps2,u,power_W"];
    for (let i = 0; i < p.x.length; i++) {
      const seg = i < p.v.length;
      lines.push([p.x[i], p.t[i], seg ? p.v[i] : "", seg ? p.vdot[i] : "", seg ? p.u[i] : "", seg ? p.power[i] : ""].join(","));
    }
    download("plan.csv", lines.join("\n") + "\n", "text/csv");
  });
}

function restoreControls() {
  if (saved.slowdowns) $("slowdowns").value = saved.slowdowns;
  if (saved.structure === "manual") document.querySelector("input[name=structure][value=manual]").checked = true;
  $("fit-lag").value = String(saved.inputLag ?? "auto");
  $("fit-grade").checked = saved.fitGrade ?? false;
  if (saved.spacing) $("spacing").value = saved.spacing;
  if (saved.ev) { $("ev-mass-min").value = saved.ev.massMin; $("ev-mass-max").value = saved.ev.massMax; $("ev-eta-min").value = saved.ev.eta; }
  const d = saved.disturbance;
  if (d) { $("dist-mass").value = d.massFactor; $("dist-lag").value = d.extraMotorLag; $("dist-slope").checked = !!d.unknownSlope; }
  if (saved.validation) setValidation(saved.validation);
  $("val-name").textContent = saved.testName ?? "";
  syncRouteControls();
  renderScenarios();
}

async function restoreUpload() {
  const f = await storedFile("log");
  if (!f) return false;
  live.logText = f.text; saved.logName = f.name;
  const validation = saved.validation, tf = saved.tf;
  await inspect(f.text, f.name);
  setValidation(validation ?? "none");
  if (saved.validation === "second") {
    const t = await storedFile("test");
    if (t) { live.testText = t.text; saved.testName = t.name; live.testLog = await readTest(t.text).catch(() => null); }
  }
  if (!(await readCurrent())) return false;
  saved.tf = tf;
  return pipeline();
}

/** What the store dropped on load (another version's state, an unreadable file), in words. */
function showNotices() {
  if (!store.notices.length) return;
  const w = $("store-warning");
  w.hidden = false;
  w.textContent = store.notices.join(" ");
  w.dataset.notices = String(store.notices.length);
}

// Hooks for the e2e tests (nothing here is needed by the page itself): end a worker as a crash
// would, and read the plan and route being shown.
window.__ecoDebug = {
  crashWorker: (how = "close", which = "plan") => ({ plan: engine, loop: loopEngine, fit: fitEngine }[which]).crash(how),
  // The wasm memory [bytes] of each worker that has started (a wasm memory only grows: its
  // size is the instance's peak), answered when the worker is free.
  wasmMemory: async () => Object.fromEntries(await Promise.all(Object.entries({ plan: engine, loop: loopEngine, fit: fitEngine, sweep: sweepEngine })
    .filter(([, e]) => e.worker).map(async ([k, e]) => [k, await e.call("__memory", [])]))),
  state: () => JSON.parse(plain({ plan: live.plan, route: live.route && { x: live.route.x, stops: live.route.stops ?? [], signals: live.route.signals ?? [] } })),
};

async function main() {
  showNotices();
  buildColumnControls();
  wire();
  $("version").textContent = await run("version", []);
  live.cases = await run("cases", []);
  live.case = live.cases.find((c) => c.id === (saved.caseId ?? "truckA")) ?? live.cases[0];
  if (!saved.segments) { setRouteFrom(live.case.route, `case ${live.case.id}`); saved.caseId = live.case.id; }
  saved.limits ??= { accelMax: live.case.accelMax, inputMin: live.case.inputLimits[0], inputMax: live.case.inputLimits[1] };
  restoreControls();
  renderSegments();
  $("use-bus").hidden = !live.cases.some((c) => c.id === "bus185");
  if (saved.source === "real") await loadRealExample();
  else if (saved.source === "bus" && live.cases.some((c) => c.id === "bus185")) await loadBusExample(saved.tf);
  else if (saved.source === "upload" && (await restoreUpload())) { /* restored */ }
  else {
    // The truck example on a first visit or after another source; its saved route, limits and
    // T_f on a reload.
    const tf = saved.source === "truck" ? saved.tf : null;
    if (saved.source !== "truck") saved.caseId = null;
    await loadTruckExample(tf);
  }
  showNotices();
  document.body.dataset.ready = "1";
}

main().catch((e) => { showError("log-error", e); document.body.dataset.ready = "error"; });
