#!/usr/bin/env bash
# Builds pkg/: the npm package `ecodrive` (ESM, typings, a Node entry and the `ecodrive` command)
# from the wasm of the `wasm` profile (Cargo.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
WASM=target/wasm32-unknown-unknown/wasm/ecodrive.wasm
rm -rf pkg
# Names and producers sections are debugging aids: dropping them saves ~7 % of the download.
wasm-bindgen --target web --remove-name-section --remove-producers-section --out-dir pkg --out-name ecodrive "$WASM"
# wasm-opt from the pinned npm package binaryen (package.json): Debian's binaryen 108 renumbers the
# tables and breaks wasm-bindgen's externref table, so a system wasm-opt is not used.
# -O1 rather than -Oz: measured with `gzip -9`, -Oz makes the binary smaller (1.01 MB) but its
# gzip larger (427 KB against 408 KB before the size work of issue 6; -Os 424, -O2 429), for
# the same fit and plan times in Node.
WASM_OPT=node_modules/.bin/wasm-opt
WASM_OPT_LEVEL=${WASM_OPT_LEVEL:--O1}
if [ -x "$WASM_OPT" ]; then
  "$WASM_OPT" "$WASM_OPT_LEVEL" --enable-bulk-memory --enable-nontrapping-float-to-int --enable-reference-types \
    --enable-multivalue --enable-sign-ext --enable-mutable-globals --enable-simd \
    -o pkg/ecodrive_bg.wasm.opt pkg/ecodrive_bg.wasm && mv pkg/ecodrive_bg.wasm.opt pkg/ecodrive_bg.wasm
else
  echo "warning: $WASM_OPT missing (run scripts/setup.sh): pkg/ is not size-optimised" >&2
fi
VERSION=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
# The Node entry (export condition "node", issue 23): instantiates the wasm next to this file on
# import, synchronously, so `import * as eco from "ecodrive"` needs no init call in Node. No
# top-level await, so require("ecodrive") works too where Node can require ES modules (20.19,
# 22.12). init() and initSync() stay exported and return the instance already made. The web
# entry (ecodrive.js, every other condition) keeps `await init()`. Both are typed by ecodrive.d.ts.
cat > pkg/ecodrive.node.js <<'JS'
/* @ts-self-types="./ecodrive.d.ts" */
// Node entry of ecodrive: the wasm is read from this package's directory and instantiated on import.
import { readFileSync } from "node:fs";
import { initSync } from "./ecodrive.js";

initSync({ module: readFileSync(new URL("./ecodrive_bg.wasm", import.meta.url)) });

export * from "./ecodrive.js";
export { default } from "./ecodrive.js";
JS
# The command line (bin/, plain Node, nothing beyond the package): `ecodrive fit|plan|batch`.
mkdir -p pkg/bin
cp bin/*.mjs pkg/bin/
chmod +x pkg/bin/ecodrive.mjs
# sideEffects names the Node entry: its import instantiates the module, and a bundler that took
# `false` at its word could skip it and bind straight to ecodrive.js, uninitialised.
cat > pkg/package.json <<JSON
{
  "name": "ecodrive",
  "version": "$VERSION",
  "description": "Energy-optimal speed plans for vehicles, in WebAssembly: fit a model from a driving log, plan by temporal optimisation, track in a simulated closed loop.",
  "type": "module",
  "main": "ecodrive.node.js",
  "module": "ecodrive.js",
  "browser": "ecodrive.js",
  "types": "ecodrive.d.ts",
  "exports": {
    ".": { "types": "./ecodrive.d.ts", "node": "./ecodrive.node.js", "default": "./ecodrive.js" },
    "./ecodrive_bg.wasm": "./ecodrive_bg.wasm",
    "./package.json": "./package.json"
  },
  "bin": { "ecodrive": "bin/ecodrive.mjs" },
  "engines": { "node": ">=18" },
  "files": ["ecodrive.js", "ecodrive.node.js", "ecodrive.d.ts", "ecodrive_bg.wasm", "ecodrive_bg.wasm.d.ts", "bin/", "README.md"],
  "sideEffects": ["./ecodrive.node.js"],
  "license": "MIT OR Apache-2.0"
}
JSON
# The package's README: the repository README's introduction and its JavaScript and command-line
# sections (the whole README, with the paper's tables, would be 12 KB of the 450 KB download).
awk '
  NR == 1 || (!seen_h2 && !/^## /) { print; next }
  /^## / { seen_h2 = 1; keep = ($0 ~ /^## (From JavaScript|Command line)/) }
  keep { print }
' README.md > pkg/README.md
echo "The full README, with the paper reproduction and benchmarks, is in the ecodrive repository." >> pkg/README.md
echo "pkg/ built: $(du -k pkg/ecodrive_bg.wasm | cut -f1) KiB wasm" >&2
