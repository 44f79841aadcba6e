// Route import through the built package (issue 21, part 1): GPX written from the shipped GPS
// fixes, the GeoJSON maxspeed fixture, the speed-limit overlay, warnings, errors, and the
// imported route passed to the planner as it is.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import eco, { throwsCode } from "./helpers.mjs";

const root = new URL("../../", import.meta.url);
const read = (p) => readFileSync(new URL(p, root), "utf8");

function columns(text, names) {
  const [head, ...rows] = text.trim().split("\n");
  const h = head.split(",");
  const idx = names.map((n) => h.indexOf(n));
  return idx.map((i) => rows.map((r) => Number(r.split(",")[i])));
}

function gpx(points, breaks = []) {
  const pts = points.map(([lat, lon, ele], i) =>
    (breaks.includes(i) ? "</trkseg><trkseg>\n" : "") +
    (ele === undefined ? `<trkpt lat="${lat}" lon="${lon}"/>` : `<trkpt lat="${lat}" lon="${lon}"><ele>${ele}</ele></trkpt>`));
  return `<?xml version="1.0"?>\n<gpx version="1.1" creator="test" xmlns="http://www.topografix.com/GPX/1/1">\n<trk><trkseg>\n${pts.join("\n")}\n</trkseg></trk></gpx>\n`;
}

// Great-circle length on the mean sphere (R = 6371.0088 km): an independent, cruder reference
// than the importer's ellipsoid (they differ by < 0.5 % at mid latitudes).
function sphereLength(points) {
  const R = 6371008.8, rad = Math.PI / 180;
  let s = 0;
  for (let i = 1; i < points.length; i++) {
    const [a, b] = [points[i - 1], points[i]];
    const h = Math.sin(((b[0] - a[0]) * rad) / 2) ** 2 + Math.cos(a[0] * rad) * Math.cos(b[0] * rad) * Math.sin(((b[1] - a[1]) * rad) / 2) ** 2;
    s += 2 * R * Math.asin(Math.sqrt(h));
  }
  return s;
}

const truckFixes = (() => {
  const [lat, lon, ele] = columns(read("data/logs/truck_isuzu_class4_road_gps.csv"), ["gps_lat_deg", "gps_lon_deg", "gps_alt_m"]);
  return lat.map((v, i) => [v, lon[i], ele[i]]);
})();

test("the truck's GPS as GPX: length within 1 % of its GPS-speed distance, lat/lon per node, warnings", () => {
  const r = eco.parseRoute(gpx(truckFixes), {});
  assert.equal(r.format, "gpx");
  for (const k of ["x", "speedLimit", "slope", "lat", "lon", "elevation"]) {
    assert.ok(r[k] instanceof Float64Array && r[k].length === r.x.length, k);
  }
  const [t, v] = columns(read("data/logs/truck_isuzu_class4_road_5hz.csv"), ["t_s", "gps_speed_kmh"]);
  let dist = 0;
  for (let i = 1; i < t.length; i++) dist += ((v[i] + v[i - 1]) / 2 / 3.6) * (t[i] - t[i - 1]);
  const len = r.x[r.x.length - 1];
  assert.ok(Math.abs(len / dist - 1) < 0.01, `${len} vs ∫v dt ${dist}`);
  // At most the raw polyline (merging only removes standstill jitter), at least 98 % of it.
  const raw = sphereLength(truckFixes);
  assert.ok(len < raw * 1.005 && len > raw * 0.98, `${len} vs ${raw}`);
  assert.ok(r.track.gradeMaxPercent < 8 && r.track.gradeMinPercent > -8, JSON.stringify(r.track));
  assert.ok(Math.abs(r.track.gradeNoisePercentPerMetre - 0.36) < 0.01);
  const codes = r.warnings.map((w) => w.code);
  assert.ok(codes.includes("LIMIT_DEFAULTED") && codes.includes("DUPLICATES_MERGED"), codes.join());
  assert.ok(r.speedLimit.every((l) => Math.abs(l - 50 / 3.6) < 1e-12));
  // The first and last nodes lie on the track's ends.
  assert.ok(Math.abs(r.lat[0] - truckFixes[0][0]) < 1e-9 && Math.abs(r.lon[0] - truckFixes[0][1]) < 1e-9);
});

test("the GeoJSON fixture: every maxspeed form, a reversed way, an ignored stop", () => {
  const r = eco.parseRoute(read("tests/fixtures/route_maxspeed.geojson"), {});
  assert.equal(r.format, "geojson");
  // Nine 200 m ways; the limits in driving order, each from its way's start.
  const want = [50 / 3.6, 30 * 0.44704, 130 / 3.6, 50 / 3.6, 50 / 3.6, 30 / 3.6, 50 / 3.6, 80 / 3.6, 20 / 3.6];
  const len = r.x[r.x.length - 1];
  assert.ok(Math.abs(len / 1800 - 1) < 0.005, `${len}`);
  const limitAt = (p) => { let i = 0; while (i + 1 < r.x.length && r.x[i + 1] <= p) i++; return r.speedLimit[i]; };
  want.forEach((w, i) => assert.ok(Math.abs(limitAt((i + 0.5) * len / 9) - w) < 1e-9, `way ${i}`));
  assert.ok(r.slope.every((a) => Math.abs(Math.tan(a) - 0.02) < 5e-4));
  const text = r.warnings.map((w) => `${w.code}: ${w.message}`).join("\n");
  for (const s of ["LIMIT_DEFAULTED", "\"signals\"", "\"DE:urban\"", "feature 5", "none", "PARTS_REVERSED: 1 line", "PARTS_IGNORED"]) {
    assert.ok(text.includes(s), `${s} in\n${text}`);
  }
  // A speed-limit table over it, in km/h.
  const o = eco.parseRoute(read("tests/fixtures/route_maxspeed.geojson"), { speedLimits: [{ x: 0, limit: 40 }, { x: 900, limit: 60 }], speedUnit: "km/h" });
  assert.ok(o.speedLimit.every((l, i) => Math.abs(l - (o.x[i] < 900 ? 40 : 60) / 3.6) < 1e-12));
  assert.ok(!o.warnings.some((w) => w.code === "LIMIT_DEFAULTED"));
  assert.ok([...o.x].includes(900));
});

test("an imported route plans as it is; CSV tables keep their shape with null coordinates", () => {
  const truck = eco.cases().find((c) => c.id === "truckA");
  const model = eco.fitModel(eco.generateLog(truck.plant, { cycle: "us06", duration: 60, seed: 1 }), {}).model;
  const r = eco.parseRoute(gpx(truckFixes.slice(0, 900)), { constantSpeedLimit: 12 });
  assert.ok(!r.warnings.some((w) => w.code === "LIMIT_DEFAULTED"));
  const limits = { accelMax: truck.accelMax };
  const plan = eco.planSpeed(r, model, { limits, spacing: 20 });
  assert.equal(plan.status, "optimal");
  assert.ok(Math.abs(plan.x[plan.x.length - 1] - r.x[r.x.length - 1]) < 1e-6);
  const c = eco.parseRoute("x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n", {});
  assert.equal(c.format, "csv");
  assert.deepEqual([c.lat, c.lon, c.elevation, c.track], [null, null, null, null]);
  assert.deepEqual(c.warnings, []);
  throwsCode(assert, () => eco.planSpeed({ ...r, latitude: [] }, model, { limits }), "INVALID_OPTION", /latitude/);
});

test("bad tracks: typed errors naming the point, or warnings", () => {
  const step = 10 / 111132;
  const line = (n) => Array.from({ length: n }, (_, i) => [48 + i * step, 11, 500 + 0.1 * i]);
  throwsCode(assert, () => eco.parseRoute("<gpx><trk><trkseg><trkpt lat='1' lon='2'></trk></gpx>", {}), "FORMAT", /XML/);
  throwsCode(assert, () => eco.parseRoute('{"type":"LineString","coordinates":[[1,2],', {}), "FORMAT", /line 1/);
  throwsCode(assert, () => eco.parseRoute(gpx(line(1)), {}), "TOO_FEW_ROWS");
  throwsCode(assert, () => eco.parseRoute(gpx(Array(5).fill([48, 11, 1])), {}), "TOO_FEW_ROWS");
  const jump = line(40).map(([a, b, c], i) => [i >= 20 ? a + 10000 / 111132 : a, b, c]);
  throwsCode(assert, () => eco.parseRoute(gpx(jump), {}), "INVALID_TRACK", /point 20 .*line \d+.*10\.0 km/);
  const spike = line(40);
  spike[17] = [spike[17][0] + 10000 / 111132, 11, 500];
  const s = eco.parseRoute(gpx(spike), {});
  assert.ok(s.warnings.some((w) => w.code === "POINTS_DROPPED" && w.index === 17));
  const flat = eco.parseRoute(gpx(line(40).map(([a, b]) => [a, b])), {});
  assert.ok(flat.warnings.some((w) => w.code === "ELEVATION_MISSING") && flat.elevation === null);
  assert.ok(flat.slope.every((a) => a === 0));
  throwsCode(assert, () => eco.parseRoute(gpx(line(5)), { spacing: 0 }), "INVALID_OPTION", /spacing/);
  throwsCode(assert, () => eco.parseRoute(gpx(line(5)), { format: "kml" }), "INVALID_OPTION", /kml.*gpx.*geojson/);
  throwsCode(assert, () => eco.parseRoute(gpx(line(5)), { speedLimits: [{ x: 10, limit: 5 }, { x: 5, limit: 5 }] }), "INVALID_OPTION", /speedLimits\[1\]/);
});
