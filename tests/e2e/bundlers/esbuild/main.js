// A consumer bundled by esbuild: esbuild leaves new URL(…, import.meta.url) alone, so the wasm's
// address comes from the file loader (--loader:.wasm=file) and goes to init().
import init, * as eco from "ecodrive";
import wasmUrl from "ecodrive/ecodrive_bg.wasm";
import { report } from "../plan-case-a.js";

await init({ module_or_path: new URL(wasmUrl, import.meta.url) });
report(eco);
