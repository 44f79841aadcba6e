// SVG drawings the line-chart library does not give: the route's shape (from its lat/lon, no map
// tiles: the page stays offline) and the distance–time diagram with the signals' red phases.
// Each SVG has role="img", an aria-label and a <title>; each has a legend in words beside it and
// its numbers in data-* attributes (what the tests read).
import { redPhases, stopEntry, timeAt } from "./signals.js";

const NS = "http://www.w3.org/2000/svg";
const EARTH_RADIUS = 6371008.8; // mean radius [m]
const DEG = Math.PI / 180;

/** An SVG element with attributes and children (elements or text). */
function el(tag, attrs = {}, ...children) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) if (v !== null && v !== undefined) e.setAttribute(k, String(v));
  for (const c of children) e.append(typeof c === "string" ? document.createTextNode(c) : c);
  return e;
}

/** Round tick values covering [lo, hi], about `n` of them. */
export function ticks(lo, hi, n = 6) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  const raw = span / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw * (1 - 1e-9));
  const out = [];
  for (let i = Math.ceil(lo / step - 1e-9); i * step <= hi + 1e-9 * span; i++) out.push(Number((i * step).toPrecision(12)));
  return out;
}

/** The largest of 1, 2, 5 × 10^k not above `x` (a scale bar's length). */
function niceBelow(x) {
  const mag = 10 ** Math.floor(Math.log10(x));
  return [5, 2, 1].map((m) => m * mag).find((s) => s <= x) ?? mag;
}

const fmtTick = (v) => String(Number(v.toPrecision(6)));

/** Every k-th point so that at most `max` remain (first and last kept). */
function thin(n, max) {
  const k = Math.max(1, Math.ceil(n / max));
  const idx = [];
  for (let i = 0; i < n; i += k) idx.push(i);
  if (idx[idx.length - 1] !== n - 1) idx.push(n - 1);
  return idx;
}

/** The drawing width for `host`: its content width (at least 260 px). */
function widthOf(host) {
  const cs = getComputedStyle(host);
  const w = host.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
  return Math.max(260, Math.floor(w || 600));
}

/** A legend in words: [{label, className, swatch: "line" | "dash" | "band" | "dot" | "square"}]. */
function legend(items) {
  const ul = document.createElement("ul");
  ul.className = "legend";
  for (const it of items) {
    const li = document.createElement("li");
    const sw = document.createElement("span");
    sw.className = `swatch ${it.swatch} ${it.className}`;
    sw.setAttribute("aria-hidden", "true");
    li.append(sw, ` ${it.label}`);
    ul.append(li);
  }
  return ul;
}

/** Linear interpolation of `ys` over increasing `xs` at `x` (clamped at the ends). */
function lerp(xs, ys, x) {
  const n = xs.length;
  if (x <= xs[0]) return ys[0];
  if (x >= xs[n - 1]) return ys[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (xs[m] <= x) lo = m; else hi = m; }
  const w = (x - xs[lo]) / (xs[hi] - xs[lo]);
  return ys[lo] + w * (ys[hi] - ys[lo]);
}

/**
 * Equirectangular projection about the mean latitude: east/north offsets [m] of each point from
 * the first. Exact enough for drawing a route of a few hundred km.
 */
export function project(lat, lon) {
  let sum = 0;
  for (const a of lat) sum += a;
  const k = Math.cos((sum / lat.length) * DEG);
  return Array.from(lat, (a, i) => [EARTH_RADIUS * (lon[i] - lon[0]) * DEG * k, EARTH_RADIUS * (a - lat[0]) * DEG]);
}

/**
 * Draws the route's shape into `host`: `geo` = {x, lat, lon} per node [m, deg, deg]; `marks` =
 * {stops: [x…], signals: [x…]} drawn on it. North up, aspect kept, start and end marked, a
 * scale bar in km.
 */
export function drawRouteMap(host, geo, marks = {}) {
  host.innerHTML = "";
  const W = widthOf(host), H = Math.min(360, Math.max(220, Math.round(W * 0.5)));
  const pad = 28;
  const pts = project(geo.lat, geo.lon);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const [e, n] of pts) { x0 = Math.min(x0, e); x1 = Math.max(x1, e); y0 = Math.min(y0, n); y1 = Math.max(y1, n); }
  const dx = Math.max(x1 - x0, 1), dy = Math.max(y1 - y0, 1);
  const s = Math.min((W - 2 * pad) / dx, (H - 2 * pad - 18) / dy); // px per m, the same both ways
  const cx = W / 2, cy = (H - 18) / 2, mx = (x0 + x1) / 2, my = (y0 + y1) / 2;
  const P = ([e, n]) => [cx + (e - mx) * s, cy - (n - my) * s];
  const len = geo.x[geo.x.length - 1];
  const label = `Route shape from its coordinates (north up, ${(len / 1000).toFixed(2)} km, about ${(dx / 1000).toFixed(1)} km east–west by ${(dy / 1000).toFixed(1)} km north–south)` +
    `${marks.stops?.length ? `, ${marks.stops.length} stops` : ""}${marks.signals?.length ? `, ${marks.signals.length} traffic signals` : ""}`;
  const svg = el("svg", { viewBox: `0 0 ${W} ${H}`, width: "100%", role: "img", "aria-label": label, class: "route-map" }, el("title", {}, label));
  const idx = thin(pts.length, 2000);
  svg.append(el("polyline", { class: "route-line", points: idx.map((i) => P(pts[i]).map((v) => v.toFixed(1)).join(",")).join(" "), fill: "none" }));
  const at = (x) => { const e = lerp(geo.x, pts.map((p) => p[0]), x), n = lerp(geo.x, pts.map((p) => p[1]), x); return P([e, n]); };
  for (const x of marks.signals ?? []) { const [px, py] = at(x); svg.append(el("circle", { class: "map-signal", cx: px.toFixed(1), cy: py.toFixed(1), r: 3 })); }
  for (const x of marks.stops ?? []) { const [px, py] = at(x); svg.append(el("rect", { class: "map-stop", x: (px - 3).toFixed(1), y: (py - 3).toFixed(1), width: 6, height: 6 })); }
  const [sx, sy] = P(pts[0]), [ex, ey] = P(pts[pts.length - 1]);
  svg.append(el("circle", { class: "map-start", cx: sx.toFixed(1), cy: sy.toFixed(1), r: 6 }), el("text", { x: (sx + 9).toFixed(1), y: (sy + 4).toFixed(1), class: "map-text" }, "start"));
  svg.append(el("rect", { class: "map-end", x: (ex - 5).toFixed(1), y: (ey - 5).toFixed(1), width: 10, height: 10 }), el("text", { x: (ex + 9).toFixed(1), y: (ey + 4).toFixed(1), class: "map-text" }, "end"));
  // Scale bar: a round length near a quarter of the drawing's width.
  const bar = niceBelow((0.25 * (W - 2 * pad)) / s);
  const bx = pad, by = H - 12, bw = bar * s;
  svg.append(el("g", { class: "scale-bar", "data-metres": bar },
    el("line", { x1: bx, y1: by, x2: (bx + bw).toFixed(1), y2: by }),
    el("line", { x1: bx, y1: by - 5, x2: bx, y2: by + 1 }), el("line", { x1: (bx + bw).toFixed(1), y1: by - 5, x2: (bx + bw).toFixed(1), y2: by + 1 }),
    el("text", { x: (bx + bw + 6).toFixed(1), y: by + 4, class: "map-text" }, `${fmtTick(bar / 1000)} km`)));
  svg.append(el("g", { class: "north" }, el("path", { d: `M ${W - 20} ${pad + 14} L ${W - 14} ${pad + 26} L ${W - 20} ${pad + 22} L ${W - 26} ${pad + 26} Z` }),
    el("text", { x: W - 20, y: pad + 10, "text-anchor": "middle", class: "map-text" }, "N")));
  Object.assign(svg.dataset, { points: String(pts.length), scaleMetres: String(bar), pxPerMetre: String(s) });
  host.append(svg, legend([
    { label: "route", swatch: "line", className: "route-line" },
    { label: "start", swatch: "dot", className: "map-start" },
    { label: "end", swatch: "square", className: "map-end" },
    ...(marks.stops?.length ? [{ label: "stops", swatch: "square", className: "map-stop" }] : []),
    ...(marks.signals?.length ? [{ label: "traffic signals", swatch: "dot", className: "map-signal" }] : []),
    { label: `scale bar ${fmtTick(bar / 1000)} km`, swatch: "line", className: "scale" },
  ]));
  return svg;
}

/**
 * The distance–time diagram: time t [s] across, distance x [km] up. `d` = {
 *   trajectory: [[t, x], …] the plan (holds at stops included),
 *   signals: route signals [{x, cycle, greenStart, greenDuration}] (their red phases as bands),
 *   crossings: the plan's [{x, time, greenStart, greenEnd}] (marked),
 *   stops: route stops (numbers or {x, dwell, …}; marked where the plan reaches them),
 *   recorded: {t, x} a recorded run (optional), realised: {t, x} the closed loop (optional) }.
 * Returns the red bands drawn, per signal.
 */
export function drawDistanceTime(host, d) {
  host.innerHTML = "";
  const W = widthOf(host), H = Math.min(640, 380 + 8 * (d.signals?.length ?? 0));
  const m = { l: 58, r: 14, t: 12, b: 42 };
  const lines = [d.trajectory, d.recorded && zip(d.recorded), d.realised && zip(d.realised)].filter(Boolean);
  let T = 0, L = 0;
  for (const ln of lines) for (const [t, x] of ln) { if (t > T) T = t; if (x > L) L = x; }
  for (const s of d.signals ?? []) L = Math.max(L, s.x);
  T = T > 0 ? T : 1; L = L > 0 ? L : 1;
  const X = (t) => m.l + (t / T) * (W - m.l - m.r);
  const Y = (x) => H - m.b - (x / L) * (H - m.t - m.b);
  const signals = d.signals ?? [];
  const bands = signals.map((s) => redPhases(s, 0, T));
  const nBands = bands.reduce((a, b) => a + b.length, 0);
  const stops = (d.stops ?? []).map(stopEntry);
  const label = `Distance against time: the planned trajectory over ${fmtTick(T)} s and ${fmtTick(L / 1000)} km` +
    `${signals.length ? `, the red phases of ${signals.length} traffic signals (${nBands} bands)` : ""}` +
    `${stops.length ? `, ${stops.length} stops` : ""}${d.recorded ? ", the recorded run" : ""}${d.realised ? ", the closed loop" : ""}`;
  const svg = el("svg", { viewBox: `0 0 ${W} ${H}`, width: "100%", role: "img", "aria-label": label, class: "dt" }, el("title", {}, label));
  // Axes with ticks and labels (units in the labels).
  const ax = el("g", { class: "axes" });
  for (const t of ticks(0, T, Math.max(3, Math.floor(W / 110)))) {
    ax.append(el("line", { class: "grid", x1: X(t).toFixed(1), x2: X(t).toFixed(1), y1: m.t, y2: H - m.b }),
      el("text", { x: X(t).toFixed(1), y: H - m.b + 16, "text-anchor": "middle" }, fmtTick(t)));
  }
  for (const km of ticks(0, L / 1000, 6)) {
    const y = Y(km * 1000).toFixed(1);
    ax.append(el("line", { class: "grid", x1: m.l, x2: W - m.r, y1: y, y2: y }), el("text", { x: m.l - 6, y: Number(y) + 4, "text-anchor": "end" }, fmtTick(km)));
  }
  ax.append(el("rect", { class: "frame", x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, fill: "none" }),
    el("text", { class: "axis-label", x: (m.l + W - m.r) / 2, y: H - 6, "text-anchor": "middle" }, "time t [s]"),
    el("text", { class: "axis-label", x: 14, y: (m.t + H - m.b) / 2, "text-anchor": "middle", transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})` }, "distance x [km]"));
  svg.append(ax);
  // Each signal: a thin green row, its red phases as bands over it (thinner where signals are
  // close together, so that neighbours stay apart).
  const ys = signals.map((s) => Y(s.x)).sort((a, b) => a - b);
  let gap = Infinity;
  for (let i = 1; i < ys.length; i++) if (ys[i] - ys[i - 1] > 0.5) gap = Math.min(gap, ys[i] - ys[i - 1]);
  const bh = Math.max(2, Math.min(5, 0.7 * gap));
  const sg = el("g", { class: "signals" });
  signals.forEach((s, i) => {
    const y = Y(s.x);
    sg.append(el("line", { class: "signal-row", x1: m.l, x2: W - m.r, y1: y.toFixed(1), y2: y.toFixed(1), "data-signal": i, "data-x": s.x }));
    for (const [a, b] of bands[i]) {
      sg.append(el("rect", { class: "red", x: X(a).toFixed(2), y: (y - bh / 2).toFixed(2), width: Math.max(0.5, X(b) - X(a)).toFixed(2), height: bh.toFixed(2),
        "data-signal": i, "data-x": s.x, "data-from": a, "data-to": b }));
    }
  });
  svg.append(sg);
  const poly = (pts, cls) => {
    const idx = thin(pts.length, 4000);
    return el("polyline", { class: cls, fill: "none", points: idx.map((k) => `${X(pts[k][0]).toFixed(1)},${Y(pts[k][1]).toFixed(1)}`).join(" "), "data-points": pts.length });
  };
  // The plan under the closed loop (which follows it closely), the recorded run under both.
  if (d.recorded) svg.append(poly(zip(d.recorded), "recorded"));
  svg.append(poly(d.trajectory, "planned"));
  if (d.realised) svg.append(poly(zip(d.realised), "realised"));
  // Stops where the plan reaches them (its dwell is the hold of the line); crossings of signals.
  const mk = el("g", { class: "marks" });
  for (const st of stops) {
    const t = timeAt(d.trajectory, st.x);
    if (t === null) continue;
    const px = X(t), py = Y(st.x);
    const r = stops.length > 12 ? 4.5 : 6;
    mk.append(el("path", { class: "stop-marker", d: `M ${(px - r).toFixed(1)} ${py.toFixed(1)} L ${px.toFixed(1)} ${(py - r).toFixed(1)} L ${(px + r).toFixed(1)} ${py.toFixed(1)} L ${px.toFixed(1)} ${(py + r).toFixed(1)} Z`,
      "data-x": st.x, "data-time": t, "data-dwell": st.dwell }));
  }
  (d.crossings ?? []).forEach((c, i) => {
    mk.append(el("circle", { class: "crossing", cx: X(c.time).toFixed(1), cy: Y(c.x).toFixed(1), r: 3, "data-signal": i, "data-x": c.x, "data-time": c.time,
      "data-green-start": c.greenStart, "data-green-end": c.greenEnd }));
  });
  svg.append(mk);
  Object.assign(svg.dataset, { bands: String(nBands), signals: String(signals.length), stops: String(stops.length), crossings: String((d.crossings ?? []).length), horizon: String(T) });
  host.append(svg, legend([
    { label: "plan", swatch: "line", className: "planned" },
    ...(d.realised ? [{ label: "realised, closed loop", swatch: "line", className: "realised" }] : []),
    ...(d.recorded ? [{ label: "recorded run", swatch: "dash", className: "recorded" }] : []),
    ...(signals.length ? [{ label: "red phase of a traffic signal", swatch: "band", className: "red" }, { label: "green", swatch: "line", className: "signal-row" }] : []),
    ...((d.crossings ?? []).length ? [{ label: "plan crosses a signal", swatch: "dot", className: "crossing" }] : []),
    ...(stops.length ? [{ label: "stop (the plan holds there for its dwell)", swatch: "square", className: "stop-marker" }] : []),
  ]));
  host.dataset.bands = String(nBands);
  return bands;
}

/** {t, x} arrays as [[t, x], …]. */
function zip(run) {
  const n = Math.min(run.t.length, run.x.length);
  const out = new Array(n);
  for (let i = 0; i < n; i++) out[i] = [run.t[i], run.x[i]];
  return out;
}
