// Thin wrappers over uPlot (served from the repo's node_modules, never from a CDN).
import uPlot from "/node_modules/uplot/dist/uPlot.esm.js";

const charts = new WeakMap();

// The section's content width (not the chart's own, which its canvas sets).
function width(el) {
  const p = el.parentElement;
  const cs = getComputedStyle(p);
  const w = p.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
  return Math.max(260, Math.floor(w || 600));
}

/**
 * Draws (or redraws) a line chart in `el`. `data` is [x, y1, y2, …] (arrays of equal length),
 * `series` the options of y1, y2, … ({label, stroke, dash, scale, points, step}: `step` draws the
 * value as holding from its x to the next, as a speed limit does); `opts.yLabel` names the left
 * axis with its unit, `opts.slope` adds a right axis for the slope [%], `opts.right` = {scale,
 * label} a right axis of another name.
 */
export function lineChart(el, title, xLabel, data, series, opts = {}) {
  // The same chart with new data (a slider re-plan) keeps its uPlot instance: no layout work.
  const sig = JSON.stringify([title, xLabel, opts.yLabel, series.map((s) => [s.label, s.scale, !!s.step]), !!opts.slope, opts.right ?? null]);
  const old = charts.get(el);
  if (old && old.ecodriveSig === sig) {
    old.setData(data);
    el.dataset.points = String(data[0].length);
    delete el.dataset.stale;
    return old;
  }
  old?.destroy();
  el.innerHTML = "";
  const axes = [{ label: xLabel }, { label: opts.yLabel ?? "" }];
  const scales = { x: { time: false } };
  if (opts.slope) { axes.push({ side: 1, scale: "slope", label: "slope [%]", grid: { show: false } }); scales.slope = {}; }
  if (opts.right) { axes.push({ side: 1, scale: opts.right.scale, label: opts.right.label, grid: { show: false } }); scales[opts.right.scale] = {}; }
  const u = new uPlot({
    title, width: width(el), height: width(el) < 420 ? 200 : 260, scales, axes,
    series: [{ label: xLabel }, ...series.map((s) => ({
      label: s.label, stroke: s.stroke, width: s.width ?? 1.5, dash: s.dash, scale: s.scale ?? "y",
      points: { show: !!s.points }, ...(s.step ? { paths: uPlot.paths.stepped({ align: 1 }) } : {}),
    }))],
  }, data, el);
  u.ecodriveSig = sig;
  el.dataset.yLabel = opts.yLabel ?? "";
  el.dataset.xLabel = xLabel;
  el.dataset.series = series.map((s) => s.label).join("|");
  el.dataset.points = String(data[0].length);
  delete el.dataset.stale;
  charts.set(el, u);
  return u;
}

/** Removes the chart in `el` (its data no longer hold, e.g. no plan for the chosen T_f). */
export function clearChart(el) {
  charts.get(el)?.destroy();
  charts.delete(el);
  el.innerHTML = "";
  el.dataset.points = "0";
  delete el.dataset.stale;
}

/** Marks the chart in `el` as out of date (drawn dimmed) until it is drawn again. */
export function staleChart(el) {
  if (charts.get(el)) el.dataset.stale = "1";
}

addEventListener("resize", () => {
  for (const el of document.querySelectorAll(".chart")) {
    const u = charts.get(el);
    if (u) u.setSize({ width: width(el), height: u.height });
  }
});
