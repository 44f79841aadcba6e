// `npm pack` of pkg/ installs in a scratch project and imports there as a user's code would.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { pkgDir } from "./helpers.mjs";

test("npm pack → npm install in a scratch project → import and run", () => {
  const dir = mkdtempSync(join(tmpdir(), "ecodrive-pack-"));
  try {
    const out = execFileSync("npm", ["pack", "--silent", "--pack-destination", dir], { cwd: pkgDir, encoding: "utf8" });
    const tgz = join(dir, out.trim().split("\n").pop());
    const files = execFileSync("tar", ["-tzf", tgz], { encoding: "utf8" });
    for (const f of ["package/ecodrive.js", "package/ecodrive.d.ts", "package/ecodrive_bg.wasm", "package/package.json"]) {
      assert.ok(files.includes(f), `${f} in the tarball`);
    }
    writeFileSync(join(dir, "package.json"), JSON.stringify({ name: "scratch", private: true, type: "module" }));
    execFileSync("npm", ["install", "--no-audit", "--no-fund", "--offline", tgz], { cwd: dir, stdio: "pipe" });
    writeFileSync(join(dir, "main.mjs"), `
      import { readFileSync } from "node:fs";
      import { createRequire } from "node:module";
      import * as eco from "ecodrive";
      const require = createRequire(import.meta.url);
      eco.initSync({ module: readFileSync(require.resolve("ecodrive/ecodrive_bg.wasm")) });
      const c = eco.cases()[0];
      console.log(JSON.stringify({ version: eco.version(), id: c.id, n: c.route.x.length }));
    `);
    const res = JSON.parse(execFileSync("node", ["main.mjs"], { cwd: dir, encoding: "utf8" }));
    assert.equal(res.version, JSON.parse(readFileSync(join(pkgDir, "package.json"), "utf8")).version);
    assert.equal(res.id, "truckA");
    assert.equal(res.n, 2001);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

// Issue 6's size target (`make bench` prints the same figure): the download stays below 450 KB
// with gzip -9 (400 KB until the route import of issue 21 added 43 KB: the README's size table).
// The binary is deterministic for the pinned toolchain, so this is not a timing test; it fails
// when a change to the code, the profile or wasm-opt's level grows the package.
test("pkg/ecodrive_bg.wasm is under 450 KB gzipped", async () => {
  const { gzipSync } = await import("node:zlib");
  const gz = gzipSync(readFileSync(join(pkgDir, "ecodrive_bg.wasm")), { level: 9 }).length;
  assert.ok(gz < 450_000, `${gz} bytes gzipped`);
});
