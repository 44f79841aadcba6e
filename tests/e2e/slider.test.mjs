// The final-time slider in Debian Chromium: keyboard steps and a mouse drag re-plan in the
// worker (the newest request wins, stale ones are dropped), the KPIs follow (data-kpi /
// data-value in SI units), the closed loop follows once the slider rests; a final time below
// T_min clears the charts and shows the plan's reason; the sweep draws ≥ 30 slowdowns and can
// be cancelled. Prints the latency per slider step measured in the page (input event → KPI
// update); it is not asserted (target ≤ 100 ms).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { start, shotDir } from "./harness.mjs";

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

const ready = () => h.page.waitForFunction(() => document.body.dataset.ready === "1", null, { timeout: 120_000 });
const idle = () => h.page.waitForFunction(() => document.getElementById("busy").hidden, null, { timeout: 120_000 });
const kpi = (name) => h.page.$eval(`[data-kpi="${name}"]`, (el) => (el.dataset.value === "" ? null : Number(el.dataset.value)));
const stats = () => h.page.$eval("#plan-numbers", (el) => ({ ...el.dataset }));
/** Waits until the finalTime KPI shows the slider's final time; returns the slider's T_f. */
async function followed() {
  const tf = await h.page.evaluate(() => {
    const tmin = Number(document.querySelector('[data-kpi="minTime"]').dataset.value);
    return tmin * (1 + Number(document.getElementById("tf-slider").value) / 100);
  });
  await h.page.waitForFunction((t) => Math.abs(Number(document.querySelector('[data-kpi="finalTime"]').dataset.value) - t) < 1e-6 * t,
    tf, { timeout: 60_000 });
  return tf;
}
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

test("the page plans case A on the 10 m grid with the spatial method", async () => {
  await h.page.goto(h.origin + "/");
  await ready();
  await idle();
  assert.equal(await h.page.inputValue("#spacing"), "10");
  assert.match(await h.page.textContent("#plan-status"), /optimal \(spatial,/);
  const tmin = await kpi("minTime");
  assert.ok(tmin > 900 && tmin < 1100, `T_min ${tmin} s`);
  const tf = await kpi("finalTime");
  assert.ok(Math.abs(tf / tmin - 1.0256) < 1e-3, `T_f ${tf} s at +2.56 %`);
  const e = await kpi("plannedEnergy");
  assert.ok(e > 20 * 3.6e6 && e < 40 * 3.6e6, `energy ${e} J`);
  // 20 km at 10 m: 2001 node speeds drawn.
  assert.ok(Number(await h.page.getAttribute("#chart-speed", "data-points")) > 1900);
  assert.ok(await kpi("realisedEnergy") > 0, "the closed loop ran");
  const name = await h.page.$eval("#tf-slider", (el) => el.labels[0].textContent);
  assert.match(name, /T\s*f/);
  assert.match(await h.page.getAttribute("#tf-slider", "aria-valuetext"), /^\d+\.\d seconds, slowdown 2\.6 percent$/);
});

test("keyboard steps on the slider re-plan: T_f follows, the energy falls; latency printed", async () => {
  await h.page.focus("#tf-slider");
  const steps = [];
  let prev = { tf: await kpi("finalTime"), e: await kpi("plannedEnergy") };
  for (let i = 0; i < 10; i++) {
    await h.page.keyboard.press("ArrowRight");
    const tf = await followed();
    const e = await kpi("plannedEnergy");
    const s = await stats();
    assert.ok(tf > prev.tf, `step ${i}: T_f ${tf} after ${prev.tf}`);
    assert.ok(e < prev.e, `step ${i}: energy ${e} J at T_f ${tf} s, not below ${prev.e} J at ${prev.tf} s`);
    const valuetext = await h.page.getAttribute("#tf-slider", "aria-valuetext");
    assert.ok(valuetext.startsWith(`${tf.toFixed(1)} seconds`), valuetext);
    assert.equal(await kpi("saving") > 0, true);
    steps.push(Number(s.latencyMs));
    prev = { tf, e };
  }
  console.log(`# slider latency per keyboard step (input event → KPI update) [ms]: ${steps.map((x) => x.toFixed(0)).join(", ")}; median ${median(steps).toFixed(0)}, max ${Math.max(...steps).toFixed(0)} (target ≤ 100)`);
  // Once the slider rests, the closed loop of the last plan is simulated.
  await idle();
  assert.ok(await kpi("realisedEnergy") > 0);
  assert.equal(await h.page.$eval('[data-kpi="realisedEnergy"]', (el) => el.dataset.stale ?? null), null, "closed loop of the shown plan");
  const loopMs = Number(await h.page.getAttribute("#loop-status", "data-loop-ms"));
  console.log(`# closed loop after the slider rests: ${loopMs.toFixed(0)} ms`);
  await h.page.locator("#route-section .tf").screenshot({ path: `${shotDir}20-slider.png` });
  await h.page.locator("#plan-section").screenshot({ path: `${shotDir}21-plan-after-slider.png` });
});

test("a burst of input events keeps no queue: the newest wins, stale requests are dropped", async () => {
  const before = await stats();
  // 25 input events in one task, as a fast drag produces them while a plan runs.
  await h.page.$eval("#tf-slider", (el) => {
    for (let i = 0; i < 25; i++) { el.value = String(5 + 0.2 * i); el.dispatchEvent(new Event("input", { bubbles: true })); }
  });
  const tf = await followed();
  assert.ok(Math.abs(tf / (await kpi("minTime")) - 1.098) < 1e-9, `T_f ${tf} for the last event (9.8 %)`);
  await idle();
  const after = await stats();
  const sent = after.sent - before.sent, requested = after.requested - before.requested;
  assert.equal(requested, 25);
  // The first request runs, the 23 after it are replaced while it runs, the newest runs next.
  assert.ok(sent <= 3, `${sent} of 25 requests reached the worker`);
  assert.ok(after.dropped - before.dropped >= 22, `dropped ${after.dropped - before.dropped}`);
  console.log(`# burst of 25 input events: ${sent} plans run, ${after.dropped - before.dropped} dropped, ${after.discarded - before.discarded} results discarded, last step ${after.latencyMs} ms`);
});

test("a mouse drag re-plans while dragging and ends on the slider's final time", async () => {
  await h.page.locator("#tf-slider").scrollIntoViewIfNeeded();
  const box = await h.page.locator("#tf-slider").boundingBox();
  const y = box.y + box.height / 2;
  const before = await stats();
  const e0 = await kpi("plannedEnergy");
  // From about 3 % to about 20 %, in 30 moves with two pauses (the plan shown at each) on the way.
  await h.page.mouse.move(box.x + 0.1 * box.width, y);
  await h.page.mouse.down();
  for (let i = 1; i <= 30; i++) {
    await h.page.mouse.move(box.x + (0.1 + 0.56 * i / 30) * box.width, y);
    if (i % 10 === 0) await h.page.waitForTimeout(500);
  }
  await h.page.mouse.up();
  const tf = await followed();
  const after = await stats();
  assert.ok(after.planned - before.planned >= 3, `the KPIs changed ${after.planned - before.planned} times during the drag`);
  // never more plans than requests; whether any is dropped depends on how fast a plan is
  // against the pointer's events (the burst test above checks the dropping itself)
  assert.ok(after.sent - before.sent <= after.requested - before.requested, "no more plans than requests");
  assert.ok(tf / (await kpi("minTime")) > 1.15, `ends at T_f ${tf}`);
  assert.ok(await kpi("plannedEnergy") < e0);
  await idle();
  assert.ok(await kpi("realisedEnergy") > 0);
  console.log(`# mouse drag: ${after.requested - before.requested} input events, ${after.sent - before.sent} plans run, ${after.planned - before.planned} shown`);
});

test("a final time below T_min clears the charts and shows the plan's reason", async () => {
  const tmin = await kpi("minTime");
  await h.page.fill("#tf", String(Math.floor(tmin * 0.95)));
  await h.page.dispatchEvent("#tf", "change");
  await h.page.waitForFunction(() => document.getElementById("plan-status").dataset.status === "infeasible", null, { timeout: 60_000 });
  const text = await h.page.textContent("#plan-status");
  assert.match(text, /below the minimum time/);
  assert.ok(text.includes(tmin.toFixed(1)), text);
  for (const id of ["chart-speed", "chart-control"]) {
    assert.equal(await h.page.$(`#${id} canvas`), null, `${id} cleared`);
    assert.equal(await h.page.getAttribute(`#${id}`, "data-points"), "0");
  }
  for (const name of ["plannedEnergy", "finalTime", "realisedEnergy"]) assert.equal(await kpi(name), null, `${name} cleared`);
  await h.page.locator("#plan-section").screenshot({ path: `${shotDir}22-below-tmin.png` });
  // Back on the slider: a plan again.
  await h.page.focus("#tf-slider");
  await h.page.keyboard.press("ArrowLeft");
  await followed();
  await idle();
  assert.ok(await h.page.$("#chart-speed canvas"));
});

test("the energy-against-slowdown curve has at least 30 points; the sweep can be cancelled", async () => {
  assert.equal(await h.page.inputValue("#slowdowns"), "0:0.5:20");
  await h.page.click("#sweep-run");
  await h.page.waitForSelector("#sweep-progress:not([hidden])");
  assert.equal(await h.page.isVisible("#sweep-cancel"), true);
  await h.page.waitForFunction(() => !document.getElementById("sweep-run").disabled, null, { timeout: 300_000 });
  const rows = await h.page.$$eval("#sweep-table tbody tr", (rs) => rs.map((r) => [r.dataset.status, Number(r.cells[3].textContent)]));
  assert.equal(rows.length, 41);
  const drawn = Number(await h.page.getAttribute("#chart-sweep", "data-drawn"));
  assert.ok(drawn >= 30, `${drawn} points drawn (${rows.filter((r) => r[0] !== "optimal").map((r) => r[0]).join(", ")})`);
  const rel = rows.filter((r) => r[0] === "optimal").map((r) => r[1]);
  for (let i = 1; i < rel.length; i++) assert.ok(rel[i] <= rel[i - 1], `relative energy ${rel[i]} after ${rel[i - 1]}`);
  console.log(`# sweep of 41 slowdowns in the page: ${await h.page.getAttribute("#sweep-status", "data-ms")} ms, ${drawn} drawn, statuses ${[...new Set(rows.map((r) => r[0]))].join("/")}`);
  await h.page.locator("#sweep-section").screenshot({ path: `${shotDir}23-sweep.png` });
  // A long sweep, cancelled once it has started: the page stays usable.
  await h.page.fill("#slowdowns", "0:0.1:30");
  await h.page.click("#sweep-run");
  await h.page.waitForFunction(() => document.getElementById("sweep-progress").value >= 1, null, { timeout: 60_000 });
  await h.page.click("#sweep-cancel");
  await h.page.waitForFunction(() => !document.getElementById("sweep-run").disabled, null, { timeout: 10_000 });
  assert.match(await h.page.textContent("#sweep-status"), /cancelled after \d+ of 301/);
  assert.equal(await h.page.$$eval("#sweep-table tbody tr", (rs) => rs.length), 41, "the previous sweep kept");
  await h.page.focus("#tf-slider");
  await h.page.keyboard.press("ArrowRight");
  await followed();
  await h.page.fill("#slowdowns", "0:0.5:20");
  await idle();
});

test("no console error and no request to any other host", () => {
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
