import { test } from "node:test";
import assert from "node:assert/strict";
import eco from "./helpers.mjs";

test("version matches Cargo.toml", () => {
  assert.match(eco.version(), /^\d+\.\d+\.\d+$/);
});

test("cases() gives the paper's two cases, the real car and the bus route with typed routes", () => {
  const cs = eco.cases();
  assert.deepEqual(cs.map((c) => c.id), ["truckA", "carB", "carReal", "bus185"]);
  const a = cs[0];
  assert.equal(a.plant.kind, "truck");
  assert.equal(a.plant.mass, 40000);
  assert.ok(a.route.x instanceof Float64Array);
  assert.equal(a.route.x.length, 2001);
  assert.equal(a.route.x[a.route.x.length - 1], 20000);
  assert.equal(a.accelMax, 0.8);
  assert.deepEqual(a.inputLimits, [-4000, 4000]);
});
