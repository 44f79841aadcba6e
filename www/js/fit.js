// Section 2: the model of the user's vehicle. Road vehicles: fitModel (automatic or chosen
// terms, input lag); electric: the EV preset (fitEv) with its physics table. Validation on a
// second log or on the held-out last 30 % of the same log. Fits run in their own worker, with
// a progress bar and a cancel button.
import { store } from "./store.js";
import { $, runOn, fitEngine, showError, fmt, fixed, signed, kpi, table, KWH } from "./util.js";
import { lineChart, clearChart } from "../charts.js";
import { kind } from "./log.js";

const { saved, live } = store;
const TERMS_FORCE = ["u", "1", "v", "v2", "alpha", "alpha2"];
const TERMS_POWER = ["u/v", "1", "v", "v2", "alpha", "alpha2"];
const HOLDOUT = 0.3;

export function renderTermChoices() {
  const power = live.log?.input?.kind === "power";
  const terms = power ? TERMS_POWER : TERMS_FORCE;
  const chosen = new Set(saved.terms ?? terms);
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

function fitSpec() {
  const manual = document.querySelector("input[name=structure]:checked").value === "manual";
  const lag = $("fit-lag").value;
  const spec = { inputLag: lag === "auto" ? "auto" : lag === "true" };
  if (manual) spec.terms = [...document.querySelectorAll("input.term:checked")].map((c) => c.value);
  saved.terms = spec.terms ?? saved.terms;
  saved.structure = manual ? "manual" : "auto";
  saved.inputLag = spec.inputLag;
  return spec;
}

function presetOptions() {
  if (live.case?.id === "carReal" && saved.source === "real") {
    return $("fit-grade").checked ? { ...live.case.evPreset, fitGrade: true } : live.case.evPreset;
  }
  const eta = Number($("ev-eta-min").value);
  const o = { massMin: Number($("ev-mass-min").value), massMax: Number($("ev-mass-max").value), driveEfficiencyMin: eta, regenEfficiencyMin: eta };
  if ($("fit-grade").checked) o.fitGrade = true;
  saved.ev = { massMin: o.massMin, massMax: o.massMax, eta };
  return o;
}

const validationSource = () => document.querySelector("input[name=validation]:checked").value;

/** The log cut at the share `a`…`b` of its samples (for the hold-out validation). */
function cut(log, a, b) {
  const n = log.t.length, i = Math.floor(a * n), j = Math.floor(b * n);
  const s = (x) => (x ? Array.from(x).slice(i, j) : null);
  return { t: s(log.t), v: s(log.v), u: s(log.u), alpha: s(log.alpha), power: s(log.power), input: log.input, warnings: [] };
}

let fitting = false;
function progress(on) {
  fitting = on;
  const bar = $("fit-progress");
  bar.hidden = !on;
  bar.value = 0; bar.max = 1;
  bar.dataset.done = "0"; bar.dataset.total = "";
  $("fit-progress-text").textContent = "";
  $("fit-cancel").hidden = !on;
  $("fit-run").disabled = on;
}

/** The fit's (done, total) steps on the determinate bar: candidates and their held-out folds,
 * then the refit of the chosen structure (fitModel); the speed fit and each power window (fitEv). */
function onFitProgress(what) {
  return (done, total) => {
    const bar = $("fit-progress");
    bar.max = total; bar.value = done;
    bar.dataset.done = String(done); bar.dataset.total = String(total);
    bar.setAttribute("aria-valuetext", `${what}: step ${done} of ${total}`);
    $("fit-progress-text").textContent = `${what}: step ${done} of ${total}${done === total - 1 && what.startsWith("selecting") ? " (refitting the chosen structure on all samples)" : ""}`;
  };
}

export function cancelFit() { if (fitting) fitEngine.cancel(); }

/** Fits (and validates) the current log; false when it failed or was cancelled. */
export async function doFit() {
  if (!live.log) return false;
  const electric = kind() === "electric";
  const vs = validationSource();
  saved.validation = vs;
  const test = vs === "second" ? live.testLog : vs === "holdout" ? cut(live.log, 1 - HOLDOUT, 1) : null;
  const train = vs === "holdout" ? cut(live.log, 0, 1 - HOLDOUT) : live.log;
  if (vs === "second" && !test) { showError("fit-error", new Error("Choose the second log to validate on, or another validation.")); return false; }
  progress(true);
  $("fit-summary").textContent = `fitting ${electric ? "with the EV preset" : "the road-vehicle model"}…`;
  const t0 = performance.now();
  let fit, ev = null, val = null;
  try {
    if (electric) {
      if (live.log.input.kind !== "power") throw new Error("The EV preset needs battery power as the input: map the battery power column (or voltage × current) and choose “input is power”.");
      ev = await runOn(fitEngine, "fitEv", [train, presetOptions()], onFitProgress("EV preset"));
      fit = { ...ev.report, model: ev.model };
    } else {
      fit = await runOn(fitEngine, "fitModel", [train, fitSpec()], onFitProgress("selecting the structure"));
    }
    if (test) val = await runOn(fitEngine, "validateModel", [fit.model, test, ev ? { derivativeWindow: ev.derivativeWindow } : {}]);
  } catch (e) {
    progress(false);
    if (e.code === "CANCELLED") { $("fit-summary").textContent = "fit cancelled: the previous model is kept"; return false; }
    showError("fit-error", e);
    $("fit-summary").textContent = "";
    return false;
  }
  progress(false);
  showError("fit-error", null);
  live.fit = fit; live.evFit = ev; live.validation = val; live.trainLog = train; live.validationLog = test;
  live.fitMs = performance.now() - t0;
  saved.model = fit.model;
  store.save();
  renderFit();
  renderPhysics();
  renderCandidates();
  renderEv();
  renderValidation();
  return true;
}

/** The physics checks in words (each failed rule named, with its likely cause) and, for a
 * road-vehicle fit, the quantities θ implies: equivalent mass, road load, grade share. */
function renderPhysics() {
  const f = live.fit;
  const checks = f.physics ?? [];
  const warnings = f.warnings ?? [];
  $("physics-results").hidden = !checks.length;
  const ul = $("physics-warnings");
  ul.innerHTML = "";
  for (const c of checks.filter((c) => !c.ok)) {
    const w = warnings.find((x) => x.startsWith(`physics: θ[${c.term}]`));
    const cause = w && w.includes("likely cause: ") ? w.slice(w.indexOf("likely cause: ") + 14) : null;
    const li = document.createElement("li");
    li.dataset.term = c.term;
    li.textContent = `The coefficient of “${c.term}” is ${fmt(c.value, 4)}, but physically it should be ${c.expected}: ` +
      `plans built on this model are not trustworthy.${cause ? ` Likely cause: ${cause}.` : ""}`.replace(/\.\.$/, ".");
    ul.append(li);
  }
  for (const w of warnings.filter((x) => x.startsWith("unidentifiable:"))) {
    const li = document.createElement("li");
    li.dataset.kind = "correlation";
    li.textContent = `Not separately identifiable: ${w.slice("unidentifiable: ".length)}.`;
    ul.append(li);
  }
  ul.dataset.count = String(ul.childElementCount);
  const im = f.implied;
  const dl = $("implied-numbers");
  dl.innerHTML = "";
  if (!im || live.evFit) { $("implied-summary").textContent = checks.every((c) => c.ok) ? "Every coefficient has its physical sign and range." : ""; return; }
  const power = f.model?.input?.kind === "power";
  const mass = power ? "equivalent mass over drive-train efficiency m_eq/η" : "equivalent mass m_eq (mass plus rotating inertia)";
  const share = im.gradeShare;
  $("implied-summary").textContent = `${checks.every((c) => c.ok) ? "Every coefficient has its physical sign and range. " : ""}` +
    `The coefficients imply an ${mass} of ${fixed(im.equivalentMass, 0)} kg (${im.massNote}), a road load ` +
    `F = ${fixed(im.roadLoadA, 0)} N + ${fmt(im.roadLoadB, 3)} N/(m/s)·v + ${fmt(im.roadLoadC, 3)} N/(m/s)²·v² ` +
    `(rolling coefficient ${fixed(im.rollingCoefficient, 4)})` +
    (share === null || share === undefined ? ", and no grade term (the log has no slope, or the selection left it out)."
      : `, and a grade share θ_α/(−g) = ${fixed(share, 2)}: the motion shows ${fixed(100 * share, 0)} % of the grade force of the equivalent mass ` +
        `(physically m/m_eq, about 0.75–1; far below that, the log's slope is not what the vehicle drove).`) +
    (im.lossPower !== null && im.lossPower !== undefined ? ` Constant loss power ${fixed(im.lossPower, 0)} W.` : "");
  dl.append(
    kpi("equivalent mass", `${fixed(im.equivalentMass, 0)} kg`, "implied-mass", "equivalentMass", im.equivalentMass),
    kpi("road load A", `${fixed(im.roadLoadA, 0)} N`, "implied-a", "roadLoadA", im.roadLoadA),
    kpi("road load B", `${fmt(im.roadLoadB, 3)} N/(m/s)`, "implied-b", "roadLoadB", im.roadLoadB),
    kpi("road load C", `${fmt(im.roadLoadC, 3)} N/(m/s)²`, "implied-c", "roadLoadC", im.roadLoadC),
    kpi("grade share θ_α/(−g)", share === null || share === undefined ? "no grade term" : fixed(share, 2), "implied-grade", "gradeShare", share),
  );
}

/** The structures the selection tried (the System Identification table), the chosen one marked. */
function renderCandidates() {
  const f = live.fit;
  const cands = f.candidates ?? [];
  $("candidates-results").hidden = cands.length < 2;
  const el = $("candidate-table");
  if (cands.length < 2) { el.innerHTML = ""; return; }
  const rows = cands.map((c) => [c.selected ? "✔ chosen" : "", c.terms.join(", "), c.inputLag === null ? "none" : fixed(c.inputLag, 3),
    String(c.freeParameters), fixed(c.fitPercent, 2), fixed(c.aic, 0), c.heldOutFitPercent === null ? "–" : fixed(c.heldOutFitPercent, 2),
    c.heldOutExcess === null ? "–" : fixed(c.heldOutExcess, 1), c.physical ? "ok" : `violates: ${c.violations.join(", ")}`]);
  const body = table(el, ["", "terms", "input lag T [s]", "free parameters", "fit % (in-sample)", "AIC", "held-out fit %", "held-out excess [std. errors]", "physics"], rows);
  [...body.rows].forEach((r, i) => { r.dataset.selected = cands[i].selected ? "1" : "0"; r.dataset.terms = cands[i].terms.join(","); if (cands[i].selected) r.className = "chosen"; });
  el.dataset.rows = String(cands.length);
  $("candidates-summary").textContent = `${cands.length} candidate structures; rule: ${f.selectionRule}. ` +
    "Held-out fit % is the speed fit on data each candidate was not fitted on; the excess is how much worse than the best it is, in standard errors of the comparison.";
}

function renderFit() {
  const f = live.fit;
  const rows = f.terms.map((t, i) => {
    const fixedTerm = f.fixed?.[i] || !(f.stderr[i] > 0);
    const rel = fixedTerm ? "fixed" : `${fmt(100 * Math.abs(f.stderr[i] / f.theta[i]), 3)} %`;
    return [t, fmt(f.theta[i], 6), fixedTerm ? "fixed" : fmt(f.stderr[i], 3),
      fixedTerm ? "–" : `[${fmt(f.ci95?.[i]?.[0], 5)}, ${fmt(f.ci95?.[i]?.[1], 5)}]`, rel];
  });
  if (f.inputLag) rows.push(["input lag T [s]", fmt(f.inputLag.value, 4), fmt(f.inputLag.stderr, 3), "–", "–"]);
  const body = table($("theta-table"), ["term", "θ̂", "std. error", "95 % interval", "rel. std. error"], rows);
  [...body.rows].forEach((r, i) => { r.dataset.term = i < f.terms.length ? f.terms[i] : "lag"; });
  const dropped = (f.dropped ?? []).map((d) => `${d.term} (${d.reason})`).join("; ");
  const status = { converged: "converged", iterationLimit: "stopped at the iteration limit", stalled: "stalled" }[f.status] ?? f.status;
  $("fit-summary").textContent = `speed fit ${fixed(f.fitPercent, 1)} %, RMSE ${fmt(f.rmse, 3)} m/s, ${f.samplesUsed} samples` +
    `${live.validationLog && live.trainLog !== live.log ? " (the first 70 % of the log)" : ""}, ${f.iterations} iterations, ${status}, ${fixed(live.fitMs / 1000, 1)} s` +
    (dropped ? ` — dropped: ${dropped}` : "");
  const dl = $("fit-numbers");
  dl.innerHTML = "";
  dl.append(kpi("speed fit (training)", `${fixed(f.fitPercent, 1)} %`, "kpi-fit", "fitPercent", f.fitPercent));
  const t = live.trainLog.t;
  lineChart($("chart-fit"), "Speed: measured and simulated by the fitted model", "time t [s]",
    [t, live.trainLog.v, f.simulated],
    [{ label: "measured v [m/s]", stroke: "#6b7785" }, { label: "simulated v̂ [m/s]", stroke: "#0b6e4f", dash: [6, 3] }],
    { yLabel: "speed [m/s]" });
}

function renderEv() {
  const f = live.evFit;
  $("ev-results").hidden = !f;
  if (!f) return;
  const p = f.physics;
  $("ev-summary").textContent = `Fitted on ${saved.logName} with the EV preset (battery power split into drive and regeneration, ` +
    `auxiliaries, road load A + B v + C v²). ${p.assumption}. Auxiliary power: ${f.auxPowerSource}. ` +
    `Battery-power fit RMS ${fixed(f.powerFit?.rmse ?? NaN, 0)} W, v̇ window ±${fixed(f.derivativeWindow, 2)} s.`;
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
    kpi("ohmic loss κ", `${fixed(p.ohmicLoss, 0)} W/(m/s²)²`, "ev-ohmic"),
    kpi("rolling coefficient c_r", fixed(p.rollingCoefficient, 4), "ev-cr"),
  );
  if (p.gradeShare !== null && p.gradeShare !== undefined) dl.append(kpi("grade share the motion supports", fixed(p.gradeShare, 2), "ev-grade-share"));
}

function renderValidation() {
  const v = live.validation;
  $("val-results").hidden = !v;
  if (!v) { clearChart($("chart-validation")); return; }
  const e = v.energy;
  const on = saved.validation === "holdout" ? "the last 30 % of the log (not used by the fit)" : saved.testName;
  const a = v.residualAutocorrelation, c = v.inputCrossCorrelation;
  $("ev-validation-summary").textContent = `The fitted model simulated on ${on} (${v.samplesUsed} samples in ${v.segments} runs): ` +
    `residual autocorrelation ${a.outside} of ${a.lags.length} lags outside ±${fixed(a.band, 3)}, input–residual cross-correlation ${c.outside} of ${c.lags.length}.` +
    (e.measuredKwh === null ? " The validation log has no battery power: no energy error." : "");
  const vl = $("ev-validation");
  vl.innerHTML = "";
  vl.append(
    kpi("speed fit", `${fixed(v.fitPercent, 1)} %`, "ev-val-fit", "validationFit", v.fitPercent),
    kpi("predicted battery energy", `${fixed(e.predictedKwh, 3)} kWh`, "ev-val-predicted", "validationPredictedEnergy", e.predictedKwh * KWH),
    kpi("measured battery energy", e.measuredKwh === null ? "n/a" : `${fixed(e.measuredKwh, 3)} kWh`, "ev-val-measured", "validationMeasuredEnergy", e.measuredKwh === null ? null : e.measuredKwh * KWH),
    kpi("energy error", e.errorPercent === null ? "n/a" : `${signed(e.errorPercent, 2)} %`, "ev-val-error", "validationEnergyError", e.errorPercent === null ? null : e.errorPercent / 100),
    kpi("speed RMSE", `${fixed(v.rmse, 2)} m/s`, "ev-val-rmse"),
    kpi("residuals white", a.passes ? "yes" : "no", "ev-val-white"),
  );
  $("val-energy-note").textContent = energyNote(v);
  const t = live.validationLog.t;
  lineChart($("chart-validation"), `Validation on ${on}: measured and simulated speed`, "time t [s]",
    [t, live.validationLog.v, v.simulated],
    [{ label: "measured v [m/s]", stroke: "#6b7785" }, { label: "simulated v̂ [m/s]", stroke: "#b5477d", dash: [6, 3] }],
    { yLabel: "speed [m/s]" });
}

/** What an energy error beyond ±5 % on the validation log means, in words ("" within 5 %). */
function energyNote(v) {
  const err = v.energy.errorPercent;
  if (err === null || Math.abs(err) <= 5) return "";
  const dir = err > 0 ? "more" : "less";
  const train = live.fit?.fitPercent;
  const speedOk = Number.isFinite(train) && v.fitPercent >= train - 15;
  const slopeTrain = !!live.trainLog?.alpha, slopeTest = !!live.validationLog?.alpha;
  const a = live.evFit?.physics?.roadLoadA;
  const fits = `${fixed(v.fitPercent, 1)} % speed fit against ${fixed(train, 1)} % on the training log`;
  let why = speedOk
    ? `The speed is predicted about as well as on the training log (${fits}), so the model's dynamics hold and the energy error comes from the conditions the two logs were recorded under, not from a failed fit: `
    : `The speed is predicted much worse than on the training log (${fits}): the model does not describe this log's vehicle or drive; check the mapping and units before trusting it. `;
  if (speedOk) {
    why += slopeTrain && !slopeTest
      ? `the training log has an elevation and the validation log is flat. The fitted road load${a ? ` (A = ${fixed(a, 0)} N)` : ""} absorbs whatever the training log's elevation gets wrong and whatever differs on the road (tyres, wind, surface), which a flat or dyno log does not have. `
      : "the road load (tyres, wind, surface, payload) or the elevation differ between the two logs, and the fitted road load carries the training log's. ";
    why += "Plans for trips like the training log are still predicted as well as its own fit shows; for trips like the validation log, fit on a log of that kind.";
  }
  return `The model predicts ${fixed(Math.abs(err), 1)} % ${dir} battery energy than was measured on the validation log. ${why}`;
}

/** Forgets the previous vehicle's fit on screen. */
export function clearFit() {
  $("theta-table").innerHTML = ""; $("fit-summary").textContent = ""; $("fit-numbers").innerHTML = "";
  $("physics-results").hidden = true; $("candidates-results").hidden = true;
  $("physics-warnings").innerHTML = ""; $("candidate-table").innerHTML = ""; $("implied-numbers").innerHTML = "";
  $("ev-results").hidden = true; $("val-results").hidden = true;
  clearChart($("chart-fit")); clearChart($("chart-validation"));
}

/** A built-in case whose model is given (`case.model`: no log to fit, e.g. bus185): it becomes
 * the model planned with, shown as a table of its coefficients. */
export function useGivenModel(c) {
  clearFit();
  const m = c.model;
  live.fit = { model: m, given: true, terms: m.terms, theta: m.theta };
  live.evFit = null; live.validation = null; live.trainLog = null; live.validationLog = null;
  saved.model = m;
  const body = table($("theta-table"), ["term", "θ (given)"], m.terms.map((t, i) => [t, fmt(m.theta[i], 6)]));
  [...body.rows].forEach((r, i) => { r.dataset.term = m.terms[i]; });
  $("fit-summary").textContent = `No log to fit: the model of ${c.title} is the case's own (${m.input.kind} input` +
    `${m.efficiency ? `, battery energy = wheel energy × ${fmt(m.efficiency.drive, 3)} in traction, × ${fmt(m.efficiency.regen, 3)} in braking` : ""}).`;
}
