// Thin wrappers over uPlot (served from the repo's node_modules, never from a CDN).
import uPlot from "/node_modules/uplot/dist/uPlot.esm.js";

const charts = new WeakMap();

// A series longer than this is drawn as its envelope: per bucket, each y's least and greatest
// value (a chart is at most ~1 300 px wide, so nothing visible is lost, and a 24 h log at 20 Hz
// does not hold the page while uPlot draws 1.7 M points).
const MAX_DRAWN = 20000;
const BUCKETS = 4000;

/** `data` ([x, y1, …], arrays or typed arrays) as plain arrays, thinned to at most 2·BUCKETS
 * points when longer than MAX_DRAWN: per bucket the least value of each y at the bucket's first
 * x and the greatest at its middle x (nulls skipped). */
export function envelope(data) {
  const n = data[0].length;
  if (n <= MAX_DRAWN) return data.map((d) => (Array.isArray(d) ? d : Array.from(d)));
  const out = data.map(() => new Array(2 * BUCKETS));
  for (let b = 0; b < BUCKETS; b++) {
    const i0 = Math.floor((b * n) / BUCKETS), i1 = Math.floor(((b + 1) * n) / BUCKETS);
    out[0][2 * b] = data[0][i0];
    out[0][2 * b + 1] = data[0][(i0 + i1) >> 1];
    for (let s = 1; s < data.length; s++) {
      const y = data[s];
      let lo = Infinity, hi = -Infinity;
      for (let i = i0; i < i1; i++) { const v = y[i]; if (v !== null && v < lo) lo = v; if (v !== null && v > hi) hi = v; }
      out[s][2 * b] = lo === Infinity ? null : lo;
      out[s][2 * b + 1] = hi === -Infinity ? null : hi;
    }
  }
  return out;
}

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
  const n = data[0].length;
  data = envelope(data);
  el.dataset.drawn = String(data[0].length);
  if (old && old.ecodriveSig === sig) {
    old.setData(data);
    el.dataset.points = String(n);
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
  el.dataset.points = String(n);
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
