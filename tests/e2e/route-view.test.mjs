// The route drawn and the distance–time diagram (issue 21 item 5), in Debian Chromium: the red
// phases of a signal (the page's pure module, tested here in Node against the definition of a
// signal's cycle); a GPX track dropped on the route area and a GeoJSON export chosen with the
// file input, each drawn from its coordinates (north up, aspect kept, start and end marked, a
// scale bar in km that measures the route) with its elevation and grade and its limits, and the
// import's notes listed; a route without coordinates drawn by its grade and limits; the
// distance–time diagram of a plan with stops; a reload keeps the imported shape; axe-core and
// a narrow screen with the new drawings. Screenshots: docs/screenshots/.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { start } from "./harness.mjs";
import { redPhases, trajectory, timeAt, insideBands } from "../../www/js/signals.js";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });
const docs = new URL("../../docs/screenshots/", import.meta.url).pathname;
const GPS = new URL("../../data/logs/bev_motives_road_001_urban_gps.csv", import.meta.url).pathname;
const GEOJSON = new URL("../fixtures/route_maxspeed.geojson", import.meta.url).pathname;

// The GPS fixes of the BEV urban trip 001 as a GPX 1.1 track (as tests/route_import.rs writes it).
const fixes = readFileSync(GPS, "utf8").trim().split("\n").slice(1).map((l) => l.split(",").map(Number));
const gpxText = `<?xml version="1.0" encoding="UTF-8"?>\n<gpx version="1.1" creator="ecodrive e2e" xmlns="http://www.topografix.com/GPX/1/1"><trk><name>BEV urban 001</name><trkseg>\n` +
  fixes.map(([, la, lo, el]) => `<trkpt lat="${la}" lon="${lo}"><ele>${el}</ele></trkpt>`).join("\n") + "\n</trkseg></trk></gpx>\n";

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 180_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 180_000 });
const planned = (n) => h.page.waitForFunction((k) => Number(document.getElementById("plan-numbers").dataset.planned ?? 0) > k &&
  ["optimal", "iterationLimit"].includes(document.getElementById("plan-status").dataset.status) && document.getElementById("busy").hidden, n, { timeout: 180_000 })
  .catch(async (e) => { throw new Error(`${e.message}: ${JSON.stringify(await h.page.evaluate(() => ["route-summary", "route-error", "plan-status", "busy", "log-error", "fit-error"].map((i) => [i, document.getElementById(i).textContent, document.getElementById(i).hidden]).concat([[document.getElementById("plan-numbers").dataset.planned]])))}`); });
const plannedCount = () => h.page.evaluate(() => Number(document.getElementById("plan-numbers").dataset.planned ?? 0));
const shot = (sel, name) => h.page.locator(sel).screenshot({ path: `${docs}${name}.png` });

// Green by the definition: t in [greenStart + k·cycle, greenStart + k·cycle + greenDuration] for an integer k.
const greenByDefinition = (s, t) => {
  const k = Math.floor((t - s.greenStart) / s.cycle);
  return [k - 1, k, k + 1].some((j) => t >= s.greenStart + j * s.cycle && t <= s.greenStart + j * s.cycle + s.greenDuration);
};

test("red phases: inside a band exactly where the signal is not green, clipped to the horizon", () => {
  let seed = 7;
  const rnd = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
  for (let n = 0; n < 200; n++) {
    const cycle = 20 + 120 * rnd();
    const s = { x: 100, cycle, greenStart: -500 + 1000 * rnd(), greenDuration: cycle * (0.05 + 0.9 * rnd()) };
    const T = 50 + 900 * rnd();
    const bands = redPhases(s, 0, T);
    for (let i = 0; i < bands.length; i++) {
      const [a, b] = bands[i];
      assert.ok(a >= 0 && b <= T && a < b, `band ${a}…${b} within [0, ${T}]`);
      if (i > 0) assert.ok(a > bands[i - 1][1], "bands in order, apart");
    }
    for (let k = 0; k <= 400; k++) {
      const t = (T * k) / 400;
      const red = bands.some(([a, b]) => t > a && t < b);
      const onEdge = bands.some(([a, b]) => Math.abs(t - a) < 1e-9 || Math.abs(t - b) < 1e-9);
      if (!onEdge) assert.equal(red, !greenByDefinition(s, t), `t = ${t} s, signal ${JSON.stringify(s)}`);
    }
  }
  // No red when the green lasts the whole cycle; red all the time without green.
  assert.deepEqual(redPhases({ x: 0, cycle: 60, greenStart: 3, greenDuration: 60 }, 0, 500), []);
  assert.deepEqual(redPhases({ x: 0, cycle: 60, greenStart: 3, greenDuration: 0 }, 0, 500), [[0, 500]]);
  // A negative k: the green of cycle −1 reaches into the horizon.
  assert.deepEqual(redPhases({ x: 0, cycle: 100, greenStart: 90, greenDuration: 30 }, 0, 200), [[20, 90], [120, 190]]);
});

test("the planned trajectory holds at a stop for its dwell; the time at a position is interpolated", () => {
  const plan = { x: [0, 100, 200, 300], t: [0, 10, 50, 85], dwell: [0, 0, 25, 0] };
  const pts = trajectory(plan);
  assert.deepEqual(pts, [[0, 0], [10, 100], [50, 200], [75, 200], [85, 300]]);
  assert.equal(timeAt(pts, 150), 30);
  assert.equal(timeAt(pts, 200), 50, "arrival, not departure");
  assert.equal(timeAt(pts, 250), 80, "after the hold");
  assert.equal(insideBands([[10, 20]], 15), true);
  assert.equal(insideBands([[10, 20]], 20), false, "the end of a red is green");
  assert.deepEqual(trajectory({ x: [0, 1], t: [0, 2] }), [[0, 0], [2, 1]], "no dwell field: no holds");
});

/** The route map's geometry as drawn: the polyline's points [px], start/end marker centres, scale. */
const mapGeometry = () => h.page.evaluate(() => {
  const svg = document.querySelector("#route-map svg");
  if (!svg) return null;
  const pts = svg.querySelector("polyline.route-line").getAttribute("points").trim().split(/\s+/).map((p) => p.split(",").map(Number));
  const start = svg.querySelector("circle.map-start"), end = svg.querySelector("rect.map-end");
  return {
    pts, role: svg.getAttribute("role"), label: svg.getAttribute("aria-label"), title: svg.querySelector("title")?.textContent ?? "",
    start: [Number(start.getAttribute("cx")), Number(start.getAttribute("cy"))],
    end: [Number(end.getAttribute("x")) + 5, Number(end.getAttribute("y")) + 5],
    scaleMetres: Number(svg.dataset.scaleMetres), pxPerMetre: Number(svg.dataset.pxPerMetre),
    scaleText: svg.querySelector(".scale-bar text").textContent,
    scaleLine: (() => { const l = svg.querySelector(".scale-bar line"); return Number(l.getAttribute("x2")) - Number(l.getAttribute("x1")); })(),
    legend: [...document.querySelectorAll("#route-map .legend li")].map((li) => li.textContent.trim()),
  };
});

// Distance on the WGS84 sphere of mean radius, east–west and north–south, between two fixes.
const R = 6371008.8, D = Math.PI / 180;
const offsets = (lat, lon, lat0, lon0, latm) => [R * (lon - lon0) * D * Math.cos(latm * D), R * (lat - lat0) * D];

test("a GPX track dropped on the route area: its shape north up with the aspect kept, a scale bar that measures it, elevation and grade, limits, notes", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
  const before = await plannedCount();
  const dt = await h.page.evaluateHandle((text) => {
    const d = new DataTransfer();
    d.items.add(new File([text], "bev_urban_001.gpx", { type: "application/gpx+xml" }));
    return d;
  }, gpxText);
  await h.page.dispatchEvent("#route-drop", "drop", { dataTransfer: dt });
  await h.page.waitForSelector("#route-map svg");
  await planned(before);
  const r = eco.parseRoute(gpxText, {});
  const g = await mapGeometry();
  assert.equal(g.role, "img");
  assert.ok(g.label.length > 20 && g.title === g.label, "aria-label and <title> describe the shape");
  // North up and the aspect kept: the drawn extent east–west over north–south is the track's.
  const lats = Array.from(r.lat), lons = Array.from(r.lon);
  const latm = lats.reduce((a, b) => a + b, 0) / lats.length;
  const en = lats.map((la, i) => offsets(la, lons[i], lats[0], lons[0], latm));
  const span = (a) => Math.max(...a) - Math.min(...a);
  const trueAspect = span(en.map((p) => p[0])) / span(en.map((p) => p[1]));
  const drawnAspect = span(g.pts.map((p) => p[0])) / span(g.pts.map((p) => p[1]));
  assert.ok(Math.abs(drawnAspect / trueAspect - 1) < 0.02, `aspect drawn ${drawnAspect} vs ${trueAspect}`);
  const north = lats.indexOf(Math.max(...lats)), south = lats.indexOf(Math.min(...lats));
  assert.ok(Math.abs(Math.min(...g.pts.map((p) => p[1])) - g.pts[Math.round(north * (g.pts.length - 1) / (lats.length - 1))][1]) < 3, "the northmost point is drawn at the top");
  assert.ok(g.pts[Math.round(south * (g.pts.length - 1) / (lats.length - 1))][1] > g.pts[Math.round(north * (g.pts.length - 1) / (lats.length - 1))][1], "south below north");
  // Start and end marked where the track starts and ends.
  assert.ok(Math.hypot(g.start[0] - g.pts[0][0], g.start[1] - g.pts[0][1]) < 1.5, "start marker on the first point");
  assert.ok(Math.hypot(g.end[0] - g.pts.at(-1)[0], g.end[1] - g.pts.at(-1)[1]) < 1.5, "end marker on the last point");
  // The scale bar measures the drawing: the drawn start–end distance at its scale is the track's.
  assert.match(g.scaleText, /^[0-9.]+ km$/);
  assert.ok(Math.abs(Number(g.scaleText.replace(" km", "")) * 1000 - g.scaleMetres) < 1e-6, "label = bar length");
  assert.ok(Math.abs(g.scaleLine - g.scaleMetres * g.pxPerMetre) < 0.2, "bar drawn at its length");
  const last = en.at(-1), first = en[0];
  const trueStartEnd = Math.hypot(last[0] - first[0], last[1] - first[1]);
  const drawnStartEnd = Math.hypot(g.end[0] - g.start[0], g.end[1] - g.start[1]) / g.pxPerMetre;
  assert.ok(trueStartEnd > 200 && Math.abs(drawnStartEnd / trueStartEnd - 1) < 0.02, `start–end ${drawnStartEnd} m drawn vs ${trueStartEnd} m`);
  for (const l of ["route", "start", "end"]) assert.ok(g.legend.includes(l), `legend has ${l}: ${g.legend}`);
  // Elevation (the track has it) and grade against distance; limits against distance.
  assert.equal(await h.page.getAttribute("#chart-profile", "data-elevation"), "1");
  assert.deepEqual((await h.page.getAttribute("#chart-profile", "data-series")).split("|"), ["elevation [m]", "grade [%]"]);
  assert.equal(await h.page.getAttribute("#chart-profile", "data-x-label"), "distance [km]");
  assert.equal(await h.page.getAttribute("#chart-limits", "data-y-label"), "speed limit [km/h]");
  assert.equal(Number(await h.page.getAttribute("#chart-limits", "data-points")), r.x.length);
  // The import's notes in words, one per warning of the package.
  const notes = await h.page.$$eval("#route-warnings li", (l) => l.map((e) => [e.dataset.code, e.textContent]));
  assert.deepEqual(notes.map((n) => n[0]), r.warnings.map((w) => w.code));
  assert.ok(notes.every(([, t]) => !t.includes("`")), "no code quotes in the notes");
  assert.match(notes.find((n) => n[0] === "LIMIT_DEFAULTED")[1], /50 km\/h.*speed-limit table/);
  assert.equal(await h.page.isVisible("#route-warnings-h"), true);
  // Planned on the imported route: the distance–time diagram reaches its end.
  const st = await h.page.evaluate(() => window.__ecoDebug.state());
  assert.ok(Math.abs(st.plan.x.at(-1) - r.x.at(-1)) < 1, "planned over the imported track");
  assert.equal(await h.page.getAttribute("#chart-dt svg", "data-bands"), "0", "no signals: no red bands");
  assert.match(await h.page.textContent("#route-summary"), /bev_urban_001\.gpx.*shape from its coordinates/);
  await shot("#route-section", "05-route-gpx-shape-profile");
});

test("the imported shape survives a reload", async () => {
  const g1 = await mapGeometry();
  await h.page.reload();
  await ready();
  await idle();
  const g2 = await mapGeometry();
  assert.ok(g2, "route map drawn after the reload");
  assert.equal(g2.pts.length, g1.pts.length);
  assert.equal(await h.page.$$eval("#route-warnings li", (l) => l.length), eco.parseRoute(gpxText, {}).warnings.length, "notes kept");
});

test("a GeoJSON export chosen with the file input: drawn east then north, its notes listed", async () => {
  const before = await plannedCount();
  await h.page.setInputFiles("#route-file", GEOJSON);
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("route_maxspeed.geojson"), null, { timeout: 60_000 });
  await planned(before);
  const r = eco.parseRoute(readFileSync(GEOJSON, "utf8"), {});
  const notes = await h.page.$$eval("#route-warnings li", (l) => l.map((e) => e.dataset.code));
  assert.deepEqual(notes, r.warnings.map((w) => w.code));
  assert.ok(notes.includes("PARTS_IGNORED") && notes.includes("LIMIT_DEFAULTED"));
  // The fixture's ways go east, then north: the end is right of and above the start.
  const g = await mapGeometry();
  assert.ok(g.end[0] > g.start[0] + 20 && g.end[1] < g.start[1] - 20, `start ${g.start}, end ${g.end}`);
  // Its limits, stepped as the package read them (50, 30 mph, none → 130 km/h, …).
  const lim = Array.from(r.speedLimit, (v) => Math.round(v * 3.6));
  assert.ok(lim.includes(130) && lim.includes(48), `limits ${[...new Set(lim)]}`);
  assert.equal(await h.page.getAttribute("#chart-profile", "data-elevation"), "1");
});

// A route table without coordinates: 8 km, 50 then 70 km/h, a gentle hill.
let csvRoute = "x_m,speed_limit_kmh,slope_pct\n";
for (let x = 0; x <= 8000; x += 100) csvRoute += `${x},${x < 2000 ? 50 : 70},${(2 * Math.sin(x / 1300)).toFixed(3)}\n`;

test("a route without coordinates: no shape, grade only, limits; the distance–time diagram marks its stops", async () => {
  let before = await plannedCount();
  await h.page.setInputFiles("#route-file", { name: "hill.csv", mimeType: "text/csv", buffer: Buffer.from(csvRoute) });
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("hill.csv"), null, { timeout: 60_000 });
  await planned(before);
  assert.equal(await h.page.isHidden("#route-map-figure"), true, "no coordinates: no shape");
  assert.equal(await h.page.$$eval("#route-warnings li", (l) => l.length), 0, "the import's notes went with it");
  assert.equal(await h.page.getAttribute("#chart-profile", "data-elevation"), "0");
  assert.equal(await h.page.getAttribute("#chart-profile", "data-y-label"), "grade [%]");
  before = await plannedCount();
  await h.page.fill("#stops", "3000, 6000");
  await h.page.click("#apply-route");
  // The stops raise T_min above the T_f kept: plan 2.56 % above the new T_min.
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status === "infeasible", null, { timeout: 60_000 });
  await idle();
  before = await plannedCount();
  await h.page.$eval("#tf-slider", (el) => { el.value = "2.56"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  await planned(before);
  const st = await h.page.evaluate(() => window.__ecoDebug.state());
  const marks = await h.page.$$eval("#chart-dt svg .stop-marker", (l) => l.map((e) => [Number(e.dataset.x), Number(e.dataset.time)]));
  assert.deepEqual(marks.map((m) => m[0]), [3000, 6000]);
  for (const [x, t] of marks) {
    const j = st.plan.x.findIndex((v) => Math.abs(v - x) < 1e-6);
    assert.ok(j > 0, `the stop at ${x} m is a grid node`);
    assert.ok(Math.abs(t - st.plan.t[j]) < 1e-6, `marked at the plan's arrival ${st.plan.t[j]} s, not ${t} s`);
  }
  // The planned line starts at (0, 0) and ends at (T_f, L), rising.
  const line = await h.page.$eval("#chart-dt svg polyline.planned", (e) => e.getAttribute("points").trim().split(/\s+/).map((p) => p.split(",").map(Number)));
  for (let i = 1; i < line.length; i++) assert.ok(line[i][0] >= line[i - 1][0] - 0.05 && line[i][1] <= line[i - 1][1] + 0.05, "time goes right, distance up");
  const svg = await h.page.$eval("#chart-dt svg", (e) => ({ role: e.getAttribute("role"), label: e.getAttribute("aria-label"), title: e.querySelector("title").textContent,
    axes: [...e.querySelectorAll(".axis-label")].map((t) => t.textContent), legend: [...document.querySelectorAll("#chart-dt .legend li")].map((l) => l.textContent.trim()) }));
  assert.equal(svg.role, "img");
  assert.ok(svg.title === svg.label && /2 stops/.test(svg.label), svg.label);
  assert.deepEqual(svg.axes, ["time t [s]", "distance x [km]"]);
  assert.ok(svg.legend.includes("plan") && svg.legend.some((l) => /^stop/.test(l)), svg.legend.join("|"));
  await h.page.waitForFunction(() => document.querySelector("#chart-dt svg polyline.realised"), null, { timeout: 120_000 });
  await shot("#plan-section", "06-distance-time-stops");
});

test("accessibility with the new drawings; a narrow screen has no horizontal overflow", async () => {
  await h.page.setInputFiles("#route-file", GEOJSON);
  await h.page.waitForSelector("#route-map svg");
  await idle();
  const axe = readFileSync(new URL("../../node_modules/axe-core/axe.min.js", import.meta.url), "utf8");
  const result = await h.page.evaluate(`${axe}; axe.run(document, { resultTypes: ["violations"] }).then((r) => r.violations.map((v) => ({ id: v.id, impact: v.impact, nodes: v.nodes.slice(0, 3).map((n) => n.target.join(" ")) })))`);
  const bad = result.filter((v) => v.impact === "serious" || v.impact === "critical");
  assert.deepEqual(bad, [], JSON.stringify(bad));
  await h.page.setViewportSize({ width: 375, height: 800 });
  await h.page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  const overflow = await h.page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 1, `horizontal overflow ${overflow}px at 375 px`);
  await h.page.setViewportSize({ width: 1280, height: 900 });
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
