import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { start } from "./harness.mjs";

let h;
before(async () => { h = await start(); });
after(async () => { await h?.close(); });

test("the page loads the package and lists the cases", async () => {
  await h.page.goto(h.origin + "/");
  await h.page.waitForFunction(() => document.getElementById("status").textContent.startsWith("ecodrive"));
  assert.match(await h.page.textContent("#status"), /Electric truck/);
  await h.shot("00-load");
  assert.deepEqual(h.consoleErrors, []);
  assert.deepEqual(h.foreignRequests, []);
});
