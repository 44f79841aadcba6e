// The package through bundlers (issue 23): `npm pack` of pkg/ installed in a scratch project, a
// small consumer (tests/e2e/bundlers/) bundled by esbuild and by Vite (the pinned devDependencies),
// each bundle served with the demo server's Content-Security-Policy and run in Debian Chromium,
// where it plans case A. The browser's numbers must be the Node entry's.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { cpSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { readFile } from "node:fs/promises";
import { createServer } from "node:http";
import { tmpdir } from "node:os";
import { extname, join, normalize } from "node:path";
import { fileURLToPath } from "node:url";
import * as esbuild from "esbuild";
import { build as viteBuild, createServer as viteServer } from "vite";
import { start } from "./harness.mjs";
import { CSP } from "../../scripts/serve.mjs";
import { planCaseA } from "./bundlers/plan-case-a.js";

const root = fileURLToPath(new URL("../../", import.meta.url));
const pkgDir = join(root, "pkg");
let dir, server, origin, h;

before(async () => {
  dir = mkdtempSync(join(tmpdir(), "ecodrive-bundlers-"));
  const out = execFileSync("npm", ["pack", "--silent", "--pack-destination", dir], { cwd: pkgDir, encoding: "utf8" });
  writeFileSync(join(dir, "package.json"), JSON.stringify({ name: "consumer", private: true, type: "module" }));
  execFileSync("npm", ["install", "--no-audit", "--no-fund", "--offline", join(dir, out.trim().split("\n").pop())], { cwd: dir, stdio: "pipe" });
  cpSync(join(root, "tests/e2e/bundlers"), dir, { recursive: true });
  const types = { ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".wasm": "application/wasm" };
  server = createServer(async (req, res) => {
    const file = normalize(join(dir, decodeURIComponent(new URL(req.url, "http://x").pathname)));
    try {
      if (!file.startsWith(dir)) throw new Error("outside");
      const body = await readFile(file);
      res.writeHead(200, { "content-type": types[extname(file)] ?? "application/octet-stream", "content-security-policy": CSP, "cache-control": "no-store" });
      res.end(body);
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  origin = `http://127.0.0.1:${server.address().port}`;
  h = await start(); // Debian Chromium with the flags of the other e2e tests
});
after(async () => {
  await h?.close();
  server?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

/** Opens `url` in a fresh page; resolves to the consumer's result, console errors and requests elsewhere. */
async function runInChromium(url) {
  const origin = new URL(url).origin;
  const page = await h.browser.newPage();
  const errors = [], foreign = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (!r.url().startsWith(origin) && !r.url().startsWith("data:")) foreign.push(r.url()); });
  page.on("response", (r) => { if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`); });
  try {
    await page.goto(url);
    await page.waitForFunction(() => document.body?.dataset.result, null, { timeout: 120_000 });
    const result = JSON.parse(await page.evaluate(() => document.body.dataset.result));
    return { result, errors, foreign };
  } finally {
    await page.close();
  }
}

let expected;
function nodeResult() {
  // The same consumer code on the Node entry of the same package, in this process.
  expected ??= import(join(dir, "node_modules/ecodrive/ecodrive.node.js")).then(planCaseA);
  return expected;
}

function check({ result, errors, foreign }, want) {
  assert.deepEqual(errors, [], "no console error");
  assert.deepEqual(foreign, [], "nothing loaded from elsewhere");
  assert.equal(result.error, undefined, `the consumer threw: ${result.error}`);
  assert.equal(result.status, "optimal");
  assert.equal(result.segments, 400, "case A's 20 km on a 50 m grid");
  assert.ok(Math.abs(result.tmin - want.tmin) / want.tmin < 1e-9, `T_min ${result.tmin} against ${want.tmin} in Node`);
  assert.ok(Math.abs(result.energy - want.energy) / want.energy < 1e-9, `energy ${result.energy} J against ${want.energy} J in Node`);
  // The README's plan table: case A at +2.56 % uses about 25.5 kWh.
  assert.ok(Math.abs(result.energy / 3.6e6 - 25.5) < 0.5, `${result.energy / 3.6e6} kWh`);
}

/** The browser bundle must not have taken the Node entry (node:fs) by the "node" condition. */
function assertNoNodeEntry(outDir) {
  for (const f of readdirSync(outDir, { recursive: true })) {
    if (String(f).endsWith(".js")) assert.doesNotMatch(readFileSync(join(outDir, f), "utf8"), /node:fs|readFileSync/, `${f} bundles the Node entry`);
  }
}

test("esbuild bundles the package; the bundle plans case A in Chromium", async () => {
  const outdir = join(dir, "esbuild/dist");
  await esbuild.build({
    absWorkingDir: dir, entryPoints: ["esbuild/main.js"], bundle: true, format: "esm", platform: "browser",
    loader: { ".wasm": "file" }, outdir, logLevel: "silent",
  });
  cpSync(join(dir, "esbuild/index.html"), join(outdir, "index.html"));
  const wasm = readdirSync(outdir).filter((f) => f.endsWith(".wasm"));
  assert.equal(wasm.length, 1, "esbuild emitted the wasm");
  assertNoNodeEntry(outdir);
  check(await runInChromium(`${origin}/esbuild/dist/index.html`), await nodeResult());
});

test("Vite bundles the package with init() and no argument; the bundle plans case A in Chromium", async () => {
  const outDir = join(dir, "vite/dist");
  await viteBuild({ root: join(dir, "vite"), base: "./", configFile: false, logLevel: "silent", build: { outDir, emptyOutDir: true } });
  const assets = readdirSync(join(outDir, "assets"));
  assert.equal(assets.filter((f) => f.endsWith(".wasm")).length, 1, `Vite emitted the wasm: ${assets}`);
  assertNoNodeEntry(outDir);
  check(await runInChromium(`${origin}/vite/dist/index.html`), await nodeResult());
});

test("vite dev serves the same consumer (the dependency pre-bundled, no optimizeDeps setting) and it plans case A", async () => {
  const dev = await viteServer({ root: join(dir, "vite"), configFile: false, logLevel: "silent", server: { host: "127.0.0.1", port: 0, fs: { allow: [dir] } } });
  await dev.listen();
  try {
    check(await runInChromium(dev.resolvedUrls.local[0]), await nodeResult());
  } finally {
    await dev.close();
  }
});
