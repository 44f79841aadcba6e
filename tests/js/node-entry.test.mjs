// The Node entry (issue 23): `npm pack` of pkg/, installed in a scratch project, imported by name
// with no init call, as a Node user does. The README's JavaScript example runs there as written.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { pkgDir } from "./helpers.mjs";

const root = fileURLToPath(new URL("../../", import.meta.url));
const version = JSON.parse(readFileSync(join(pkgDir, "package.json"), "utf8")).version;
let dir, tgz;

before(() => {
  dir = mkdtempSync(join(tmpdir(), "ecodrive-node-"));
  const out = execFileSync("npm", ["pack", "--silent", "--pack-destination", dir], { cwd: pkgDir, encoding: "utf8" });
  tgz = join(dir, out.trim().split("\n").pop());
  writeFileSync(join(dir, "package.json"), JSON.stringify({ name: "scratch", private: true, type: "module" }));
  execFileSync("npm", ["install", "--no-audit", "--no-fund", "--offline", tgz], { cwd: dir, stdio: "pipe" });
});
after(() => rmSync(dir, { recursive: true, force: true }));

/** Runs `source` as a file of the scratch project (so "ecodrive" is the installed package). */
function run(name, source, cwd = dir) {
  writeFileSync(join(dir, name), source);
  return execFileSync(process.execPath, [join(dir, name)], { cwd, encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
}

/** The first ```js block of the README's "From JavaScript" section, byte for byte. */
function readmeExample() {
  const readme = readFileSync(join(root, "README.md"), "utf8");
  const section = readme.slice(readme.indexOf("\n## From JavaScript"));
  const m = /\n```js\n([\s\S]*?)\n```\n/.exec(section.slice(0, section.indexOf("\n## ", 4)));
  assert.ok(m, "the README's From JavaScript section has a js block");
  return m[1] + "\n";
}

test("the README's JavaScript example runs unchanged with no init, importing the package by name", () => {
  const source = readmeExample();
  assert.match(source, /^import \* as eco from "ecodrive";/, "the example imports the package by name");
  assert.doesNotMatch(source, /init\s*\(|initSync/, "the example has no init call");
  // Run from the repository root: the example reads its logs from www/examples/.
  const lines = run("readme-example.mjs", source, root).trim().split("\n");
  const r = JSON.parse(lines[lines.length - 1]);
  assert.equal(r.plan, "optimal");
  // Case A at 1.05 T_min on a 50 m grid with the fitted truck model: 24.77 kWh; the closed loop
  // realises it within 0.5 %; the sweep's relative energies are those of the README's plan table
  // (0.948, 0.900, 0.869 on 10 m; 0.949, 0.900, 0.870 on this 50 m grid; the paper 0.94, 0.91, 0.86).
  assert.ok(Math.abs(r.kWh - 24.77) < 0.25, `plan ${r.kWh} kWh`);
  assert.ok(Math.abs(r.realisedKwh / r.kWh - 1) < 0.005, `realised ${r.realisedKwh} kWh`);
  assert.equal(r.sweep.length, 4);
  assert.equal(r.sweep[0], 1);
  for (const [got, paper] of r.sweep.slice(1).map((e, i) => [e, [0.949, 0.900, 0.870][i]])) assert.ok(Math.abs(got - paper) < 0.005, `sweep ${r.sweep}`);
  assert.ok(r.stopsKwh > r.kWh, "two stops cost energy");
  assert.ok(r.udds > 85 && r.udds < 91, `expressway model on UDDS: fit ${r.udds} %`);
  assert.ok(r.grade > 0.6 && r.grade < 0.9, `grade share ${r.grade}`);
  assert.equal(r.cells, 4);
});

test("the Node entry is instantiated on import; init() and initSync() give that instance back", () => {
  const out = run("entry.mjs", `
    import init, * as eco from "ecodrive";
    const before = eco.version();
    const a = await init();
    const b = eco.initSync();
    const resolved = import.meta.resolve("ecodrive");
    console.log(JSON.stringify({ before, same: a === b, memory: a.memory instanceof WebAssembly.Memory, resolved,
      cases: eco.cases().map((c) => c.id) }));
  `);
  const r = JSON.parse(out);
  assert.equal(r.before, version, "a call before any init works");
  assert.ok(r.same && r.memory, "init() and initSync() return the one instance");
  assert.match(r.resolved, /\/node_modules\/ecodrive\/ecodrive\.node\.js$/, "the node condition picks the Node entry");
  assert.deepEqual(r.cases, ["truckA", "carB", "carReal", "bus185"]);
});

test("errors cross as Error with a stable code through the Node entry", () => {
  const out = run("errors.mjs", `
    import * as eco from "ecodrive";
    try { eco.parseLog("t,v,u\\n0,x,1\\n", {}); } catch (e) { console.log(JSON.stringify({ error: e instanceof Error, code: e.code, message: e.message })); }
  `);
  const r = JSON.parse(out);
  assert.ok(r.error);
  assert.equal(r.code, "NON_NUMERIC");
  assert.match(r.message, /row|column/);
});

test("the other conditions get the web entry, which still needs init", () => {
  const pj = JSON.parse(readFileSync(join(dir, "node_modules/ecodrive/package.json"), "utf8"));
  assert.deepEqual(pj.exports["."], { types: "./ecodrive.d.ts", node: "./ecodrive.node.js", default: "./ecodrive.js" });
  assert.deepEqual(pj.bin, { ecodrive: "bin/ecodrive.mjs" });
  const out = run("web.mjs", `
    const eco = await import(new URL("./node_modules/ecodrive/ecodrive.js", import.meta.url));
    let code = "none";
    try { eco.version(); } catch (e) { code = e instanceof TypeError ? "TypeError" : String(e); }
    console.log(code);
  `);
  assert.equal(out.trim(), "TypeError", "the web entry is not instantiated on import");
});

test("require(\"ecodrive\") works where Node can require ES modules", { skip: !process.features.require_module && "this Node cannot require ES modules" }, () => {
  writeFileSync(join(dir, "req.cjs"), `const eco = require("ecodrive"); console.log(eco.version());`);
  const out = execFileSync(process.execPath, [join(dir, "req.cjs")], { cwd: dir, encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
  assert.equal(out.trim(), version);
});

test("npm installs the ecodrive command", () => {
  const out = execFileSync(join(dir, "node_modules/.bin/ecodrive"), ["--version"], { cwd: dir, encoding: "utf8" });
  assert.equal(out.trim(), version);
});

// The download: the wasm within its 450 KB gzip -9 budget (pack.test.mjs) plus the JS entries,
// the command, the typings and the package README within 35 KB more (gzip -9 on 2026-12-22:
// typings 13.2 KB since they declare every status and field the boundary check requires, glue
// 6.7 KB, command 10.7 KB, README 4.1 KB; 30 KB until then). Deterministic for the pinned
// toolchain: not a timing test.
test("the npm tarball is within 485 KB (the wasm's 450 KB and 35 KB of JS, typings and README)", () => {
  const { size } = statSync(tgz);
  assert.ok(size < 485_000, `${size} bytes`);
});
