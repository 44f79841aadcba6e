// Section 3: the route. A table of speed-limit segments (insert, split, remove) with the
// route's slope kept beside it (saved, so a reload plans the same route), stops, limits; the
// log's own trip as the route (tripFromLog); an imported CSV/JSON/GPX/GeoJSON route.
import { store } from "./store.js";
import { $, run, showError, fixed, interp, KMH, KWH } from "./util.js";
import { lineChart, clearChart } from "../charts.js";
import { drawRouteMap } from "./diagrams.js";
import { stopEntry } from "./signals.js";

const { saved, live } = store;

/** Piecewise-constant limits of a route → table rows (from, to, km/h). */
export function segmentsFromRoute(route) {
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

const slopeOf = (route) => Array.from(route.x, (x, i) => [x, route.slope[i]]);

const MAX_DRAWN = 2000;
const round = (x, d) => Math.round(x * 10 ** d) / 10 ** d;

/** The drawing fields of an imported route (x, lat, lon, elevation per node), thinned to at
 * most 2000 nodes and rounded (0.1 m, 1e-6 deg, 1 cm) so that the store keeps them; null
 * without coordinates. */
export function geometryOf(r) {
  if (!r.lat || !r.lon || r.lat.length < 2) return null;
  const n = r.lat.length, k = Math.max(1, Math.ceil(n / MAX_DRAWN));
  const idx = [];
  for (let i = 0; i < n; i += k) idx.push(i);
  if (idx[idx.length - 1] !== n - 1) idx.push(n - 1);
  return {
    x: idx.map((i) => round(r.x[i], 1)), lat: idx.map((i) => round(r.lat[i], 6)), lon: idx.map((i) => round(r.lon[i], 6)),
    elevation: r.elevation ? idx.map((i) => round(r.elevation[i], 2)) : null,
  };
}

/** Signals of a route as the store keeps them (null: none). */
const signalsOf = (route) => (route.signals?.length
  ? Array.from(route.signals, (s) => ({ x: s.x, cycle: s.cycle, greenStart: s.greenStart, greenDuration: s.greenDuration })) : null);

/**
 * Makes `route` (a case's or an imported one) the route table, its slope, stops (with their
 * dwell, if any) and signals; `extra.geometry` is its shape (geometryOf), `extra.warnings` the
 * import's notes.
 */
export function setRouteFrom(route, name, extra = {}) {
  saved.segments = segmentsFromRoute(route);
  saved.slope = slopeOf(route);
  const stops = Array.from(route.stops ?? [], stopEntry);
  saved.stops = stops.map((s) => s.x).join(", ");
  // Stops given as objects (dwell, time bounds) are kept as such, found again by position.
  saved.stopDetails = stops.some((s) => s.dwell > 0 || s.arriveAfter !== null || s.departBy !== null) ? stops : null;
  saved.signals = signalsOf(route);
  saved.geometry = extra.geometry ?? null;
  saved.routeWarnings = (extra.warnings ?? []).map((w) => ({ code: w.code, message: w.message }));
  saved.routeName = name;
  saved.tripRoute = false;
  live.trip = null;
  saved.slopeSource = "file";
  segmentStart = 0;
  syncRouteControls();
}

/** Forgets what belonged to an imported or built-in route (its shape, notes, signals, dwell). */
function forgetRouteExtras() {
  saved.geometry = null; saved.routeWarnings = []; saved.signals = null; saved.stopDetails = null;
}

/** The trip of the current log as the route (segments, slope, stops) and its recorded energy. */
export async function useTrip() {
  if (!live.log) return false;
  let trip;
  try { trip = await run("tripFromLog", [live.log, {}]); } catch (e) { showError("route-error", e); return false; }
  live.trip = trip;
  forgetRouteExtras();
  saved.segments = trip.segments.map((s) => ({ from: s.from, to: s.to, kmh: s.limitKmh }));
  saved.slope = Array.from(trip.slope, (p) => [p[0], p[1]]);
  saved.stops = Array.from(trip.stops, (x) => x.toFixed(1)).join(", ");
  saved.routeName = `the trip of ${saved.logName}`;
  saved.tripRoute = true;
  saved.trip = { movingTime: trip.movingTime, duration: trip.duration, dwellTime: trip.dwellTime, distance: trip.distance,
    recordedEnergy: trip.recordedEnergy, recordedMovingEnergy: trip.recordedMovingEnergy };
  saved.slopeSource = "file";
  // The vehicle's own limits as recorded: its input range and its accelerations.
  const u = live.log.u;
  let umin = Infinity, umax = -Infinity;
  for (const x of u) { if (x < umin) umin = x; if (x > umax) umax = x; }
  saved.limits = { ...(saved.limits ?? {}), inputMin: Number(umin.toPrecision(4)), inputMax: Number(umax.toPrecision(4)), accelMax: saved.limits?.accelMax ?? 1.5 };
  saved.tf = trip.movingTime;
  segmentStart = 0;
  syncRouteControls();
  store.save();
  return true;
}

export function syncRouteControls() {
  $("stops").value = saved.stops ?? "";
  $("slope-source").value = saved.slopeSource ?? "file";
  if (saved.limits) { $("accel-max").value = saved.limits.accelMax; $("input-min").value = saved.limits.inputMin; $("input-max").value = saved.limits.inputMax; }
  renderSegments();
  routeSummary();
  renderWarnings();
}

// What the page's user can do about an import note (the package's message says what happened).
const HINTS = {
  LIMIT_DEFAULTED: "Set the real limits in the speed-limit table below.",
  ELEVATION_MISSING: "The route is planned flat.",
  POINTS_DROPPED: "Check the track there: the dropped points looked like GPS jumps.",
  GAPS_FILLED: "The gaps are bridged by straight lines.",
};

/** An import note as the page says it: the package's message, quotes for its option names, and
 * what to do about it. */
export function noteInWords(w) {
  const m = w.message.replace(/`([^`]*)`/g, "“$1”").replace(/[.\s]+$/, "");
  return HINTS[w.code] ? `${m}. ${HINTS[w.code]}` : `${m}.`;
}

/** The import's notes in words (#route-warnings), one item each. */
export function renderWarnings() {
  const ul = $("route-warnings");
  ul.innerHTML = "";
  for (const w of saved.routeWarnings ?? []) {
    const li = document.createElement("li");
    li.textContent = noteInWords(w);
    li.dataset.code = w.code;
    ul.append(li);
  }
  ul.dataset.count = String((saved.routeWarnings ?? []).length);
  $("route-warnings-h").hidden = !(saved.routeWarnings ?? []).length;
}

export function routeSummary() {
  const segs = saved.segments ?? [];
  const len = segs.length ? segs[segs.length - 1].to : 0;
  const t = saved.tripRoute ? saved.trip : null;
  $("route-summary").textContent = `Route: ${saved.routeName ?? "case A"}, ${fixed(len / 1000, 2)} km, ${segs.length} limit segments, ` +
    `${saved.slope?.length ? `slope at ${saved.slope.length} points` : "flat"}` +
    `${saved.signals?.length ? `, ${saved.signals.length} traffic signals` : ""}` +
    `${saved.stopDetails?.length ? `, ${saved.stopDetails.length} stops with ${fixed(saved.stopDetails.reduce((a, s) => a + s.dwell, 0), 0)} s dwell in all` : ""}` +
    `${saved.geometry ? ", shape from its coordinates" : ""}` +
    (t ? `; recorded ${fixed(t.duration, 0)} s of which ${fixed(t.dwellTime, 0)} s at rest, so T_f = ${fixed(t.movingTime, 1)} s in motion` +
      (t.recordedMovingEnergy === null ? ", no battery power recorded" : `; recorded battery energy ${fixed(t.recordedMovingEnergy / KWH, 3)} kWh in motion (${fixed(t.recordedEnergy / KWH, 3)} kWh in all)`) : "") + ".";
}

function changed() { store.save(); routeSummary(); }

// Rows of the segment table shown at once: a trip of a whole day has thousands of segments, and
// as many rows of number inputs take seconds to lay out on the page's main thread.
export const SEGMENT_PAGE = 100;
let segmentStart = 0;

/** Shows the page of the segment table that holds segment `i` (0-based). */
export function showSegment(i) { segmentStart = Math.floor(Math.max(0, i) / SEGMENT_PAGE) * SEGMENT_PAGE; renderSegments(); }

function renderSegmentPager(n) {
  const nav = $("segments-pager");
  nav.hidden = n <= SEGMENT_PAGE;
  const last = Math.min(n, segmentStart + SEGMENT_PAGE);
  $("segments-range").textContent = `segments ${segmentStart + 1}–${last} of ${n}`;
  $("segments-prev").disabled = segmentStart === 0;
  $("segments-next").disabled = last >= n;
}

export function renderSegments() {
  const tb = $("limits-table").tBodies[0];
  tb.innerHTML = "";
  const all = saved.segments ?? [];
  if (segmentStart >= all.length) segmentStart = Math.max(0, Math.floor((all.length - 1) / SEGMENT_PAGE) * SEGMENT_PAGE);
  renderSegmentPager(all.length);
  all.forEach((s, i) => {
    if (i < segmentStart || i >= segmentStart + SEGMENT_PAGE) return;
    const r = tb.insertRow();
    for (const k of ["from", "to", "kmh"]) {
      const inp = document.createElement("input");
      inp.type = "number"; inp.step = "any"; inp.value = s[k]; inp.dataset.k = k; inp.dataset.i = i;
      inp.setAttribute("aria-label", `segment ${i + 1} ${k === "kmh" ? "limit [km/h]" : `${k} [m]`}`);
      inp.addEventListener("change", () => {
        saved.segments[i][k] = Number(inp.value);
        // Segments stay contiguous: moving an end moves the neighbour's start.
        if (k === "to" && saved.segments[i + 1]) saved.segments[i + 1].from = Number(inp.value);
        if (k === "from" && i > 0) saved.segments[i - 1].to = Number(inp.value);
        renderSegments(); changed();
      });
      r.insertCell().append(inp);
    }
    const cell = r.insertCell();
    const button = (text, label, fn) => {
      const b = document.createElement("button");
      b.type = "button"; b.className = "secondary"; b.textContent = text; b.setAttribute("aria-label", `${label} segment ${i + 1}`);
      b.addEventListener("click", () => { fn(); renderSegments(); changed(); });
      cell.append(b, " ");
    };
    button("split", "split", () => {
      const mid = Math.round((s.from + s.to) / 2 * 10) / 10;
      saved.segments.splice(i + 1, 0, { from: mid, to: s.to, kmh: s.kmh });
      s.to = mid;
    });
    button("insert after", "insert after", () => {
      const next = saved.segments[i + 1];
      if (next) { const mid = Math.round((next.from + next.to) / 2 * 10) / 10; saved.segments.splice(i + 1, 0, { from: s.to, to: mid, kmh: s.kmh }); next.from = mid; }
      else saved.segments.push({ from: s.to, to: s.to + 1000, kmh: s.kmh });
    });
    button("remove", "remove", () => {
      const [gone] = saved.segments.splice(i, 1);
      if (saved.segments[i]) saved.segments[i].from = i > 0 ? saved.segments[i - 1].to : 0;
      else if (saved.segments[i - 1]) saved.segments[i - 1].to = gone.to;
    });
  });
}

export function addSegment() {
  const last = saved.segments[saved.segments.length - 1];
  saved.segments.push({ from: last ? last.to : 0, to: (last ? last.to : 0) + 1000, kmh: 50 });
  showSegment(saved.segments.length - 1); changed();
}

export function pageSegments(step) { showSegment(segmentStart + step * SEGMENT_PAGE); }

function parseStops(text) {
  const out = [];
  for (const tok of text.split(/[,;\s]+/).filter((t) => t !== "")) {
    const x = Number(tok);
    if (!Number.isFinite(x)) throw new Error(`stops: "${tok}" is not a position in m (give numbers separated by commas)`);
    out.push(x);
  }
  return out;
}

/** Builds the route the table, its slope and the stops describe (parseRoute); false on error. */
export async function buildRoute() {
  const doc = { segments: saved.segments.map((s) => ({ from: s.from, to: s.to, limitKmh: s.kmh })) };
  if (saved.slopeSource !== "flat" && saved.slope?.length) doc.slope = saved.slope;
  saved.stops = $("stops").value;
  store.save();
  try {
    const stops = parseStops(saved.stops);
    if (stops.length) doc.stops = stops;
  } catch (e) { showError("route-error", e); return false; }
  let route;
  try { route = await run("parseRoute", [JSON.stringify(doc), { format: "json" }]); } catch (e) { showError("route-error", e); return false; }
  // Signals and stops with a dwell (a built-in case's) go on the route as the planner takes them.
  if (saved.signals?.length) route.signals = saved.signals;
  if (saved.stopDetails?.length && doc.stops) {
    route.stops = doc.stops.map((x) => saved.stopDetails.find((d) => Math.abs(d.x - x) < 1e-6) ?? x)
      .map((d) => (typeof d === "number" ? d : Object.fromEntries(Object.entries(d).filter(([, v]) => v !== null))));
  }
  const key = JSON.stringify([doc, route.signals ?? null, route.stops ?? null]);
  if (key !== live.routeKey) { live.routeKey = key; live.routeRev += 1; }
  live.route = route;
  showError("route-error", null);
  drawRoute(route);
  return true;
}

/** An imported route file (CSV, JSON, GPX, GeoJSON through parseRoute): its table, slope, stops,
 * shape and notes become the route's; drawn at once (also before a model is fitted). */
export async function importRoute(file) {
  const r = await run("parseRoute", [await file.text(), {}]);
  setRouteFrom(r, file.name, { geometry: geometryOf(r), warnings: r.warnings ?? [] });
  store.save();
  drawRoute(r);
  return r;
}

/**
 * Draws the route: its shape when it has coordinates (#route-map), the elevation (if known) and
 * grade against distance (#chart-profile), the speed limits against distance (#chart-limits).
 */
export function drawRoute(route) {
  const geo = saved.geometry;
  const fig = $("route-map-figure");
  const positions = (list) => Array.from(list ?? [], (s) => (typeof s === "number" ? s : s.x));
  if (geo) {
    fig.hidden = false;
    drawRouteMap($("route-map"), geo, { stops: positions(route.stops), signals: positions(route.signals ?? saved.signals) });
  } else {
    fig.hidden = true;
    $("route-map").innerHTML = "";
  }
  const km = Array.from(route.x, (x) => x / 1000);
  const grade = Array.from(route.slope, (a) => 100 * Math.tan(a));
  const prof = $("chart-profile");
  if (geo?.elevation) {
    const elev = Array.from(route.x, (x) => interp(geo.x, geo.elevation, x));
    lineChart(prof, "Elevation and grade along the route", "distance [km]", [km, elev, grade],
      [{ label: "elevation [m]", stroke: "#6d4c2f", width: 2 }, { label: "grade [%]", stroke: "#8e44ad", scale: "grade", width: 1 }],
      { yLabel: "elevation [m]", right: { scale: "grade", label: "grade [%]" } });
  } else {
    lineChart(prof, "Grade along the route (no elevation in this route)", "distance [km]", [km, grade],
      [{ label: "grade [%]", stroke: "#8e44ad", width: 1.5 }], { yLabel: "grade [%]" });
  }
  prof.dataset.elevation = geo?.elevation ? "1" : "0";
  lineChart($("chart-limits"), "Speed limits along the route", "distance [km]", [km, Array.from(route.speedLimit, (v) => v * KMH)],
    [{ label: "speed limit [km/h]", stroke: "#c0392b", width: 2, step: true }], { yLabel: "speed limit [km/h]" });
}

export function clearRouteDrawing() {
  $("route-map-figure").hidden = true;
  $("route-map").innerHTML = "";
  clearChart($("chart-profile")); clearChart($("chart-limits"));
}

export function limits() {
  saved.limits = { accelMax: Number($("accel-max").value), inputMin: Number($("input-min").value), inputMax: Number($("input-max").value) };
  store.saveSoon();
  return { ...saved.limits };
}

export function spacing() {
  const raw = $("spacing").value.trim();
  saved.spacing = raw === "" ? null : Number(raw);
  return saved.spacing ?? 10;
}
