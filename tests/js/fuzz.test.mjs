// Seeded mutation fuzzing of the JS API (every function but robustnessStudy: a mutation that
// drops its options runs the paper's whole study, 15–20 s a call; tests/robust.rs checks its bad
// options): each trial takes valid arguments, changes one or two
// fields (a number to NaN/±Infinity/0/−1/huge, an array to empty/short/reversed/wrong type, a
// string to empty/unknown, an object to null/[]), and calls the function. Every outcome must be a
// result or an ecodrive Error with a `code`: a panic or trap (RuntimeError) kills a user's wasm
// instance. Fixed seeds, so a failure reproduces; found the crashes fixed in 65c1ecf.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import eco from "./helpers.mjs";

const truck = eco.cases().find((c) => c.id === "truckA");
const car = eco.cases().find((c) => c.id === "carB");
const log = eco.generateLog(truck.plant, { cycle: "us06", duration: 60, seed: 1 });
const carLog = eco.generateLog(car.plant, { cycle: "udds", duration: 200, seed: 3 });
const fit = eco.fitModel(log, {});
const routeText = "x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n";
const route = eco.parseRoute(routeText, {});
const limits = { accelMax: truck.accelMax, inputMin: truck.inputLimits[0], inputMax: truck.inputLimits[1] };
const plan = eco.planSpeed(route, fit.model, { limits, spacing: 50 });
const ctrl = eco.designController(fit.model, { speedMin: 5, speedMax: 25 });
const c = structuredClone;
// Route import: a GPX track and the GeoJSON fixture, mutated as data (points, properties) and
// written out as text for each call, plus truncations of the texts.
const step = 10 / 111132;
const gpxDoc = { points: Array.from({ length: 30 }, (_, i) => [48 + i * step, 11 + (i % 3) * 1e-5, 500 + 0.2 * i]), breaks: [15] };
function gpxText(d) {
  const pts = Array.isArray(d?.points) ? d.points : [];
  const br = Array.isArray(d?.breaks) ? d.breaks : [];
  const body = pts.map((p, i) => (br.includes(i) ? "</trkseg><trkseg>" : "") +
    (Array.isArray(p) ? `<trkpt lat="${p[0]}" lon="${p[1]}">${p.length > 2 ? `<ele>${p[2]}</ele>` : ""}</trkpt>` : "<trkpt/>")).join("\n");
  return `<gpx version="1.1"><trk><trkseg>\n${body}\n</trkseg></trk></gpx>`;
}
const geojson = JSON.parse(readFileSync(new URL("../fixtures/route_maxspeed.geojson", import.meta.url), "utf8"));

// [function, trials, valid arguments]
const apis = [
  ["parseLog", 400, () => ["t,v,u\n0,1,2\n1,2,3\n2,3,4\n3,3,3\n", { columns: { time: "t", speed: "v", input: "u" } }]],
  // The shaft-power reader (issue 20): P = T·ω from a torque and an engine-speed column.
  ["parseLog", 200, () => ["t,v,torque_Nm,rpm\n0,1,20,700\n1,2,80,1500\n2,3,120,1800\n3,3,60,1600\n",
    { columns: { time: "t", speed: "v", input: "torque_Nm", engineSpeed: "rpm" }, inputKind: { kind: "power" }, powerFromTorqueSpeed: true }], (a) => a, "shaft power"],
  ["parseRoute", 400, () => [routeText, { stops: [500] }]],
  ["parseRoute", 300, () => [c(gpxDoc), { spacing: 10, elevationWindow: 200, maxGap: 5000, speedLimits: [{ x: 0, limit: 10 }, { x: 100, limit: 5 }] }], ([d, o]) => [gpxText(d), o], "GPX"],
  ["parseRoute", 300, () => [c(geojson), { unlimitedSpeed: 30, constantSpeedLimit: 12 }], ([d, o]) => [JSON.stringify(d), o], "GeoJSON"],
  ["fitModel", 100, () => [c(log), {}]],
  ["fitModel", 80, () => [c(log), { inputLag: "auto", selection: "heldOut", folds: 3, physicsChecks: true }], (a) => a, "new fit options"],
  ["fitEv", 30, () => [c(carLog), {}]],
  ["crossValidate", 10, () => [[{ name: "a", log: c(carLog) }, { name: "b", log: c(carLog) }], {}, {}]],
  ["validateModel", 150, () => [c(fit.model), c(log), {}]],
  ["generateLog", 200, () => [c(truck.plant), { cycle: "udds", duration: 30, seed: 2 }]],
  ["designController", 150, () => [c(fit.model), { speedMin: 5, speedMax: 25 }]],
  ["minimumTime", 100, () => [c(route), c(fit.model), { ...limits }, 50]],
  ["planSpeed", 100, () => [c(route), c(fit.model), { limits: { ...limits }, spacing: 50, finalTime: 1.1 * plan.minTime }]],
  ["sweepFinalTime", 30, () => [c(route), c(fit.model), { limits: { ...limits }, spacing: 50, slowdowns: [0, 0.05] }, undefined]],
  ["simulate", 150, () => [{ plant: c(truck.plant), model: c(fit.model), plan: c(plan), route: c(route), controller: c(ctrl), dt: 0.1, seed: 1 }]],
];

function rng(seed) {
  let s = seed >>> 0;
  return () => { s = (s * 1664525 + 1013904223) >>> 0; return s / 4294967296; };
}
function paths(o, pre = [], out = []) {
  if (o === null || o === undefined || typeof o !== "object") { out.push(pre); return out; }
  out.push(pre);
  if (ArrayBuffer.isView(o) || Array.isArray(o)) {
    const idx = [...new Set([0, 1, 2, o.length - 1].filter((i) => i >= 0 && i < o.length))];
    for (const i of idx) paths(o[i], [...pre, i], out);
  } else {
    for (const k of Object.keys(o)) paths(o[k], [...pre, k], out);
  }
  return out;
}
const get = (o, p) => p.reduce((a, k) => a?.[k], o);
function mutate(args, rnd) {
  const pick = (a) => a[Math.floor(rnd() * a.length)];
  const p = pick(paths(args).filter((q) => q.length > 0));
  const cur = get(args, p);
  let v;
  if (ArrayBuffer.isView(cur) || Array.isArray(cur)) {
    const a = Array.from(cur);
    v = pick([[], a.slice(0, 1), a.slice(0, 2), a.reverse(), new Float64Array(Math.max(0, a.length - 1)), null, "x", {}]);
  } else if (typeof cur === "number") {
    v = pick([NaN, Infinity, -Infinity, -1, 0, 1e308, -1e-300, 1e9, 0.5, 2 ** 31, -cur, cur * 1e6, cur + 1e-9]);
  } else if (typeof cur === "string") v = pick(["", "zz", cur + "x", 5, null]);
  else if (typeof cur === "boolean") v = pick([!cur, 0, "true", null]);
  else if (cur === null || cur === undefined) v = pick([0, NaN, "x", [], {}]);
  else v = pick([null, [], 0, "x", undefined]);
  get(args, p.slice(0, -1))[p.at(-1)] = v;
  const shown = Array.isArray(v) || ArrayBuffer.isView(v) ? `[length ${v.length}]` : String(v);
  return `${p.join(".")} = ${shown}`;
}

for (const [name, trials, base, call = (a) => a, label = ""] of apis) {
  test(`${name}${label && ` (${label})`}: ${trials} mutated calls give results or typed errors, never a crash`, () => {
    const rnd = rng(name.length * 7919 + trials);
    let typed = 0;
    for (let i = 0; i < trials; i++) {
      const args = base();
      const what = [mutate(args, rnd)];
      if (rnd() < 0.4) what.push(mutate(args, rnd));
      try {
        const r = eco[name](...call(args));
        if (name === "planSpeed" && r.status === "optimal") {
          assert.ok(Number.isFinite(r.energy) && r.v.every(Number.isFinite), `NaN plan reported optimal after ${what.join("; ")}`);
        }
      } catch (e) {
        assert.ok(e instanceof Error && typeof e.code === "string", `${name} crashed after ${what.join("; ")}: ${String(e).slice(0, 200)}`);
        typed++;
      }
    }
    assert.ok(typed > 0, "the mutations reached the input checks");
  });
}

test("parseRoute: truncated and spliced GPX and GeoJSON texts give routes or typed errors", () => {
  const texts = [gpxText(gpxDoc), JSON.stringify(geojson)];
  let typed = 0, n = 0;
  for (const t of texts) {
    for (let cut = 0; cut < t.length; cut += 13) {
      for (const s of [t.slice(0, cut), t.slice(0, cut) + t.slice(cut + 7), t.slice(cut)]) {
        n++;
        try { eco.parseRoute(s, {}); } catch (e) {
          assert.ok(e instanceof Error && typeof e.code === "string", `crash on ${JSON.stringify(s.slice(0, 80))}: ${e}`);
          typed++;
        }
      }
    }
  }
  assert.ok(typed > n / 2, `${typed} of ${n}`);
});
