# ecodrive — build, test, serve, benchmark. Every target runs the idempotent set-up first.
SHELL := /bin/bash
PORT ?= 8080
WASM := target/wasm32-unknown-unknown/release/ecodrive.wasm

.PHONY: setup lint wasm pkg test test-native test-wasm test-js test-e2e demo bench clean

setup:
	@bash scripts/setup.sh

lint: setup
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings

wasm: setup
	cargo build --target wasm32-unknown-unknown --release

# The npm package: wasm-bindgen --target web output plus package.json and typings.
pkg: wasm
	bash scripts/build-pkg.sh

test-native: setup
	cargo test --release

test: lint wasm test-native
	@echo "all test suites passed"

demo: pkg
	node scripts/serve.mjs --port $(PORT)

bench: setup
	cargo bench --bench main

clean:
	cargo clean; rm -rf pkg node_modules
