// Loads the built package exactly as a Node user does: ESM import of pkg/ and initSync with the
// wasm bytes.
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";

export const pkgDir = fileURLToPath(new URL("../../pkg/", import.meta.url));
const eco = await import(new URL("../../pkg/ecodrive.js", import.meta.url));
/** The wasm exports (memory included), as returned by initSync. */
export const wasm = eco.initSync({ module: readFileSync(pkgDir + "ecodrive_bg.wasm") });
export default eco;

/** Asserts that `fn` throws an ecodrive error with `code`; returns the error. */
export function throwsCode(assert, fn, code, re) {
  let err;
  try { fn(); } catch (e) { err = e; }
  assert.ok(err instanceof Error, `expected an Error with code ${code}`);
  assert.equal(err.code, code, err.message);
  if (re) assert.match(err.message, re);
  return err;
}
