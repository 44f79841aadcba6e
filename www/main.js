// The ecodrive page: a consumer of the npm package (through a Web Worker), never a second
// implementation. State the user entered is kept in localStorage, so a reload loses nothing.
import { Engine, Latest } from "./worker-client.js";
import { lineChart, clearChart, staleChart } from "./charts.js";
import { loadState, saveState } from "./state.js";

const $ = (id) => document.getElementById(id);
const engine = new Engine();
const KMH = 3.6;
const TERMS_FORCE = ["u", "1", "v", "v2", "alpha", "alpha2"];
const TERMS_POWER = ["u/v", "1", "v", "v2", "alpha", "alpha2"];

const st = loadState();
// State saved before the spatial planner held the old defaults, not the user's choices: the
// 50 m grid (the temporal planner was too slow on 10 m) and the four slowdowns of the paper.
if ((st.rev ?? 1) < 2) {
  if (st.spacing === 50) delete st.spacing;
  if (st.slowdowns === "0, 2.56, 7.7, 12.8") delete st.slowdowns;
  st.rev = 2;
}
let saveTimer = 0;
/** Saves soon, once for a burst of changes (a slider drag saves once, not per step). */
function saveSoon() { clearTimeout(saveTimer); saveTimer = setTimeout(() => saveState(st), 400); }
// mode: "truck" (the built-in truck case or an uploaded log, fitted with fitModel) or "real"
// (the shipped BEV logs, fitted with the EV preset and validated on a second log).
const live = { mode: "truck", cases: [], testLog: null, evFit: null, validation: null, case: null, log: null, header: [], rows: [], fit: null, route: null, tmin: null, plan: null, trace: null, controller: null };
let busyCount = 0;

function busy(on) {
  busyCount += on ? 1 : -1;
  $("busy").hidden = busyCount <= 0;
}

async function run(op, args, onProgress) {
  busy(true);
  try { return await engine.call(op, args, onProgress); } finally { busy(false); }
}

function showError(id, err) {
  const el = $(id);
  if (!err) { el.hidden = true; el.textContent = ""; return; }
  el.hidden = false;
  el.textContent = err.code ? `${err.message} [${err.code}]` : String(err.message ?? err);
}

const fmt = (x, d = 3) => (x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toPrecision(d));
const fixed = (x, d = 1) => (x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toFixed(d));

// ---------------------------------------------------------------- log
function splitCsvLine(line) { return line.split(",").map((s) => s.trim().replace(/^"|"$/g, "")); }

function guess(header, names) {
  const low = header.map((h) => h.toLowerCase());
  for (const n of names) { const i = low.indexOf(n); if (i >= 0) return header[i]; }
  for (const n of names) { const i = low.findIndex((h) => h.startsWith(n)); if (i >= 0) return header[i]; }
  return "";
}

function fillSelect(sel, header, value, allowNone) {
  sel.innerHTML = "";
  if (allowNone) sel.append(new Option("(none)", ""));
  for (const h of header) sel.append(new Option(h, h));
  sel.value = value ?? "";
}

function readHeader(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.trim() !== "");
  live.header = lines.length ? splitCsvLine(lines[0]) : [];
  live.rows = lines.slice(1, 9).map(splitCsvLine);
  const h = live.header;
  // A mapping is kept across reloads for the same header; a file with another header is
  // mapped afresh from its names and unit suffixes.
  const same = Array.isArray(st.header) && st.header.join(",") === h.join(",");
  const m = same ? st.mapping ?? {} : {};
  st.header = h;
  const inHeader = (c) => (c && h.includes(c) ? c : "");
  fillSelect($("col-time"), h, inHeader(m.time) || guess(h, ["t", "t_s", "time", "time_s", "time_ms"]));
  fillSelect($("col-speed"), h, inHeader(m.speed) || guess(h, ["v", "v_mps", "speed", "speed_kmh", "speed_mps"]));
  fillSelect($("col-input"), h, inHeader(m.input) || guess(h, ["u", "torque", "force", "power", "input"]));
  fillSelect($("col-alpha"), h, inHeader(m.alpha) || guess(h, ["alpha", "slope", "grade"]), true);
  fillSelect($("col-power"), h, inHeader(m.power) || guess(h, ["power", "power_w", "batt_power_w"]), true);
  const sp = $("col-speed").value.toLowerCase();
  if (!m.speedUnit) $("unit-speed").value = sp.endsWith("kmh") || sp.endsWith("kph") ? "km/h" : sp.endsWith("mph") ? "mph" : "m/s";
  if (!m.timeUnit) $("unit-time").value = $("col-time").value.toLowerCase().endsWith("ms") ? "ms" : "s";
  if (!m.inputKind) {
    const inp = $("col-input").value.toLowerCase();
    $("unit-input").value = inp.startsWith("power") || inp.endsWith("_w") || inp.endsWith("_kw") ? "power" : inp.startsWith("force") ? "force" : "torque";
  }
  if (!m.slopeUnit) {
    const a = $("col-alpha").value.toLowerCase();
    $("unit-slope").value = a.endsWith("_pct") || a.endsWith("_percent") ? "percent" : a.endsWith("_deg") ? "deg" : "rad";
  }
  const pv = $("log-preview");
  pv.innerHTML = "";
  const tr = pv.createTHead().insertRow();
  for (const c of h) { const th = document.createElement("th"); th.textContent = c; tr.append(th); }
  const body = pv.createTBody();
  for (const r of live.rows) { const row = body.insertRow(); for (const c of r) row.insertCell().textContent = c; }
}

function logOptions() {
  const kind = $("unit-input").value;
  const m = {
    time: $("col-time").value, speed: $("col-speed").value, input: $("col-input").value,
    alpha: $("col-alpha").value, power: $("col-power").value,
    timeUnit: $("unit-time").value, speedUnit: $("unit-speed").value, inputKind: kind,
    radius: Number($("unit-radius").value), slopeUnit: $("unit-slope").value,
  };
  st.mapping = m;
  const columns = { time: m.time, speed: m.speed, input: m.input };
  if (m.alpha) columns.alpha = m.alpha;
  if (m.power) columns.power = m.power;
  return {
    columns, timeUnit: m.timeUnit, speedUnit: m.speedUnit, slopeUnit: m.slopeUnit,
    inputKind: kind === "torque" ? { kind, radius: m.radius } : { kind },
  };
}

function restoreMapping() {
  const m = st.mapping;
  if (!m) return;
  if (m.timeUnit) $("unit-time").value = m.timeUnit;
  if (m.speedUnit) $("unit-speed").value = m.speedUnit;
  if (m.inputKind) $("unit-input").value = m.inputKind;
  if (m.radius) $("unit-radius").value = m.radius;
  if (m.slopeUnit) $("unit-slope").value = m.slopeUnit;
}

async function readLog(text, name) {
  // A failed read keeps the previous log and every result derived from it.
  readHeader(text);
  let log;
  try {
    log = await run("parseLog", [text, logOptions()]);
  } catch (e) {
    showError("log-error", e);
    return false;
  }
  showError("log-error", null);
  live.log = log;
  st.logText = text.length < 1_500_000 ? text : null;
  st.logName = name;
  saveState(st);
  const dur = log.t[log.t.length - 1] - log.t[0];
  $("log-summary").textContent = `${name}: ${log.t.length} samples over ${fixed(dur, 1)} s` +
    (log.warnings?.length ? ` — warnings: ${log.warnings.join("; ")}` : "");
  renderTermChoices();
  return true;
}

function renderTermChoices() {
  const power = live.log?.input?.kind === "power";
  const terms = power ? TERMS_POWER : TERMS_FORCE;
  const chosen = new Set(st.terms ?? terms);
  const box = $("terms");
  box.innerHTML = "";
  for (const t of terms) {
    const l = document.createElement("label");
    const c = document.createElement("input");
    c.type = "checkbox"; c.value = t; c.checked = chosen.has(t); c.className = "term";
    l.append(c, ` ${t}`);
    box.append(l);
  }
}

// ---------------------------------------------------------------- fit
function fitSpec() {
  const manual = document.querySelector("input[name=structure]:checked").value === "manual";
  const spec = { inputLag: $("fit-lag").checked };
  if (manual) {
    spec.terms = [...document.querySelectorAll("input.term:checked")].map((c) => c.value);
    st.terms = spec.terms;
  }
  st.structure = manual ? "manual" : "auto";
  st.inputLag = spec.inputLag;
  return spec;
}

async function doFit() {
  if (!live.log) return false;
  let fit;
  try {
    fit = await run("fitModel", [live.log, fitSpec()]);
  } catch (e) {
    showError("fit-error", e);
    return false;
  }
  showError("fit-error", null);
  live.fit = fit;
  saveState(st);
  renderFit();
  return true;
}

function renderFit() {
  const f = live.fit;
  const tb = $("theta-table");
  tb.innerHTML = "";
  const head = tb.createTHead().insertRow();
  for (const h of ["term", "θ̂", "std. error", "95 % interval", "rel. std. error"]) {
    const th = document.createElement("th"); th.textContent = h; head.append(th);
  }
  const body = tb.createTBody();
  f.terms.forEach((t, i) => {
    const r = body.insertRow();
    r.dataset.term = t;
    r.insertCell().textContent = t;
    r.insertCell().textContent = fmt(f.theta[i], 6);
    r.insertCell().textContent = fmt(f.stderr[i], 3);
    r.insertCell().textContent = `[${fmt(f.ci95[i][0], 5)}, ${fmt(f.ci95[i][1], 5)}]`;
    r.insertCell().textContent = `${fixed(100 * Math.abs(f.stderr[i] / f.theta[i]), 3)} %`;
  });
  if (f.inputLag) {
    const r = body.insertRow();
    r.dataset.term = "lag";
    r.insertCell().textContent = "input lag T [s]";
    r.insertCell().textContent = fmt(f.inputLag.value, 4);
    r.insertCell().textContent = fmt(f.inputLag.stderr, 3);
    r.insertCell().textContent = "";
    r.insertCell().textContent = "";
  }
  const dropped = (f.dropped ?? []).map((d) => `${d.term} (${d.reason})`).join("; ");
  $("fit-summary").textContent = `fit ${fixed(f.fitPercent, 2)} %, RMSE ${fmt(f.rmse, 3)} m/s, ` +
    `AIC ${fixed(f.aic, 1)}, ${f.samplesUsed} samples, ${f.iterations} iterations (${f.status})` +
    (dropped ? ` — dropped: ${dropped}` : "");
  const t = live.log.t;
  lineChart($("chart-fit"), "Speed: measured and simulated by the fitted model", "t [s]",
    [Array.from(t), Array.from(live.log.v), Array.from(f.simulated)],
    [{ label: "measured v [m/s]", stroke: "#9aa5b1" }, { label: "simulated v̂ [m/s]", stroke: "#0b6e4f" }]);
}

// ---------------------------------------------------------------- real BEV logs (EV preset)
// Training and validation logs of the second built-in example (copies of data/logs/, see
// www/examples/README.md), read with the carReal case's reader options.
const REAL_TRAIN = { file: "examples/bev_motives_road_027_expressway_2hz.csv", name: "real BEV log, expressway 027", kind: "road" };
const REAL_TEST = { file: "examples/bev_motives_dyno_udds_2hz.csv", name: "UDDS on the chassis dyno", kind: "dyno" };

async function loadRealExample() {
  const real = live.cases.find((c) => c.id === "carReal");
  let texts;
  try {
    texts = await Promise.all([REAL_TRAIN, REAL_TEST].map(async (f) => (await fetch(f.file)).text()));
  } catch (e) {
    showError("log-error", e);
    return false;
  }
  readHeader(texts[0]);
  // The real-log options compute battery power from V·I; the mapping shows the nearest column.
  if (live.header.includes("batt_power_W")) { $("col-input").value = "batt_power_W"; $("unit-input").value = "power"; }
  let log, test;
  try {
    log = await run("parseLog", [texts[0], real.logOptions[REAL_TRAIN.kind]]);
    test = await run("parseLog", [texts[1], real.logOptions[REAL_TEST.kind]]);
  } catch (e) {
    showError("log-error", e);
    return false;
  }
  showError("log-error", null);
  live.mode = "real";
  st.example = "real";
  live.log = log;
  live.testLog = test;
  st.logText = texts[0];
  st.logName = REAL_TRAIN.name;
  useCase(real);
  const dur = log.t[log.t.length - 1] - log.t[0];
  $("log-summary").textContent = `${REAL_TRAIN.name}: ${log.t.length} samples over ${fixed(dur, 1)} s, battery power from V·I, slope from elevation` +
    ` (validation log: ${REAL_TEST.name}, ${test.t.length} samples)` + (log.warnings?.length ? ` — warnings: ${log.warnings.join("; ")}` : "");
  renderTermChoices();
  saveState(st);
  return true;
}

async function doFitEv() {
  let fit, val;
  try {
    // The grade check (EvPresetOptions.fitGrade) reports physics.gradeShare.
    const preset = $("fit-grade").checked ? { ...live.case.evPreset, fitGrade: true } : live.case.evPreset;
    fit = await run("fitEv", [live.log, preset]);
    // Differentiate the test log's speed as the model was fitted (EvFit.derivativeWindow).
    val = await run("validateModel", [fit.model, live.testLog, { derivativeWindow: fit.derivativeWindow }]);
  } catch (e) {
    showError("fit-error", e);
    return false;
  }
  showError("fit-error", null);
  live.evFit = fit;
  live.validation = val;
  // The θ table shows the PEM report; planning uses the power-refined model.
  live.fit = { ...fit.report, model: fit.model };
  renderFit();
  renderEv();
  return true;
}

const signed = (x, d) => (x === null || x === undefined || Number.isNaN(x) ? "–" : `${x >= 0 ? "+" : ""}${Number(x).toFixed(d)}`);

function renderEv() {
  const f = live.evFit, p = f.physics, v = live.validation, e = v.energy;
  $("ev-results").hidden = false;
  $("ev-summary").textContent = `Fitted on ${REAL_TRAIN.name} with the EV preset (battery power split into drive and regeneration, ` +
    `auxiliaries, road load A + B v + C v²; m_eq within ±20 % of 1.9 t, η ≥ 0.7). ${p.assumption}. ` +
    `Auxiliary power: ${f.auxPowerSource}. Power fit RMS ${fixed(f.powerFit?.rmse ?? NaN, 0)} W, v̇ window ±${fixed(f.derivativeWindow, 2)} s.`;
  const dl = $("ev-physics");
  dl.innerHTML = "";
  dl.append(
    kpi("equivalent mass m_eq", `${fixed(p.equivalentMass, 0)} kg`, "ev-mass"),
    kpi("road load A", `${fixed(p.roadLoadA, 1)} N`, "ev-road-a"),
    kpi("road load B", `${fixed(p.roadLoadB, 2)} N/(m/s)`, "ev-road-b"),
    kpi("road load C", `${fixed(p.roadLoadC, 3)} N/(m/s)²`, "ev-road-c"),
    kpi("drive efficiency η_d", fixed(p.driveEfficiency, 3), "ev-drive"),
    kpi("regen efficiency η_r", fixed(p.regenEfficiency, 3), "ev-regen"),
    kpi("auxiliary power", `${fixed(p.auxPower, 0)} W`, "ev-aux"),
    kpi("regen blend-out speed", `${fixed(p.regenFadeSpeed, 2)} m/s`, "ev-fade"),
    kpi("rolling coefficient c_r", fixed(p.rollingCoefficient, 4), "ev-cr"),
  );
  if (p.gradeShare !== null && p.gradeShare !== undefined) {
    dl.append(kpi("grade share the motion supports", fixed(p.gradeShare, 2), "ev-grade-share"));
  }
  const a = v.residualAutocorrelation, c = v.inputCrossCorrelation;
  $("ev-validation-summary").textContent = `The model fitted on ${REAL_TRAIN.name}, simulated on ${REAL_TEST.name} ` +
    `(${v.samplesUsed} samples in ${v.segments} runs): residual autocorrelation ${a.outside} of ${a.lags.length} lags outside ±${fixed(a.band, 3)}, ` +
    `input–residual cross-correlation ${c.outside} of ${c.lags.length}.`;
  const vl = $("ev-validation");
  vl.innerHTML = "";
  vl.append(
    kpi("speed fit", `${fixed(v.fitPercent, 1)} %`, "ev-val-fit"),
    kpi("predicted energy", `${fixed(e.predictedKwh, 3)} kWh`, "ev-val-predicted"),
    kpi("measured energy", `${fixed(e.measuredKwh, 3)} kWh`, "ev-val-measured"),
    kpi("energy error", `${signed(e.errorPercent, 2)} %`, "ev-val-error"),
    kpi("speed RMSE", `${fixed(v.rmse, 2)} m/s`, "ev-val-rmse"),
    kpi("residuals white", a.passes ? "yes" : "no", "ev-val-white"),
  );
  const t = live.testLog.t;
  lineChart($("chart-validation"), `Validation on ${REAL_TEST.name}: measured and simulated speed`, "t [s]",
    [Array.from(t), Array.from(live.testLog.v), Array.from(v.simulated)],
    [{ label: "measured v [m/s]", stroke: "#9aa5b1" }, { label: "simulated v̂ [m/s]", stroke: "#b5477d" }]);
}

/** Makes `c` the case whose plant, route and limits are planned on; a different case than the
 * last one replaces the route table, the limits and T_f with its own. */
function useCase(c) {
  const switching = (st.caseId ?? "truckA") !== c.id;
  live.case = c;
  live.baseRoute = c.route;
  st.caseId = c.id;
  if (!switching && st.segments) return;
  st.segments = segmentsFromRoute(c.route);
  st.limits = { accelMax: c.accelMax, inputMin: c.inputLimits[0], inputMax: c.inputLimits[1] };
  st.tf = null;
  st.stops = "";
  $("stops").value = "";
  st.slopeSource = "file";
  $("slope-source").value = "file";
  $("accel-max").value = st.limits.accelMax; $("input-min").value = st.limits.inputMin; $("input-max").value = st.limits.inputMax;
  renderSegments();
  saveState(st);
}

// ---------------------------------------------------------------- route
function segmentsFromRoute(route) {
  // Piecewise-constant limits → rows (from, to, km/h): a new row wherever the limit changes.
  const x = route.x, lim = route.speedLimit, segs = [];
  let from = x[0], cur = lim[0];
  for (let i = 1; i < x.length; i++) {
    if (lim[i] !== cur || i === x.length - 1) {
      segs.push({ from, to: x[i], kmh: Math.round(cur * KMH * 100) / 100 });
      from = x[i]; cur = lim[i];
    }
  }
  return segs;
}

function renderSegments() {
  const tb = $("limits-table").tBodies[0];
  tb.innerHTML = "";
  st.segments.forEach((s, i) => {
    const r = tb.insertRow();
    for (const k of ["from", "to", "kmh"]) {
      const inp = document.createElement("input");
      inp.type = "number"; inp.step = "any"; inp.value = s[k]; inp.dataset.k = k; inp.dataset.i = i;
      inp.setAttribute("aria-label", `segment ${i + 1} ${k}`);
      inp.addEventListener("change", () => { st.segments[i][k] = Number(inp.value); saveState(st); });
      r.insertCell().append(inp);
    }
    const del = document.createElement("button");
    del.type = "button"; del.textContent = "remove";
    del.addEventListener("click", () => { st.segments.splice(i, 1); renderSegments(); saveState(st); });
    r.insertCell().append(del);
  });
}

function slopePoints() {
  if (st.slopeSource === "flat" || !live.baseRoute) return null;
  const r = live.baseRoute;
  return Array.from(r.x, (x, i) => [x, r.slope[i]]);
}

/** The stops field as positions [m]; throws naming the entry that is not a number. */
function parseStops(text) {
  const out = [];
  for (const tok of text.split(/[,;\s]+/).filter((t) => t !== "")) {
    const x = Number(tok);
    if (!Number.isFinite(x)) throw new Error(`stops: "${tok}" is not a position in m (give numbers separated by commas)`);
    out.push(x);
  }
  return out;
}

async function buildRoute() {
  const doc = { segments: st.segments.map((s) => ({ from: s.from, to: s.to, limitKmh: s.kmh })) };
  const slope = slopePoints();
  if (slope) doc.slope = slope;
  st.stops = $("stops").value;
  saveState(st);
  try {
    const stops = parseStops(st.stops);
    if (stops.length) doc.stops = stops;
  } catch (e) {
    showError("route-error", e);
    return false;
  }
  let route;
  try {
    route = await run("parseRoute", [JSON.stringify(doc), { format: "json" }]);
  } catch (e) {
    showError("route-error", e);
    return false;
  }
  // The route's revision names its grid (with the spacing): a warm start is only taken from a
  // plan of the same revision.
  const key = JSON.stringify(doc);
  if (key !== live.routeKey) { live.routeKey = key; live.routeRev = (live.routeRev ?? 0) + 1; }
  live.route = route;
  showError("route-error", null);
  return true;
}

function limits() {
  st.limits = { accelMax: Number($("accel-max").value), inputMin: Number($("input-min").value), inputMax: Number($("input-max").value) };
  saveSoon();
  return { ...st.limits };
}

/** Grid spacing [m] of every plan: the field's value (the library rejects one that is not a
 * number > 0), or the library's default of 10 m when the field is empty. */
const DEFAULT_SPACING = 10;
function spacing() {
  const raw = $("spacing").value.trim();
  st.spacing = raw === "" ? null : Number(raw);
  return st.spacing ?? DEFAULT_SPACING;
}

// ---------------------------------------------------------------- plan + closed loop
// Three workers: `engine` (reading, fitting, planning: the slider's re-plans never wait behind
// a simulation or a sweep), `loopEngine` (controller design and closed loop) and `sweepEngine`
// (cancelled by terminating it).
const loopEngine = new Engine();
const sweepEngine = new Engine();

async function runOn(eng, op, args, onProgress) {
  busy(true);
  try { return await eng.call(op, args, onProgress); } finally { busy(false); }
}

// The plan on the page always answers the newest request (slider, T_f field, Plan button); the
// last solved plan's node speeds warm-start the next one on the same grid.
const warm = { key: null, nodeSpeed: null };
const gridKey = () => `${live.routeRev}|${spacing()}`;
const planner = new Latest(
  async (req) => {
    const plan = await run("planSpeed", req.args);
    if (!req.warm || (plan.status !== "numericalError" && plan.status !== "iterationLimit")) return { plan, req };
    // A warm start that did not converge: once more from the solver's own start.
    const [route, model, { warmStart, ...cold }] = req.args;
    return { plan: await run("planSpeed", [route, model, cold]), req: { ...req, warm: false, retried: plan.status } };
  },
  ({ plan, req }) => {
    if (plan.nodeSpeed && (plan.status === "optimal" || plan.status === "iterationLimit")) {
      warm.key = req.key; warm.nodeSpeed = plan.nodeSpeed;
    }
  });
const looper = new Latest((args) => runOn(loopEngine, "simulate", args));
/** Milliseconds without slider input before the closed loop is simulated (it takes several
 * plans' time, so it does not run while the slider moves). */
const LOOP_DELAY = 300;

async function doMinTime() {
  const mt = await run("minimumTime", [live.route, live.fit.model, limits(), spacing()]);
  live.tmin = mt.time;
  live.tminEnergy = mt.plan?.energy ?? null;
  const out = $("tmin");
  out.textContent = fixed(mt.time, 1);
  out.dataset.value = String(mt.time);
  return mt;
}

function syncTf(fromSlider) {
  if (!live.tmin) return;
  const slider = $("tf-slider");
  if (fromSlider) {
    st.tf = live.tmin * (1 + Number(slider.value) / 100);
    $("tf").value = fixed(st.tf, 1);
  }
  const s = 100 * (st.tf / live.tmin - 1);
  $("tf-slowdown").textContent = `slowdown ${fixed(s, 2)} %`;
  if (!fromSlider && s >= 0 && s <= 30) slider.value = s;
  slider.setAttribute("aria-valuetext", s >= 0
    ? `${fixed(st.tf, 1)} seconds, slowdown ${fixed(s, 1)} percent`
    : `${fixed(st.tf, 1)} seconds, below the minimum time ${fixed(live.tmin, 1)} seconds`);
  saveSoon();
}

/** Plans at T_f = `tf` through the latest-wins channel and shows the plan; null when a newer
 * request superseded this one. `t0`: when the request began (for the latency shown). */
async function requestPlan(tf, t0 = performance.now()) {
  const res = await planner.request(() => {
    const key = gridKey();
    const options = { finalTime: tf, limits: limits(), spacing: spacing() };
    if (warm.key === key && warm.nodeSpeed) options.warmStart = warm.nodeSpeed;
    return { key, warm: !!options.warmStart, args: [live.route, live.fit.model, options] };
  });
  if (!res) return null;
  live.plan = res.plan;
  live.trace = null;
  showPlan(res.plan, res.req, t0);
  return res.plan;
}

const feasible = (p) => p && p.status !== "infeasible" && p.x?.length > 1;

// Every KPI carries data-kpi (its name) and data-value (SI units: J, s, W, m/s; shares as
// fractions), so tests and tools read numbers, not formatted text.
const KPIS = [
  ["plannedEnergy", "planned energy", "kpi-energy"],
  ["finalTime", "planned time T_f", "kpi-final-time"],
  ["saving", "saving against T_min", "kpi-saving"],
  ["peakPower", "peak power", "kpi-peak"],
  ["gap", "optimality gap", "kpi-gap"],
  ["realisedEnergy", "realised energy", "kpi-realised"],
  ["realisedTime", "realised time", "kpi-time"],
  ["trackingRms", "tracking RMS", "kpi-rms"],
  ["maxLimitExcess", "max limit excess", "kpi-excess"],
  ["feedbackShare", "feedback share", "kpi-feedback"],
];
const LOOP_KPIS = ["realisedEnergy", "realisedTime", "trackingRms", "maxLimitExcess", "feedbackShare"];

function planKpis() {
  const dl = $("plan-numbers");
  if (dl.childElementCount) return;
  for (const [name, label, id] of KPIS) {
    const d = kpi(label, "–", id);
    d.querySelector("dd").dataset.kpi = name;
    d.querySelector("dd").dataset.value = "";
    dl.append(d);
  }
}

/** Sets KPI `name` to `value` (SI, or null: none) shown as `text`; `stale`: from an older plan. */
function setKpi(name, value, text, stale = false) {
  const dd = document.querySelector(`#plan-numbers [data-kpi="${name}"]`);
  dd.textContent = value === null || value === undefined || Number.isNaN(value) ? "–" : text;
  dd.dataset.value = value === null || value === undefined || Number.isNaN(value) ? "" : String(value);
  if (stale) dd.dataset.stale = "1"; else delete dd.dataset.stale;
}

function showPlan(p, req, t0) {
  planKpis();
  const status = $("plan-status");
  status.dataset.status = p.status;
  if (!feasible(p)) {
    cancelLoop();
    const tmin = p.minTime ?? live.tmin;
    status.textContent = `No plan for T_f = ${fixed(p.finalTime ?? st.tf, 1)} s: ${p.reason ?? "the final time is below the minimum time"}. ` +
      `Choose T_f ≥ T_min = ${fixed(tmin, 1)} s.`;
    for (const [name] of KPIS) setKpi(name, null);
    clearChart($("chart-speed"));
    clearChart($("chart-control"));
    $("loop-status").textContent = "";
  } else {
    status.textContent = `plan ${p.status} (${p.method}, ${p.iterations} iterations, ${fixed(p.solveTimeMs, 0)} ms` +
      `${req.warm ? ", warm start" : req.retried ? `, cold start after a warm start ended in ${req.retried}` : ""}), T_f = ${fixed(p.finalTime, 1)} s` + (p.reason && p.status !== "optimal" ? `: ${p.reason}` : "");
    setKpi("plannedEnergy", p.energy, `${fixed(p.energy / 3.6e6, 3)} kWh`);
    setKpi("finalTime", p.finalTime, `${fixed(p.finalTime, 1)} s`);
    const saving = live.tminEnergy ? 1 - p.energy / live.tminEnergy : null;
    setKpi("saving", saving, `${fixed(100 * saving, 2)} %`);
    setKpi("peakPower", p.peakPower, `${fixed(p.peakPower / 1000, 1)} kW`);
    setKpi("gap", p.reference?.gap ?? null, `${fixed(100 * p.reference?.gap, 2)} %`);
    showLoopKpis(null);
    drawSpeed(p, null);
    staleChart($("chart-control"));
    $("loop-status").textContent = "closed loop: simulated when the final time rests";
  }
  const dl = $("plan-numbers");
  const ms = performance.now() - t0;
  dl.dataset.latencyMs = ms.toFixed(1);
  dl.dataset.planned = String(Number(dl.dataset.planned ?? 0) + 1);
  Object.assign(dl.dataset, { requested: planner.stats.requested, sent: planner.stats.sent, dropped: planner.stats.dropped, discarded: planner.stats.discarded });
}

/** The closed-loop KPIs of trace `tr`, or (null) marked as belonging to an older plan. */
function showLoopKpis(tr) {
  if (!tr) {
    for (const name of LOOP_KPIS) {
      const dd = document.querySelector(`#plan-numbers [data-kpi="${name}"]`);
      if (dd.dataset.value !== "") dd.dataset.stale = "1";
    }
    return;
  }
  const m = tr.metrics;
  setKpi("realisedEnergy", m.energy, `${fixed(m.energy / 3.6e6, 3)} kWh`);
  setKpi("realisedTime", m.finalTime, `${fixed(m.finalTime, 1)} s`);
  setKpi("trackingRms", m.rmsError, `${fixed(m.rmsError, 3)} m/s`);
  setKpi("maxLimitExcess", m.maxLimitExcess, `${fixed(m.maxLimitExcess * KMH, 2)} km/h`);
  setKpi("feedbackShare", m.feedbackShare, `${fixed(100 * m.feedbackShare, 1)} %`);
}

let loopTimer = 0, loopPending = false;

/** Simulates the closed loop of the shown plan after `delay` ms, unless a newer plan comes. */
function scheduleLoop(delay) {
  if (!loopPending) { loopPending = true; busy(true); }
  clearTimeout(loopTimer);
  loopTimer = setTimeout(async () => {
    loopPending = false;
    try { await runLoop(); } finally { busy(false); }
  }, delay);
}

function cancelLoop() {
  if (!loopPending) return;
  clearTimeout(loopTimer);
  loopPending = false;
  busy(false);
}

async function runLoop() {
  const plan = live.plan;
  if (!feasible(plan)) return;
  const t0 = performance.now();
  try {
    const lim = { inputMin: st.limits.inputMin, inputMax: st.limits.inputMax };
    const key = JSON.stringify(lim);
    if (live.controllerModel !== live.fit.model || live.controllerKey !== key) {
      live.controller = await runOn(loopEngine, "designController", [live.fit.model, lim]);
      live.controllerModel = live.fit.model; live.controllerKey = key;
    }
    const trace = await looper.request(() => [{ plant: live.case.plant, model: live.fit.model, plan, controller: live.controller, route: live.route, seed: 1 }]);
    if (!trace || live.plan !== plan) return;
    live.trace = trace;
    showLoopKpis(trace);
    drawSpeed(plan, trace);
    const tr = trace;
    lineChart($("chart-control"), "Control signals", "t [s]",
      [Array.from(tr.t), Array.from(tr.u), Array.from(tr.uRef), Array.from(tr.du)],
      [{ label: "u (applied)", stroke: "#1f5fa8" }, { label: "u^r (feedforward)", stroke: "#27ae60" }, { label: "Δu (feedback)", stroke: "#c0392b" }]);
    const ms = performance.now() - t0;
    $("loop-status").textContent = `closed loop simulated in ${fixed(ms, 0)} ms (${tr.t.length} steps)`;
    $("loop-status").dataset.loopMs = ms.toFixed(1);
  } catch (e) {
    if (live.plan === plan) showError("route-error", e);
  }
}

async function doPlan() {
  showError("route-error", null);
  if (!live.fit) return;
  try {
    if (!(await buildRoute())) return;
    await doMinTime();
    if (!st.tf) st.tf = live.tmin * 1.0256;
    $("tf").value = fixed(st.tf, 1);
    syncTf(false);
    // The Plan button (and a new fit or route) waits for the closed loop as well.
    const plan = await requestPlan(st.tf);
    if (feasible(plan)) { cancelLoop(); await runLoop(); }
  } catch (e) {
    showError("route-error", e);
  }
}

/** The slider and the T_f field: a re-plan of the shown route at the new final time. */
function replan(t0, loopDelay) {
  if (!live.tmin || !live.route || !live.fit) return;
  showError("route-error", null);
  requestPlan(st.tf, t0).then(
    (plan) => { if (feasible(plan)) scheduleLoop(loopDelay); },
    (e) => showError("route-error", e));
}

function kpi(label, value, id) {
  const d = document.createElement("div");
  const dt = document.createElement("dt"); dt.textContent = label;
  const dd = document.createElement("dd"); dd.textContent = value; if (id) dd.id = id;
  d.append(dt, dd);
  return d;
}

function interp(xs, ys, x) {
  let lo = 0, hi = xs.length - 1;
  if (x <= xs[0]) return ys[0];
  if (x >= xs[hi]) return ys[hi];
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (xs[m] <= x) lo = m; else hi = m; }
  const w = (x - xs[lo]) / (xs[hi] - xs[lo]);
  return ys[lo] + w * (ys[hi] - ys[lo]);
}

/** Speed against position: limit, plan, the closed loop's speed (`tr`, or gaps while it is
 * not simulated for this plan) and the slope. */
function drawSpeed(p, tr) {
  const route = live.route;
  let mid, vref;
  if (p.nodeSpeed && p.nodeSpeed.length === p.x.length) {
    // A spatial plan: node speeds at the nodes (0 at each stop and the route ends).
    mid = Array.from(p.x);
    vref = Array.from(p.nodeSpeed, (v) => v * KMH);
  } else {
    // Segment speeds drawn at segment midpoints, and 0 at each stop.
    const xs = Array.from(p.x);
    const pts = xs.slice(0, -1).map((x, i) => [0.5 * (x + xs[i + 1]), p.v[i] * KMH])
      .concat(Array.from(route.stops ?? [], (x) => [x, 0]))
      .sort((a, b) => a[0] - b[0]);
    mid = pts.map((q) => q[0]);
    vref = pts.map((q) => q[1]);
  }
  const lim = mid.map((x) => interp(route.x, route.speedLimit, x) * KMH);
  const slope = mid.map((x) => interp(route.x, route.slope, x) * 100);
  const vreal = tr ? mid.map((x) => interp(tr.x, tr.v, x) * KMH) : mid.map(() => null);
  lineChart($("chart-speed"), "Speed against position", "x [m]",
    [mid, lim, vref, vreal, slope],
    [{ label: "limit [km/h]", stroke: "#c0392b" }, { label: "plan [km/h]", stroke: "#1f5fa8", dash: [6, 4] },
      { label: "realised [km/h]", stroke: "#1f5fa8" }, { label: "slope [%]", stroke: "#8e44ad", scale: "slope" }],
    { slope: true });
}

// ---------------------------------------------------------------- sweep
/** The slowdowns field as fractions: a list of percentages (0, 2.56, 7.7) and/or ranges
 * from:step:to (0:0.5:20 is 41 slowdowns); throws naming the entry that is not understood. */
function parseSlowdowns(text) {
  const out = [];
  for (const tok of text.split(/[,;\s]+/).filter(Boolean)) {
    const parts = tok.split(":").map(Number);
    if (parts.length === 1 && Number.isFinite(parts[0])) { out.push(parts[0]); continue; }
    const [a, step, b] = parts;
    if (parts.length !== 3 || ![a, step, b].every(Number.isFinite) || step <= 0 || b < a) {
      throw new Error(`slowdowns: "${tok}" is neither a percentage nor a range from:step:to with step > 0`);
    }
    const n = Math.floor((b - a) / step + 1e-9) + 1;
    if (out.length + n > 500) throw new Error(`slowdowns: "${tok}" gives ${n} slowdowns (at most 500)`);
    for (let i = 0; i < n; i++) out.push(Number((a + i * step).toFixed(10)));
  }
  return out.map((p) => p / 100);
}

async function doSweep() {
  if (!live.fit || !live.route) return;
  showError("sweep-error", null);
  let slowdowns;
  try { slowdowns = parseSlowdowns($("slowdowns").value); } catch (e) { showError("sweep-error", e); return; }
  st.slowdowns = $("slowdowns").value;
  saveState(st);
  const bar = $("sweep-progress");
  bar.hidden = false; bar.value = 0; bar.max = slowdowns.length;
  $("sweep-run").disabled = true;
  $("sweep-cancel").hidden = false;
  $("sweep-status").textContent = `planning ${slowdowns.length} final times…`;
  const t0 = performance.now();
  try {
    const sweep = await runOn(sweepEngine, "sweepFinalTime", [live.route, live.fit.model, { slowdowns, limits: limits(), spacing: spacing() }],
      (done, total) => { bar.max = total; bar.value = done; });
    bar.value = bar.max;
    renderSweep(sweep);
    const ms = performance.now() - t0;
    $("sweep-status").textContent = `${sweep.rows.length} final times in ${fixed(ms / 1000, 2)} s`;
    $("sweep-status").dataset.ms = ms.toFixed(0);
  } catch (e) {
    // The progress counts T_min as one more solve before the slowdowns.
    if (e.code === "CANCELLED") $("sweep-status").textContent = `sweep cancelled after ${Math.max(0, bar.value - (bar.max - slowdowns.length))} of ${slowdowns.length} final times`;
    else { showError("sweep-error", e); $("sweep-status").textContent = ""; }
  } finally {
    $("sweep-run").disabled = false;
    $("sweep-cancel").hidden = true;
  }
}

// Only converged plans are drawn: one stopped at the iteration limit or by a numerical error
// leaves a gap, not a wrong point (the table names its status).
const usable = (r) => r.status === "optimal";

function renderSweep(sw) {
  const tb = $("sweep-table");
  tb.innerHTML = "";
  const head = tb.createTHead().insertRow();
  for (const h of ["T [s]", "slowdown", "energy [kWh]", "Ê", "peak power [kW]", "peak reduction", "gap to reference", "status"]) {
    const th = document.createElement("th"); th.textContent = h; head.append(th);
  }
  const body = tb.createTBody();
  for (const r of sw.rows) {
    const tr = body.insertRow();
    tr.dataset.status = r.status;
    tr.insertCell().textContent = fixed(r.finalTime, 1);
    tr.insertCell().textContent = `${fixed(100 * r.slowdown, 2)} %`;
    tr.insertCell().textContent = fixed(r.energy / 3.6e6, 4);
    tr.insertCell().textContent = fixed(r.relativeEnergy, 3);
    tr.insertCell().textContent = fixed(r.peakPower / 1000, 1);
    tr.insertCell().textContent = `${fixed(100 * (r.peakPowerReduction ?? 0), 1)} %`;
    tr.insertCell().textContent = r.gap === null || r.gap === undefined ? "–" : `${fixed(100 * r.gap, 2)} %`;
    tr.insertCell().textContent = r.status;
  }
  const el = $("chart-sweep");
  lineChart(el, "Energy relative to T_min against slowdown", "slowdown [%]",
    [sw.rows.map((r) => 100 * r.slowdown), sw.rows.map((r) => (usable(r) ? r.relativeEnergy : null))],
    [{ label: "Ê = E / E(T_min)", stroke: "#0b6e4f", points: true }]);
  el.dataset.drawn = String(sw.rows.filter(usable).length);
}

// ---------------------------------------------------------------- export
function download(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement("a");
  a.href = url; a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

const plain = (o) => JSON.stringify(o, (k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v), 2);

function exportPlanCsv() {
  const p = live.plan;
  if (!p || p.status === "infeasible") return;
  const lines = ["x_m,t_s,v_mps,vdot_mps2,u,power_W"];
  for (let i = 0; i < p.x.length; i++) {
    const seg = i < p.v.length;
    lines.push([p.x[i], p.t[i], seg ? p.v[i] : "", seg ? p.vdot[i] : "", seg ? p.u[i] : "", seg ? p.power[i] : ""].join(","));
  }
  download("plan.csv", lines.join("\n") + "\n", "text/csv");
}

// ---------------------------------------------------------------- wiring
async function loadExampleLog() {
  const text = await (await fetch("examples/truck_log.csv")).text();
  return readLog(text, "example truck log (case A)");
}

async function pipeline() {
  if (live.mode === "real") {
    if (await doFitEv()) await doPlan();
    return;
  }
  $("ev-results").hidden = true;
  if (await doFit()) await doPlan();
}

/** Back to the fitModel flow (truck example or an uploaded log) after the real example. */
function leaveReal() {
  if (live.mode !== "real") return;
  live.mode = "truck";
  st.example = "truck";
  live.testLog = null;
}

function wire() {
  const drop = $("drop");
  const take = async (file) => { leaveReal(); if (await readLog(await file.text(), file.name)) await pipeline(); };
  $("log-file").addEventListener("change", (e) => e.target.files[0] && take(e.target.files[0]));
  drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => { e.preventDefault(); drop.classList.remove("over"); if (e.dataTransfer.files[0]) take(e.dataTransfer.files[0]); });
  $("use-example").addEventListener("click", async () => {
    leaveReal();
    if (live.case.id !== "truckA") useCase(live.cases.find((c) => c.id === "truckA"));
    st.mapping = null; restoreMapping(); if (await loadExampleLog()) await pipeline();
  });
  $("use-real").addEventListener("click", async () => { if (await loadRealExample()) await pipeline(); });
  $("apply-mapping").addEventListener("click", async () => { leaveReal(); if (st.logText && (await readLog(st.logText, st.logName))) await pipeline(); });
  $("fit-run").addEventListener("click", pipeline);
  $("fit-grade").addEventListener("change", () => { st.fitGrade = $("fit-grade").checked; saveState(st); pipeline(); });
  $("add-segment").addEventListener("click", () => {
    const last = st.segments[st.segments.length - 1];
    st.segments.push({ from: last ? last.to : 0, to: (last ? last.to : 0) + 1000, kmh: 50 });
    renderSegments(); saveState(st);
  });
  $("apply-route").addEventListener("click", doPlan);
  $("plan-run").addEventListener("click", doPlan);
  $("slope-source").addEventListener("change", () => { st.slopeSource = $("slope-source").value; saveState(st); });
  $("tf").addEventListener("change", (e) => { st.tf = Number($("tf").value); syncTf(false); replan(e.timeStamp, 0); });
  // Every step of the slider re-plans (the newest request wins); the closed loop follows once
  // the slider rests.
  $("tf-slider").addEventListener("input", (e) => { syncTf(true); replan(e.timeStamp, LOOP_DELAY); });
  $("sweep-run").addEventListener("click", doSweep);
  $("sweep-cancel").addEventListener("click", () => sweepEngine.cancel());
  $("route-file").addEventListener("change", async (e) => {
    const f = e.target.files[0];
    if (!f) return;
    try {
      const r = await run("parseRoute", [await f.text(), {}]);
      live.baseRoute = r;
      st.segments = segmentsFromRoute(r);
      st.stops = r.stops ? Array.from(r.stops).join(", ") : "";
      $("stops").value = st.stops;
      st.slopeSource = "file";
      $("slope-source").value = "file";
      renderSegments(); saveState(st);
      showError("route-error", null);
      await doPlan();
    } catch (err) { showError("route-error", err); }
  });
  $("export-model").addEventListener("click", () => live.fit && download("model.json", plain({ model: live.fit.model, fit: live.fit }), "application/json"));
  $("export-plan-json").addEventListener("click", () => live.plan && download("plan.json", plain(live.plan), "application/json"));
  $("export-plan-csv").addEventListener("click", exportPlanCsv);
}

async function main() {
  wire();
  restoreMapping();
  $("version").textContent = await run("version", []);
  const cases = await run("cases", []);
  live.cases = cases;
  live.case = cases.find((c) => c.id === (st.caseId ?? "truckA")) ?? cases[0];
  live.baseRoute = live.case.route;
  if (!st.segments) st.segments = segmentsFromRoute(live.case.route);
  st.slopeSource ??= "file";
  $("slope-source").value = st.slopeSource;
  const lim = st.limits ?? { accelMax: live.case.accelMax, inputMin: live.case.inputLimits[0], inputMax: live.case.inputLimits[1] };
  $("accel-max").value = lim.accelMax; $("input-min").value = lim.inputMin; $("input-max").value = lim.inputMax;
  if (st.slowdowns) $("slowdowns").value = st.slowdowns;
  if (st.structure === "manual") document.querySelector("input[name=structure][value=manual]").checked = true;
  $("fit-lag").checked = st.inputLag ?? true;
  $("fit-grade").checked = st.fitGrade ?? false;
  if (st.spacing) $("spacing").value = st.spacing;
  saveState(st);
  $("stops").value = st.stops ?? "";
  renderSegments();
  const ok = st.example === "real" ? await loadRealExample()
    : st.logText ? await readLog(st.logText, st.logName ?? "stored log") : await loadExampleLog();
  if (ok) await pipeline();
  document.body.dataset.ready = "1";
}

main().catch((e) => { showError("log-error", e); document.body.dataset.ready = "error"; });
