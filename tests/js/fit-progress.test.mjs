// The fit's progress callback through the package: fitModel(log, spec, onProgress) and
// fitEv(log, options, onProgress) call it with (done, total): from 0, never back, one total,
// ending at (total, total) once; the result is the same as without it; a callback that throws
// does not break the fit; a non-function is ignored.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import eco from "./helpers.mjs";

function checkReports(seen) {
  assert.ok(seen.length >= 2, JSON.stringify(seen));
  const total = seen[0][1];
  assert.deepEqual(seen[0], [0, total]);
  assert.ok(seen.every(([, t]) => t === total), "one total");
  for (let i = 1; i < seen.length; i++) assert.ok(seen[i][0] > seen[i - 1][0], `increasing: ${JSON.stringify(seen)}`);
  assert.deepEqual(seen.at(-1), [total, total]);
  return total;
}

const json = (x) => JSON.stringify(x, (k, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v));
const truck = eco.cases().find((c) => c.id === "truckA");

test("fitModel reports its candidates, folds and the refit; same result as without the callback", () => {
  const log = eco.generateLog(truck.plant, { cycle: "us06", duration: 599.9, seed: 2 });
  const seen = [];
  const fit = eco.fitModel(log, {}, (d, t) => seen.push([d, t]));
  const total = checkReports(seen);
  // Both lag paths have room for one candidate per term of the first (the input stays), each
  // with its fit and 3 folds; one step refits the chosen one.
  const n = fit.candidates[0].terms.length;
  assert.equal(total, 2 * n * 4 + 1);
  assert.ok(seen.length > 4 * fit.candidates.length, `${seen.length} reports for ${fit.candidates.length} candidates`);
  assert.equal(json(fit), json(eco.fitModel(log, {})));
  assert.equal(json(fit), json(eco.fitModel(log, {}, undefined)));
  assert.equal(json(fit), json(eco.fitModel(log, {}, 42)), "a non-function is no callback");
  assert.equal(json(fit), json(eco.fitModel(log, {}, () => { throw new Error("observer failed"); })), "a throwing callback does not change the fit");
});

test("fitEv reports the speed fit and each power window; same result as without the callback", () => {
  const car = eco.cases().find((c) => c.id === "carReal");
  const text = readFileSync(new URL("../../data/logs/bev_motives_road_001_urban_2hz.csv", import.meta.url), "utf8");
  const log = eco.parseLog(text, eco.realLogOptions("road"));
  const seen = [];
  const ev = eco.fitEv(log, car.evPreset, (d, t) => seen.push([d, t]));
  assert.equal(checkReports(seen), 2 + ev.derivativeWindowSearch.length);
  assert.equal(json(ev), json(eco.fitEv(log, car.evPreset)));
});

test("a fit that fails reports no end", () => {
  const seen = [];
  assert.throws(() => eco.fitModel({ t: [0, 1, 0.5], v: [1, 1, 1], u: [1, 1, 1], input: { kind: "force" } }, {}, (d, t) => seen.push([d, t])), (e) => typeof e.code === "string");
  assert.ok(seen.every(([d, t]) => d < t), JSON.stringify(seen));
});
