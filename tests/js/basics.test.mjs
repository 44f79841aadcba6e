import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import eco from "./helpers.mjs";

test("version matches Cargo.toml", () => {
  const toml = readFileSync(new URL("../../Cargo.toml", import.meta.url), "utf8");
  // The version line of the [package] table (not of a dependency).
  const table = toml.split(/^\[/m).find((t) => t.startsWith("package]"));
  const m = table?.match(/^version\s*=\s*"([^"]+)"/m);
  assert.ok(m, "Cargo.toml has a [package] version");
  assert.equal(eco.version(), m[1]);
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
