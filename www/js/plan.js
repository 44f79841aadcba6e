// Section 4: plan and closed loop. Plans answer the newest request (slider, T_f, Plan button);
// the closed loop simulates the user's fitted vehicle (the model as the plant, with the
// disturbances set here), or a built-in case's truth plant for the built-in examples; flags
// in words what a driver-energy engineer must not miss; KPIs carry data-kpi/data-value in SI.
import { store } from "./store.js";
import { $, run, runOn, busy, loopEngine, showError, fixed, fmt, kpi, interp, KMH, KWH, words } from "./util.js";
import { Latest } from "../worker-client.js";
import { lineChart, clearChart, staleChart } from "../charts.js";
import { buildRoute, limits, spacing } from "./route.js";
import { drawDistanceTime } from "./diagrams.js";
import { trajectory } from "./signals.js";

const { saved, live } = store;
export const LOOP_DELAY = 300;

const warm = { key: null, nodeSpeed: null };
const gridKey = () => `${live.routeRev}|${spacing()}`;
export const planner = new Latest(
  async (req) => {
    const plan = await run("planSpeed", req.args);
    if (!req.warm || (plan.status !== "numericalError" && plan.status !== "iterationLimit")) return { plan, req };
    const [route, model, { warmStart, ...cold }] = req.args;
    return { plan: await run("planSpeed", [route, model, cold]), req: { ...req, warm: false, retried: plan.status } };
  },
  ({ plan, req }) => {
    if (plan.nodeSpeed && (plan.status === "optimal" || plan.status === "iterationLimit")) { warm.key = req.key; warm.nodeSpeed = plan.nodeSpeed; }
  });
const looper = new Latest((args) => runOn(loopEngine, "simulate", args));

export async function doMinTime() {
  const mt = await run("minimumTime", [live.route, live.fit.model, limits(), spacing()]);
  live.tmin = mt.time;
  live.tminEnergy = mt.plan?.energy ?? null;
  const out = $("tmin");
  out.textContent = fixed(mt.time, 1);
  out.dataset.value = String(mt.time);
  return mt;
}

export function syncTf(fromSlider) {
  if (!live.tmin) return;
  const slider = $("tf-slider");
  if (fromSlider) { saved.tf = live.tmin * (1 + Number(slider.value) / 100); $("tf").value = fixed(saved.tf, 1); }
  const s = 100 * (saved.tf / live.tmin - 1);
  $("tf-slowdown").textContent = `slowdown ${fixed(s, 2)} %`;
  if (!fromSlider && s >= 0 && s <= 30) slider.value = s;
  slider.setAttribute("aria-valuetext", s >= 0
    ? `${fixed(saved.tf, 1)} seconds, slowdown ${fixed(s, 1)} percent`
    : `${fixed(saved.tf, 1)} seconds, below the minimum time ${fixed(live.tmin, 1)} seconds`);
  store.saveSoon();
}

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

export const feasible = (p) => p && p.status !== "infeasible" && p.x?.length > 1;

const KPIS = [
  ["plannedEnergy", "planned battery energy", "kpi-energy"],
  ["finalTime", "planned time T_f", "kpi-final-time"],
  ["saving", "saving against T_min", "kpi-saving"],
  ["peakPower", "peak battery power", "kpi-peak"],
  ["lossEnergy", "of it drive-train losses", "kpi-loss"],
  ["recordedEnergy", "recorded battery energy (same trip, in motion)", "kpi-recorded"],
  ["tripSaving", "saving against the recorded drive", "kpi-trip-saving"],
  ["realisedEnergy", "realised battery energy (closed loop)", "kpi-realised"],
  ["realisedTime", "realised time", "kpi-time"],
  ["energyDeviation", "realised vs planned energy", "kpi-deviation"],
  ["trackingRms", "tracking RMS", "kpi-rms"],
  ["limitExcess", "max limit excess", "kpi-excess"],
  ["feedbackShare", "feedback share", "kpi-feedback"],
];
const LOOP_KPIS = ["realisedEnergy", "realisedTime", "energyDeviation", "trackingRms", "limitExcess", "feedbackShare"];

function planKpis() {
  const dl = $("plan-numbers");
  if (dl.childElementCount) return;
  for (const [name, label, id] of KPIS) dl.append(kpi(label, "–", id, name, null));
}

function setKpi(name, value, text) {
  const dd = document.querySelector(`#plan-numbers [data-kpi="${name}"]`);
  const none = value === null || value === undefined || !Number.isFinite(value);
  dd.textContent = none ? "–" : text;
  dd.dataset.value = none ? "" : String(value);
  delete dd.dataset.stale;
}

/** Clears every plan result (a new vehicle, or no plan for the chosen T_f). */
export function clearPlan() {
  planKpis();
  for (const [name] of KPIS) setKpi(name, null);
  clearChart($("chart-speed")); clearChart($("chart-control"));
  $("chart-dt").innerHTML = '<p class="summary">No plan to draw.</p>'; $("chart-dt").dataset.bands = "0";
  $("loop-status").textContent = ""; $("loop-flags").innerHTML = ""; $("loop-vehicle").textContent = "";
}

function showPlan(p, req, t0) {
  planKpis();
  const status = $("plan-status");
  status.dataset.status = p.status;
  if (!feasible(p)) {
    cancelLoop();
    const tmin = p.minTime ?? live.tmin;
    status.textContent = `No plan for T_f = ${fixed(p.finalTime ?? saved.tf, 1)} s: ${p.reason ?? "the final time is below the minimum time"}. ` +
      `Choose T_f ≥ T_min = ${fixed(tmin, 1)} s.`;
    clearPlan();
    live.plan = null;
  } else {
    status.textContent = `plan ${p.status} (${p.method}, ${p.iterations} iterations, ${fixed(p.solveTimeMs, 0)} ms` +
      `${req.warm ? ", warm start" : req.retried ? `, cold start after a warm start ended in ${req.retried}` : ""}), T_f = ${fixed(p.finalTime, 1)} s` + (p.reason && p.status !== "optimal" ? `: ${p.reason}` : "");
    setKpi("plannedEnergy", p.energy, `${fixed(p.energy / KWH, 3)} kWh`);
    setKpi("finalTime", p.finalTime, `${fixed(p.finalTime, 1)} s`);
    const saving = live.tminEnergy ? 1 - p.energy / live.tminEnergy : null;
    setKpi("saving", saving, `${fixed(100 * saving, 2)} %`);
    setKpi("peakPower", p.peakPower, `${fixed(p.peakPower / 1000, 1)} kW`);
    setKpi("lossEnergy", p.lossEnergy, `${fixed(p.lossEnergy / KWH, 3)} kWh`);
    const rec = saved.tripRoute ? saved.trip?.recordedMovingEnergy ?? null : null;
    setKpi("recordedEnergy", rec, `${fixed(rec / KWH, 3)} kWh`);
    const same = rec !== null && Math.abs(p.finalTime - saved.trip.movingTime) < 0.5;
    setKpi("tripSaving", same && rec > 0 ? 1 - p.energy / rec : null, `${fixed(100 * (1 - p.energy / rec), 1)} %`);
    document.querySelector('[data-kpi="tripSaving"]').title = rec !== null && !same ? `shown when T_f is the recorded time in motion, ${fixed(saved.trip.movingTime, 1)} s` : "";
    if (rec !== null && !same) document.querySelector('[data-kpi="tripSaving"]').textContent = `at T_f = ${fixed(saved.trip.movingTime, 1)} s only`;
    showLoopKpis(null);
    drawSpeed(p, null);
    drawDt(p, null);
    staleChart($("chart-control"));
    $("loop-status").textContent = "closed loop: simulated when the final time rests";
    $("loop-flags").innerHTML = "";
  }
  const dl = $("plan-numbers");
  dl.dataset.latencyMs = (performance.now() - t0).toFixed(1);
  dl.dataset.planned = String(Number(dl.dataset.planned ?? 0) + 1);
  Object.assign(dl.dataset, { requested: planner.stats.requested, sent: planner.stats.sent, dropped: planner.stats.dropped, discarded: planner.stats.discarded });
}

function showLoopKpis(tr, plan) {
  if (!tr) {
    for (const name of LOOP_KPIS) {
      const dd = document.querySelector(`#plan-numbers [data-kpi="${name}"]`);
      if (dd.dataset.value !== "") dd.dataset.stale = "1";
    }
    return;
  }
  const m = tr.metrics;
  const dev = m.energy / plan.energy - 1;
  setKpi("realisedEnergy", m.energy, `${fixed(m.energy / KWH, 3)} kWh`);
  setKpi("realisedTime", m.finalTime, `${fixed(m.finalTime, 1)} s`);
  setKpi("energyDeviation", dev, `${dev >= 0 ? "+" : ""}${fixed(100 * dev, 1)} %`);
  setKpi("trackingRms", m.rmsError, `${fixed(m.rmsError, 3)} m/s`);
  setKpi("limitExcess", m.maxLimitExcess, `${fixed(m.maxLimitExcess * KMH, 2)} km/h`);
  setKpi("feedbackShare", m.feedbackShare, `${fixed(100 * m.feedbackShare, 1)} %`);
  const flags = [];
  if (Math.abs(dev) > 0.05) flags.push(`The simulated vehicle used ${fixed(Math.abs(100 * dev), 1)} % ${dev > 0 ? "more" : "less"} battery energy than planned: the plan's energy is not what this vehicle would use.`);
  if (m.feedbackShare > 0.2) flags.push(`The feedback supplied ${fixed(100 * m.feedbackShare, 0)} % of the input: the model's feedforward does not describe the simulated vehicle well.`);
  if (m.maxLimitExcess * KMH > 2) flags.push(`The simulated vehicle exceeded a speed limit by up to ${fixed(m.maxLimitExcess * KMH, 1)} km/h.`);
  if (tr.status && tr.status !== "completed") flags.push(`The simulation ended early: ${tr.status}.`);
  const ul = $("loop-flags");
  ul.innerHTML = "";
  for (const f of flags) { const li = document.createElement("li"); li.textContent = f; ul.append(li); }
  ul.dataset.count = String(flags.length);
}

let loopTimer = 0, loopPending = false;
export function scheduleLoop(delay) {
  if (!loopPending) { loopPending = true; busy(true); }
  clearTimeout(loopTimer);
  loopTimer = setTimeout(async () => {
    loopPending = false;
    try { await runLoop(); } finally { busy(false); }
  }, delay);
}
export function cancelLoop() { if (!loopPending) return; clearTimeout(loopTimer); loopPending = false; busy(false); }

/** The simulated vehicle: the built-in case's truth plant for the built-in examples, else the
 * user's fitted model as the plant. */
function plant() {
  if (saved.source === "truck" || saved.source === "real" || saved.source === "bus") {
    return { plant: live.case.plant, name: `the ${live.case.title ?? live.case.id} truth plant (built-in case ${live.case.id})` };
  }
  const lim = limits();
  return { plant: { kind: "model", model: live.fit.model, inputLimits: [lim.inputMin, lim.inputMax] }, name: `your fitted vehicle (the model fitted on ${saved.logName})` };
}

function disturbance() {
  const d = { massFactor: Number($("dist-mass").value) || 1, extraMotorLag: Number($("dist-lag").value) || 0, unknownSlope: $("dist-slope").checked };
  saved.disturbance = d;
  return d;
}

export async function runLoop() {
  const plan = live.plan;
  if (!feasible(plan)) return;
  const t0 = performance.now();
  try {
    const lim = { inputMin: saved.limits.inputMin, inputMax: saved.limits.inputMax };
    const key = JSON.stringify(lim);
    if (live.controllerModel !== live.fit.model || live.controllerKey !== key) {
      live.controller = await runOn(loopEngine, "designController", [live.fit.model, lim]);
      live.controllerModel = live.fit.model; live.controllerKey = key;
    }
    const { plant: p, name } = plant();
    const d = disturbance();
    const args = { plant: p, model: live.fit.model, plan, controller: live.controller, route: live.route, seed: 1, disturbance: d };
    const trace = await looper.request(() => [args]);
    if (!trace || live.plan !== plan) return;
    live.trace = trace;
    const dn = d.massFactor !== 1 || d.extraMotorLag || d.unknownSlope
      ? ` with mass × ${fmt(d.massFactor, 3)}, ${fmt(d.extraMotorLag, 3)} s extra lag${d.unknownSlope ? ", slope unknown to the controller" : ""}` : "";
    $("loop-vehicle").textContent = `Simulated vehicle: ${name}${dn}.`;
    $("loop-vehicle").dataset.plant = p.kind;
    showLoopKpis(trace, plan);
    drawSpeed(plan, trace);
    drawDt(plan, trace);
    lineChart($("chart-control"), "Control signals", "time t [s]",
      [trace.t, trace.u, trace.uRef, trace.du],
      [{ label: "u applied", stroke: "#1f5fa8" }, { label: "u^r feedforward", stroke: "#27ae60", dash: [6, 3] }, { label: "Δu feedback", stroke: "#c0392b", dash: [2, 2] }],
      { yLabel: `input u [${unitOf(live.fit.model.input)}]` });
    const ms = performance.now() - t0;
    $("loop-status").textContent = `closed loop simulated in ${fixed(ms, 0)} ms (${trace.t.length} steps)`;
    $("loop-status").dataset.loopMs = ms.toFixed(1);
  } catch (e) {
    if (live.plan === plan) showError("route-error", e);
  }
}

export const unitOf = (input) => ({ force: "N", torque: "N·m", power: "W" }[input?.kind] ?? "");

function drawSpeed(p, tr) {
  const route = live.route;
  let mid, vref;
  if (p.nodeSpeed && p.nodeSpeed.length === p.x.length) {
    mid = Array.from(p.x);
    vref = Array.from(p.nodeSpeed, (v) => v * KMH);
  } else {
    const xs = Array.from(p.x);
    const pts = xs.slice(0, -1).map((x, i) => [0.5 * (x + xs[i + 1]), p.v[i] * KMH])
      .concat(Array.from(route.stops ?? [], (x) => [x, 0])).sort((a, b) => a[0] - b[0]);
    mid = pts.map((q) => q[0]); vref = pts.map((q) => q[1]);
  }
  const lim = mid.map((x) => interp(route.x, route.speedLimit, x) * KMH);
  const slope = mid.map((x) => interp(route.x, route.slope, x) * 100);
  const vreal = tr ? mid.map((x) => interp(tr.x, tr.v, x) * KMH) : mid.map(() => null);
  const data = [mid, lim, vref, vreal];
  const series = [{ label: "limit [km/h]", stroke: "#c0392b", width: 1 }, { label: "plan [km/h]", stroke: "#1f5fa8", dash: [8, 4], width: 2 },
    { label: "realised, closed loop [km/h]", stroke: "#e67e22" }];
  if (saved.tripRoute && live.trip) {
    const ox = live.trip.observedX, ov = live.trip.observedV;
    data.push(mid.map((x) => interp(ox, ov, x) * KMH));
    series.push({ label: "recorded drive [km/h]", stroke: "#7f8c8d", dash: [2, 3] });
  }
  data.push(slope);
  series.push({ label: "slope [%]", stroke: "#8e44ad", scale: "slope", width: 1 });
  lineChart($("chart-speed"), "Speed against position", "position x [m]", data, series, { slope: true, yLabel: "speed [km/h]" });
}

/** A recorded run on the planned route, {t, x} from the start: the log's own trip, or the
 * built-in case's recorded run (null: none). */
function recordedRun() {
  if (saved.tripRoute && live.trip && live.log) {
    // A day-long log: every k-th sample (the diagram draws at most 4 000 points of it).
    const lt = live.log.t, ox = live.trip.observedX, k = Math.max(1, Math.floor(lt.length / 8000));
    const t = [], x = [];
    for (let i = 0; i < lt.length; i += k) { t.push(lt[i] - lt[0]); x.push(ox[i]); }
    if ((lt.length - 1) % k) { t.push(lt[lt.length - 1] - lt[0]); x.push(ox[ox.length - 1]); }
    return { t, x };
  }
  const rec = live.case?.recorded;
  if (rec && saved.caseId === live.case.id && !saved.tripRoute) return { t: Array.from(rec.t), x: Array.from(rec.x) };
  return null;
}

/** The distance–time diagram of plan `p` (and of the closed loop `tr` when simulated). */
function drawDt(p, tr) {
  const route = live.route;
  drawDistanceTime($("chart-dt"), {
    trajectory: trajectory(p), signals: route.signals ?? [], crossings: p.signals ?? [], stops: route.stops ?? [],
    recorded: recordedRun(), realised: tr ? { t: tr.t, x: tr.x } : null,
  });
}

/** Plans the route at the saved T_f (the trip's time in motion, or 2.56 % above T_min), then
 * simulates the closed loop. */
export async function doPlan() {
  showError("route-error", null);
  if (!live.fit) return;
  try {
    if (!(await buildRoute())) return;
    await doMinTime();
    if (!saved.tf) saved.tf = live.tmin * 1.0256;
    $("tf").value = fixed(saved.tf, 1);
    syncTf(false);
    const plan = await requestPlan(saved.tf);
    if (feasible(plan)) { cancelLoop(); await runLoop(); }
  } catch (e) {
    showError("route-error", e);
  }
}

export function replan(t0, loopDelay) {
  if (!live.tmin || !live.route || !live.fit) return;
  showError("route-error", null);
  requestPlan(saved.tf, t0).then((plan) => { if (feasible(plan)) scheduleLoop(loopDelay); }, (e) => showError("route-error", e));
}

export { words };
