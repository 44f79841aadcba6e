#!/usr/bin/env bash
# Idempotent set-up: installs only what is missing, so `make test` / `make demo` work on a
# fresh machine and cost nothing when everything is already there.
#   - rustfmt, clippy and the wasm32-unknown-unknown target (rustup)
#   - wasm-bindgen-cli at exactly the version pinned in Cargo.toml
#   - Node packages of package.json (npm ci)
#   - Debian chromium for the browser tests (apt-get)
set -euo pipefail
cd "$(dirname "$0")/.."

log() { echo "[setup] $*" >&2; }

if command -v rustup >/dev/null; then
  for c in rustfmt clippy; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^$c"; then
      log "installing rustup component $c"; rustup component add "$c"
    fi
  done
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    log "installing target wasm32-unknown-unknown"; rustup target add wasm32-unknown-unknown
  fi
fi

WB_VERSION=$(sed -n 's/^wasm-bindgen = "=\([0-9.]*\)".*/\1/p' Cargo.toml)
if [ -z "$WB_VERSION" ]; then echo "cannot read the pinned wasm-bindgen version from Cargo.toml" >&2; exit 1; fi
if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | awk '{print $2}')" != "$WB_VERSION" ]; then
  log "installing wasm-bindgen-cli $WB_VERSION (a few minutes, once)"
  cargo install wasm-bindgen-cli --version "$WB_VERSION"
fi

if [ -f package.json ]; then
  if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ] || [ package.json -nt node_modules/.package-lock.json ]; then
    log "installing npm packages"
    if [ -f package-lock.json ]; then npm ci --no-audit --no-fund; else npm install --no-audit --no-fund; fi
  fi
fi

if [ "${ECODRIVE_NO_BROWSER:-0}" != 1 ] && [ ! -x /usr/bin/chromium ]; then
  log "installing Debian chromium"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
log "ok"
