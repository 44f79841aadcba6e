// Scenarios: plans kept side by side (final times, payloads, vehicles) with energy, time, peak
// power and saving; exported as CSV. Kept in the store, so a reload keeps them.
import { store } from "./store.js";
import { $, fixed, table, download, KWH } from "./util.js";

const { saved, live } = store;

export function keepScenario() {
  const p = live.plan;
  if (!p || p.status === "infeasible") return;
  const m = live.trace?.metrics;
  const rec = saved.tripRoute ? saved.trip?.recordedMovingEnergy ?? null : null;
  const d = saved.disturbance ?? {};
  (saved.scenarios ??= []).push({
    name: `${saved.logName ?? "case"} · ${saved.routeName ?? "route"} · T_f ${fixed(p.finalTime, 0)} s${d.massFactor && d.massFactor !== 1 ? ` · mass × ${d.massFactor}` : ""}`,
    finalTime: p.finalTime, plannedEnergy: p.energy, realisedEnergy: m?.energy ?? null, peakPower: p.peakPower,
    savingTmin: live.tminEnergy ? 1 - p.energy / live.tminEnergy : null,
    savingRecorded: rec && Math.abs(p.finalTime - saved.trip.movingTime) < 0.5 ? 1 - p.energy / rec : null,
  });
  store.save();
  renderScenarios();
}

const COLS = ["scenario", "T_f [s]", "planned battery energy [kWh]", "realised [kWh]", "peak power [kW]", "saving vs T_min", "saving vs recorded"];
const pct = (x) => (x === null || x === undefined ? "–" : `${fixed(100 * x, 1)} %`);

export function renderScenarios() {
  const rows = (saved.scenarios ?? []).map((s) => [s.name, fixed(s.finalTime, 1), fixed(s.plannedEnergy / KWH, 3),
    s.realisedEnergy === null ? "–" : fixed(s.realisedEnergy / KWH, 3), fixed(s.peakPower / 1000, 1), pct(s.savingTmin), pct(s.savingRecorded)]);
  const el = $("scenario-table");
  if (!rows.length) { el.innerHTML = ""; el.dataset.rows = "0"; return; }
  table(el, COLS, rows);
  el.dataset.rows = String(rows.length);
}

export function exportScenarios() {
  const q = (s) => `"${String(s).replace(/"/g, '""')}"`;
  const lines = ["scenario,final_time_s,planned_energy_J,realised_energy_J,peak_power_W,saving_vs_tmin,saving_vs_recorded"];
  for (const s of saved.scenarios ?? []) lines.push([q(s.name), s.finalTime, s.plannedEnergy, s.realisedEnergy ?? "", s.peakPower, s.savingTmin ?? "", s.savingRecorded ?? ""].join(","));
  download("scenarios.csv", lines.join("\n") + "\n", "text/csv");
  return lines.join("\n");
}

export function clearScenarios() { saved.scenarios = []; store.save(); renderScenarios(); }
