// Section 3: the route. A table of speed-limit segments (insert, split, remove) with the
// route's slope kept beside it (saved, so a reload plans the same route), stops, limits; the
// log's own trip as the route (tripFromLog); an imported CSV/JSON/GPX/GeoJSON route.
import { store } from "./store.js";
import { $, run, showError, fixed, KMH, KWH } from "./util.js";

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

/** Makes `route` (a case's or an imported one) the route table, its slope and stops. */
export function setRouteFrom(route, name) {
  saved.segments = segmentsFromRoute(route);
  saved.slope = slopeOf(route);
  saved.stops = route.stops?.length ? Array.from(route.stops).join(", ") : "";
  saved.routeName = name;
  saved.tripRoute = false;
  live.trip = null;
  saved.slopeSource = "file";
  syncRouteControls();
}

/** The trip of the current log as the route (segments, slope, stops) and its recorded energy. */
export async function useTrip() {
  if (!live.log) return false;
  let trip;
  try { trip = await run("tripFromLog", [live.log, {}]); } catch (e) { showError("route-error", e); return false; }
  live.trip = trip;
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
}

export function routeSummary() {
  const segs = saved.segments ?? [];
  const len = segs.length ? segs[segs.length - 1].to : 0;
  const t = saved.tripRoute ? saved.trip : null;
  $("route-summary").textContent = `Route: ${saved.routeName ?? "case A"}, ${fixed(len / 1000, 2)} km, ${segs.length} limit segments, ` +
    `${saved.slope?.length ? `slope at ${saved.slope.length} points` : "flat"}` +
    (t ? `; recorded ${fixed(t.duration, 0)} s of which ${fixed(t.dwellTime, 0)} s at rest, so T_f = ${fixed(t.movingTime, 1)} s in motion` +
      (t.recordedMovingEnergy === null ? ", no battery power recorded" : `; recorded battery energy ${fixed(t.recordedMovingEnergy / KWH, 3)} kWh in motion (${fixed(t.recordedEnergy / KWH, 3)} kWh in all)`) : "") + ".";
}

function changed() { store.save(); routeSummary(); }

export function renderSegments() {
  const tb = $("limits-table").tBodies[0];
  tb.innerHTML = "";
  (saved.segments ?? []).forEach((s, i) => {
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
  renderSegments(); changed();
}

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
  const key = JSON.stringify(doc);
  if (key !== live.routeKey) { live.routeKey = key; live.routeRev += 1; }
  live.route = route;
  showError("route-error", null);
  return true;
}

/** An imported route file (CSV, JSON, GPX, GeoJSON through parseRoute). */
export async function importRoute(file) {
  const r = await run("parseRoute", [await file.text(), {}]);
  setRouteFrom(r, file.name);
  store.save();
  const warn = (r.warnings ?? []).map((w) => w.message).join("; ");
  if (warn) $("route-summary").textContent += ` Import notes: ${warn}.`;
  return r;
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
