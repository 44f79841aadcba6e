// Issue 22, item 2: repeated calls of each heavy function leave WebAssembly.Memory within 2 MB
// of its size after the first 100 calls (benches/memory.mjs, which `make bench` runs on 10 000
// calls; 1 000 here, on its `tiny` inputs, which make the fits and the closed loop cheaper).
import { test } from "node:test";
import assert from "node:assert/strict";
import eco, { wasm } from "./helpers.mjs";
import { measure, LIMIT_BYTES } from "../../benches/memory.mjs";

test("1 000 calls of each heavy function: wasm memory grows at most 2 MB after the first 100", () => {
  for (const r of measure(eco, wasm, 1000, { tiny: true })) {
    assert.ok(r.growthBytes <= LIMIT_BYTES, `${r.name}: grew ${r.growthBytes} B after ${r.calls} calls (from ${r.bytesAfterWarmup} B)`);
  }
});
