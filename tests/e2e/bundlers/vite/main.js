// A consumer bundled by Vite: the package as documented for the browser, init() with no argument
// (Vite emits the wasm the package addresses with new URL("ecodrive_bg.wasm", import.meta.url)).
import init, * as eco from "ecodrive";
import { report } from "../plan-case-a.js";

await init();
report(eco);
