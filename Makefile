# ecodrive — build, test, serve, benchmark. Every target runs the idempotent set-up first.
SHELL := /bin/bash
PORT ?= 8080
# Trips in the batch-throughput benchmark (benches/batch.mjs): `make bench BATCH_PLANS=100`.
BATCH_PLANS ?= 2000
WASM := target/wasm32-unknown-unknown/wasm/ecodrive.wasm

.PHONY: setup lint paper wasm pkg test test-native test-wasm test-js test-e2e demo bench bench-plan bench-batch bench-memory bench-long fuzz clean

setup:
	@bash scripts/setup.sh

lint: setup
	python3 scripts/check_layers.py --self-test
	python3 scripts/check_layers.py src
	python3 scripts/check_dts.py --self-test
	python3 scripts/check_dts.py src
	python3 scripts/check_layers.py --layout README.md
	python3 scripts/readme_paper.py --self-test
	python3 scripts/readme_paper.py --check
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --target wasm32-unknown-unknown --lib -- -D warnings

# The paper's reproduction studies (examples/paper/: `paper -- list` names them), one at a time,
# each into paper/results/<study>.json (kept as it was if the study fails), then the DRL figure
# and the README's tables from that JSON. The DRL training (bench/drl/run_all.sh, hours) is not
# run: its committed results are read. `make paper STUDIES="plan track"` reruns some studies only.
STUDIES ?=
paper: setup
	cargo build --quiet --release --example paper
	mkdir -p paper/results
	@set -e; for s in $(if $(STUDIES),$(STUDIES),$$(cargo run --quiet --release --example paper -- list)); do \
	  echo "paper: $$s" >&2; start=$$(date +%s); \
	  cargo run --quiet --release --example paper -- $$s > paper/results/$$s.json.tmp \
	    || { rm -f paper/results/$$s.json.tmp; echo "paper: study $$s failed" >&2; exit 1; }; \
	  mv paper/results/$$s.json.tmp paper/results/$$s.json; \
	  echo "paper: $$s done in $$(( $$(date +%s) - start )) s" >&2; \
	done
	python3 bench/drl/plot_results.py
	python3 scripts/readme_paper.py

# The core must stay wasm-clean.
wasm: setup
	cargo build --target wasm32-unknown-unknown --profile wasm --lib

# The npm package: wasm-bindgen --target web output plus package.json and typings.
pkg: wasm
	bash scripts/build-pkg.sh

test-native: setup
	cargo test --release

# The native fixtures recomputed by the wasm build in Node must agree to 1e-9.
test-wasm: setup
	mkdir -p target/fixtures
	cargo run --quiet --release --example fixtures > target/fixtures/native.json
	cargo test --release --target wasm32-unknown-unknown --test wasm

# The built package, imported as a user imports it, plus a type check of a sample consumer.
test-js: pkg
	node --test tests/js/
	npx --no-install tsc -p tests/js

# Debian Chromium through playwright-core against the demo server.
test-e2e: pkg
	node --test --test-concurrency=1 tests/e2e/

test: lint test-native test-wasm test-js test-e2e
	@echo "all test suites passed"

demo: pkg
	node scripts/serve.mjs --port $(PORT)

# Native benchmarks, then the same fit and plan through pkg in Node with the wasm/native ratio,
# then the batch throughput of `ecodrive batch` with 1 and 2 workers.
bench: pkg
	cargo bench --bench main
	mkdir -p target/bench
	cargo run --quiet --release --example bench_pair > target/bench/native.json
	node benches/node.mjs target/bench/native.json
	$(MAKE) --no-print-directory bench-plan
	node benches/batch.mjs --plans $(BATCH_PLANS)
	$(MAKE) --no-print-directory bench-memory bench-long

# Wasm memory under 10 000 calls of each heavy function (growth within 2 MB after 100 calls).
bench-memory: pkg
	node benches/memory.mjs --calls 10000

# Long inputs through the package: a 24 h log at 20 Hz parsed and fitted, the 805 km route at 10 m planned;
# then the same log uploaded to the page in Chromium (read and fit in its workers, the main thread watched).
bench-long: pkg
	node --max-old-space-size=4096 benches/long.mjs
	node --max-old-space-size=4096 benches/page_long.mjs

# The planner alone (issue 17's targets), native then wasm on the same inputs.
bench-plan: pkg
	mkdir -p target/bench
	cargo run --quiet --release --example bench_plan -- target/bench/plan_inputs.json > target/bench/plan_native.json
	node benches/plan.mjs target/bench/plan_inputs.json target/bench/plan_native.json | tee target/bench/plan.json

# The batch throughput alone: `make bench-batch BATCH_PLANS=100`.
bench-batch: pkg
	node benches/batch.mjs --plans $(BATCH_PLANS)

# Native fuzzing on stable (tests/fuzz/main.rs): >= 10^6 executions over seven targets, one JSON
# line per target (executions, time, panics, non-finite results, limit violations, slow inputs);
# failing inputs in target/fuzz/failures/. `make test` runs the short pass (cargo test).
fuzz: setup
	cargo test --release --test fuzz -- --full

clean:
	cargo clean; rm -rf pkg node_modules
