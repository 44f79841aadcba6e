// The built-in case bus185 (Singapore bus route 185: 15.9 km, 34 fixed-time signals, stops with
// dwell, a recorded run) in Debian Chromium: chosen with its button and planned at the recorded
// run's time with the case's own model; the distance–time diagram draws every signal's red
// phases over the plan's horizon, the plan crosses every signal outside them (both the plan's
// reported crossings and the drawn line at each signal's position), holds at each stop for its
// dwell, and the recorded run is drawn beside it. Screenshot: docs/screenshots/.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { start } from "./harness.mjs";
import { trajectory, timeAt, redPhases } from "../../www/js/signals.js";

const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
eco.initSync({ module: readFileSync(new URL("../../pkg/ecodrive_bg.wasm", import.meta.url)) });
const docs = new URL("../../docs/screenshots/", import.meta.url).pathname;
const bus = eco.cases().find((c) => c.id === "bus185");

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 180_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 300_000 });

// Green by the definition: t in [greenStart + k·cycle, greenStart + k·cycle + greenDuration] for an integer k.
const green = (s, t, tol = 0) => {
  const k = Math.floor((t - s.greenStart) / s.cycle);
  return [k - 1, k, k + 1].some((j) => t >= s.greenStart + j * s.cycle - tol && t <= s.greenStart + j * s.cycle + s.greenDuration + tol);
};

test("bus185: planned with its own model at the recorded time; the distance–time diagram's red bands, and the plan threading the greens", async () => {
  assert.ok(bus, "the package has the case bus185");
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
  assert.equal(await h.page.isVisible("#use-bus"), true, "the case has its button");
  await h.page.click("#use-bus");
  await h.page.waitForFunction(() => document.getElementById("route-summary").textContent.includes("case bus185"), null, { timeout: 60_000 });
  await h.page.waitForFunction(() => document.querySelector("#chart-dt svg polyline.planned") && document.getElementById("plan-status").dataset.status, null, { timeout: 300_000 });
  await idle();
  const status = await h.page.getAttribute("#plan-status", "data-status");
  assert.equal(status, "optimal", await h.page.textContent("#plan-status"));
  const T = bus.recorded.t[bus.recorded.t.length - 1];
  assert.ok(Math.abs((await h.page.evaluate(() => Number(document.querySelector('[data-kpi="finalTime"]').dataset.value))) - T) < 1e-6, "planned at the recorded run's time");
  assert.match(await h.page.textContent("#fit-summary"), /No log to fit/);
  assert.match(await h.page.textContent("#route-summary"), new RegExp(`${bus.route.signals.length} traffic signals`));

  const st = await h.page.evaluate(() => window.__ecoDebug.state());
  const signals = bus.route.signals;
  assert.equal(st.route.signals.length, signals.length, "the route planned has the case's signals");
  assert.equal(st.plan.signals.length, signals.length, "the plan reports a crossing per signal");

  // The drawn bands, per signal, from the DOM.
  const drawn = await h.page.$$eval("#chart-dt svg rect.red", (rs) => rs.map((r) => [Number(r.dataset.signal), Number(r.dataset.x), Number(r.dataset.from), Number(r.dataset.to)]));
  const horizon = Number(await h.page.getAttribute("#chart-dt svg", "data-horizon"));
  assert.ok(drawn.length > signals.length, `${drawn.length} red bands drawn for ${signals.length} signals`);
  assert.equal(Number(await h.page.getAttribute("#chart-dt svg", "data-bands")), drawn.length);
  const bands = signals.map(() => []);
  for (const [i, x, a, b] of drawn) { assert.equal(x, signals[i].x, "a band at its signal's position"); bands[i].push([a, b]); }
  signals.forEach((s, i) => {
    assert.ok(bands[i].length > 0, `signal ${i} at ${s.x} m has red bands`);
    // Each band is red by the signal's definition and the bands are all its reds over the horizon.
    for (const [a, b] of bands[i]) assert.ok(!green(s, (a + b) / 2), `signal ${i}: band ${a}…${b} s is red`);
    const red = bands[i].reduce((acc, [a, b]) => acc + (b - a), 0);
    const expect = redPhases(s, 0, horizon).reduce((acc, [a, b]) => acc + (b - a), 0);
    assert.ok(Math.abs(red - expect) < 1e-6 && red > 0, `signal ${i}: ${red} s of red drawn`);
  });
  // The plan's reported crossings lie outside the drawn red bands of their signal (and on a
  // green by the definition) …
  const inside = (list, t) => list.some(([a, b]) => t > a + 1e-6 && t < b - 1e-6);
  st.plan.signals.forEach((c, i) => {
    assert.ok(Math.abs(c.x - signals[i].x) < 1e-6);
    assert.ok(!inside(bands[i], c.time), `crossing of signal ${i} at ${c.time} s inside a red band`);
    assert.ok(green(signals[i], c.time, 1e-6), `crossing of signal ${i} at ${c.time} s on green`);
  });
  // … and so does the drawn line (the plan's arrival times, holds included) at each signal.
  const pts = trajectory(st.plan);
  signals.forEach((s, i) => {
    const t = timeAt(pts, s.x);
    assert.ok(Math.abs(t - st.plan.signals[i].time) < 0.5, `signal ${i}: the line passes at ${t} s, the plan says ${st.plan.signals[i].time} s`);
    assert.ok(!inside(bands[i], t), `signal ${i}: the line passes at ${t} s, inside a red band`);
  });
  // The markers of the crossings are the plan's.
  const marks = await h.page.$$eval("#chart-dt svg circle.crossing", (cs) => cs.map((c) => Number(c.dataset.time)));
  assert.deepEqual(marks, st.plan.signals.map((c) => c.time));

  // Stops: each marked, the line holding there for the stop's dwell.
  const stops = bus.route.stops.map((s) => (typeof s === "number" ? { x: s, dwell: 0 } : s));
  const stopMarks = await h.page.$$eval("#chart-dt svg .stop-marker", (l) => l.map((e) => [Number(e.dataset.x), Number(e.dataset.dwell)]));
  assert.deepEqual(stopMarks, stops.map((s) => [s.x, s.dwell]));
  assert.ok(st.plan.dwell && st.plan.dwell.length === st.plan.x.length, "the plan gives its dwell per node");
  for (const s of stops) {
    const j = st.plan.x.findIndex((x) => Math.abs(x - s.x) < 1e-6);
    assert.ok(j > 0, `the stop at ${s.x} m is a node`);
    assert.ok(Math.abs(st.plan.dwell[j] - s.dwell) < 1e-9, `dwell ${st.plan.dwell[j]} s at ${s.x} m`);
    const held = pts.findIndex((p, k) => k > 0 && pts[k - 1][1] === s.x && p[1] === s.x);
    assert.ok(held > 0 && Math.abs(pts[held][0] - pts[held - 1][0] - s.dwell) < 1e-9, `the line holds ${s.dwell} s at ${s.x} m`);
  }
  // The recorded run beside the plan, named in the legend.
  assert.equal(Number(await h.page.getAttribute("#chart-dt svg polyline.recorded", "data-points")), bus.recorded.t.length);
  const legend = await h.page.$$eval("#chart-dt .legend li", (l) => l.map((e) => e.textContent.trim()));
  for (const l of ["plan", "recorded run", "red phase of a traffic signal"]) assert.ok(legend.includes(l), `legend: ${legend.join(" | ")}`);
  await h.page.waitForFunction(() => document.querySelector("#chart-dt svg polyline.realised"), null, { timeout: 300_000 });
  await idle();
  await h.page.locator("#chart-dt").screenshot({ path: `${docs}09-bus185-distance-time.png` });
});

test("bus185 survives a reload: the same case, its signals and stops, planned again", async () => {
  const before = await h.page.evaluate(() => window.__ecoDebug.state());
  await h.page.reload();
  await ready();
  await h.page.waitForFunction(() => document.querySelector("#chart-dt svg polyline.planned") && document.getElementById("plan-status").dataset.status, null, { timeout: 300_000 });
  await idle();
  assert.match(await h.page.textContent("#route-summary"), /case bus185/);
  const after = await h.page.evaluate(() => window.__ecoDebug.state());
  assert.deepEqual(after.route.signals, before.route.signals);
  assert.deepEqual(after.route.stops, before.route.stops);
  assert.equal(after.plan.finalTime, before.plan.finalTime);
  assert.ok(Number(await h.page.getAttribute("#chart-dt svg", "data-bands")) > 0);
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
