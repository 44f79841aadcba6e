// Section 5: energy against slowdown (sweepFinalTime in its own worker, progress and cancel).
import { store } from "./store.js";
import { $, runOn, sweepEngine, showError, fixed, table } from "./util.js";
import { lineChart } from "../charts.js";
import { limits, spacing } from "./route.js";

const { saved, live } = store;

export function parseSlowdowns(text) {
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

export async function doSweep() {
  if (!live.fit || !live.route) return;
  showError("sweep-error", null);
  let slowdowns;
  try { slowdowns = parseSlowdowns($("slowdowns").value); } catch (e) { showError("sweep-error", e); return; }
  saved.slowdowns = $("slowdowns").value;
  store.save();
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
    if (e.code === "CANCELLED") $("sweep-status").textContent = `sweep cancelled after ${Math.max(0, bar.value - (bar.max - slowdowns.length))} of ${slowdowns.length} final times`;
    else { showError("sweep-error", e); $("sweep-status").textContent = ""; }
  } finally {
    $("sweep-run").disabled = false;
    $("sweep-cancel").hidden = true;
  }
}

const usable = (r) => r.status === "optimal";

function renderSweep(sw) {
  const body = table($("sweep-table"), ["T [s]", "slowdown", "battery energy [kWh]", "Ê", "peak power [kW]", "peak reduction", "status"],
    sw.rows.map((r) => [fixed(r.finalTime, 1), `${fixed(100 * r.slowdown, 2)} %`, fixed(r.energy / 3.6e6, 4), fixed(r.relativeEnergy, 3),
      fixed(r.peakPower / 1000, 1), `${fixed(100 * (r.peakPowerReduction ?? 0), 1)} %`, r.status]));
  sw.rows.forEach((r, i) => { body.rows[i].dataset.status = r.status; });
  const el = $("chart-sweep");
  lineChart(el, "Energy relative to T_min against slowdown", "slowdown [%]",
    [sw.rows.map((r) => 100 * r.slowdown), sw.rows.map((r) => (usable(r) ? r.relativeEnergy : null))],
    [{ label: "Ê = E / E(T_min)", stroke: "#0b6e4f", points: true }], { yLabel: "relative energy Ê [–]" });
  el.dataset.drawn = String(sw.rows.filter(usable).length);
}
