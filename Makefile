# ethical-layer: the commands a newcomer needs. `make run` and `make test` are the two that matter.
CARGO ?= cargo
BIN := target/release/ethical-layer

.PHONY: all build run figures sweep test check golden bench sweep-memory slurm-test lint fmt clean test-browser replay-screenshot compare rules-reach docs install test-python

all: build

build:
	$(CARGO) build --release --locked

## Run every paper scenario with its own trial count into results/.
run: build
	$(BIN) run scenarios/ --out results/

## Run the paper scenarios with the paper's trial counts (5; 10 for the equal-speed case, as in
## the files) and draw every results figure into results/figures/: each experiment's panels B, C,
## D alone (B and C two columns, 174 mm, with the legend beside; D one column, 85 mm) and as one
## lettered figure (174 mm: B and C side by side, D under them), fig. 9 side by side, the rule
## sets' rates, the two sweeps (re-run here: see the grids' densities in sweeps/*.toml); the
## README's Figures section lists every print size. Everything is seeded, so running it twice
## gives byte-identical files.
figures: build
	rm -rf results/paper results/figures
	$(BIN) run scenarios/ --out results/paper
	$(BIN) plot results/paper --out results/figures
	$(BIN) plot results/paper/two_humans_fast_b results/paper/two_humans_fast_a --side-by-side fig9_two_humans_fast --out results/figures
	$(BIN) plot results/paper/two_humans_equal results/paper/two_humans_equal_plan --side-by-side rules_two_humans_equal --out results/figures
	$(BIN) plot results/paper/two_humans_fast_b results/paper/two_humans_fast_b_plan --side-by-side rules_two_humans_fast_b --out results/figures
	$(BIN) plot results/paper/two_humans_fast_a results/paper/two_humans_fast_a_plan --side-by-side rules_two_humans_fast_a --out results/figures
	$(BIN) plot results/paper/two_humans_equal results/paper/two_humans_equal_plan results/paper/two_humans_fast_a results/paper/two_humans_fast_a_plan results/paper/two_humans_fast_b results/paper/two_humans_fast_b_plan --saved-rates rules_saved_rates --out results/figures
	$(BIN) sweep sweeps/planner_reach.toml --out results/paper/planner_reach.csv --quiet
	$(BIN) plot results/paper/planner_reach.csv --x human.H2.speed --by layer.plan_length --out results/figures
	$(BIN) sweep sweeps/paper_sensitivity.toml --out results/paper/paper_sensitivity.csv --quiet
	$(BIN) plot results/paper/paper_sensitivity.csv --x layer.t --by 'human.*.speed,layer.beta' --where scenario=two_humans_equal --grid --out results/figures
	$(MAKE) --no-print-directory rules-reach

## The sweeps: paper sensitivity (experiment 3 and two humans over beta x t x speed) and the
## planner's reach (both saved against H2's speed), 200 trials a cell.
sweep: build
	$(BIN) sweep sweeps/paper_sensitivity.toml
	$(BIN) sweep sweeps/planner_reach.toml

## Peak resident memory of a 1,000,000-trial summaries-only sweep (100 cells x 10,000 trials).
sweep-memory: build
	@$(BIN) sweep scenarios/exp3_human_safety.toml --set human.H.speed=0.02:0.0695:0.0005 --trials 10000 \
	  --out /tmp/ethical-layer-memory.csv --quiet & pid=$$!; peak=0; \
	while kill -0 $$pid 2>/dev/null; do \
	  kb=$$(awk '/VmHWM/ {print $$2}' /proc/$$pid/status 2>/dev/null); [ -n "$$kb" ] && peak=$$kb; sleep 1; \
	done; wait $$pid; echo "peak resident memory: $$((peak / 1024)) MiB"

## A sharded sweep as a Slurm job array on a one-node cluster started here (installs slurm-wlm, munge).
slurm-test: build
	bash scripts/slurm-test.sh

## Unit, property and integration tests (with the byte-for-byte comparison against tests/golden/),
## then every scenario's expectations, trials in rounds until each is decided (1,000 to 20,000 a
## scenario, docs/check.md): a failure fails, and so does one still undecided at the cap.
## CHECK_FLAGS adds to the check, e.g. CHECK_FLAGS='--baseline main-baseline.json'.
CHECK_FLAGS ?=
test: build
	$(CARGO) test --release --locked
	$(BIN) check scenarios/ --require-expectations $(CHECK_FLAGS)

## In headless Chromium: replays of experiment 3 and two-human runs, opened at given moments
## (#trial=K&t=S), show the time, cycle, enforced alternative, justification, law and agent
## positions that dq.csv and traces.csv hold (the `ignore`d tests of tests/integration/replay.rs).
CHROMIUM ?= $(shell command -v chromium || command -v chromium-browser || command -v google-chrome)
CHROMIUM_FLAGS := --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
  --host-resolver-rules='MAP * ~NOTFOUND'
test-browser: build
	@test -n "$(CHROMIUM)" || { echo "test-browser needs Chromium (Debian: apt-get install chromium)"; exit 2; }
	CHROMIUM=$(CHROMIUM) $(CARGO) test --release --locked --test integration replay:: -- --ignored --test-threads=1

## The README's replay screenshot, docs/replay.png: the H2-fast two-human case, trial 0 at 3 s.
replay-screenshot: build
	@test -n "$(CHROMIUM)" || { echo "replay-screenshot needs Chromium (Debian: apt-get install chromium)"; exit 2; }
	rm -rf /tmp/ethical-layer-replay && $(BIN) run scenarios/two_humans_fast_b.toml --out /tmp/ethical-layer-replay --quiet
	$(BIN) replay /tmp/ethical-layer-replay/two_humans_fast_b --out /tmp/ethical-layer-replay/replay.html
	profile=$$(mktemp -d) && $(CHROMIUM) $(CHROMIUM_FLAGS) --user-data-dir=$$profile --window-size=1440,900 \
	  --virtual-time-budget=5000 --screenshot=$(CURDIR)/docs/replay.png \
	  'file:///tmp/ethical-layer-replay/replay.html#trial=0&t=3' 2>/dev/null; rm -rf $$profile

## The expectations alone, as `make test` checks them (CHECK_FLAGS as there); BASELINE=FILE
## saves a baseline there when it does not exist and compares with it when it does.
BASELINE ?=
check: build
	$(BIN) check scenarios/ --require-expectations $(CHECK_FLAGS) \
	  $(if $(BASELINE),$(if $(wildcard $(BASELINE)),--baseline $(BASELINE),--save-baseline $(BASELINE)))

## Rewrites every golden file in tests/golden/ from a fresh run (review the diff, then commit).
golden: build
	UPDATE_GOLDEN=1 $(CARGO) test --release --locked --test integration golden::every_scenario

## Criterion benchmarks (layer cycle, whole trials, decide latency; planning cycle, decide with
## plans and many humans), then end-to-end throughput (docs/performance.md has the targets):
## trials per second of summaries-only batches of experiment 3 on 1 and 2 threads and of two
## humans on 2 threads, whole process, and the wall time of `verify --humans 2 --resolution 3`.
BENCH_TRIALS ?= 40000
bench: build
	$(CARGO) bench --locked --bench layer
	$(CARGO) bench --locked --bench plan
	@for case in "exp3_human_safety 1" "exp3_human_safety 2" "two_humans_equal 2"; do \
	  set -- $$case; \
	  start=$$(date +%s.%N); \
	  $(BIN) check scenarios/$$1.toml --trials $(BENCH_TRIALS) --threads $$2 --quiet > /dev/null || test $$? -ne 2; \
	  end=$$(date +%s.%N); \
	  awk -v n=$(BENCH_TRIALS) -v s=$$start -v e=$$end -v t=$$2 -v c=$$1 'BEGIN { printf "%s, %d trials, summaries only, %d thread(s): %.0f trials/s\n", c, n, t, n / (e - s) }'; \
	done
	@for g in single plan; do \
	  start=$$(date +%s.%N); \
	  $(BIN) verify --humans 2 --resolution 3 --generation $$g --out /tmp/ethical-layer-bench-verify > /dev/null || test $$? -eq 1; \
	  end=$$(date +%s.%N); \
	  awk -v s=$$start -v e=$$end -v g=$$g 'BEGIN { printf "verify --humans 2 --resolution 3 --generation %s: %.1f s\n", g, e - s }'; \
	done; rm -rf /tmp/ethical-layer-bench-verify
	@rm -rf /tmp/ethical-layer-bench; start=$$(date +%s.%N); \
	$(BIN) run scenarios/ --trials 40 --out /tmp/ethical-layer-bench > /dev/null; end=$$(date +%s.%N); \
	bytes=$$(du -sb /tmp/ethical-layer-bench | cut -f1); rm -rf /tmp/ethical-layer-bench; \
	awk -v b=$$bytes -v s=$$start -v e=$$end 'BEGIN { printf "run with full traces: %.0f MB in %.2f s, %.0f MB/s\n", b / 1e6, e - s, b / 1e6 / (e - s) }'
	@$(BIN) sweep sweeps/paper_sensitivity.toml --out /tmp/ethical-layer-bench.csv --quiet

## The rule sets side by side: every rule set x both generations x every shipped scenario at
## $(COMPARE_TRIALS) trials, and each rule set's verify; rewrites the tables of docs/compare.md, writes
## results/compare/compare.csv, and draws both humans saved against H2's speed for each rule set and
## generation (results/figures/rules_reach_humans_harmed_0.svg, 100 trials a point, speed factor off).
COMPARE_TRIALS ?= 500
compare: build
	$(CARGO) run --release --locked --example compare -- --trials $(COMPARE_TRIALS) --out results/compare --figures results/figures

## Every rule set of the registry and both generations against H2's speed (noise off):
## results/compare/rules_reach.csv and results/figures/rules_reach_*.svg.
rules-reach: build
	$(CARGO) run --release --locked --example compare -- --reach-only --out results/compare --figures results/figures

## The generated parts of docs/: the table of rule sets in docs/scenarios.md, from the registry.
docs:
	UPDATE_DOCS=1 $(CARGO) test --release --locked --test integration rules::the_docs_table_of_rule_sets_is_the_registrys

## The release binary, its manual page and its bash, zsh and fish completions under $(PREFIX)
## (staged under $(DESTDIR) when packaging), e.g. `make install PREFIX=~/.local`.
PREFIX ?= /usr/local
DESTDIR ?=
install: build
	@tmp=$$(mktemp -d) && trap 'rm -rf "$$tmp"' EXIT && set -e && \
	$(BIN) man > "$$tmp/ethical-layer.1" && \
	for s in bash zsh fish; do $(BIN) completions $$s > "$$tmp/$$s"; done && \
	install -D -m 755 $(BIN) "$(DESTDIR)$(PREFIX)/bin/ethical-layer" && \
	install -D -m 644 "$$tmp/ethical-layer.1" "$(DESTDIR)$(PREFIX)/share/man/man1/ethical-layer.1" && \
	install -D -m 644 "$$tmp/bash" "$(DESTDIR)$(PREFIX)/share/bash-completion/completions/ethical-layer" && \
	install -D -m 644 "$$tmp/zsh" "$(DESTDIR)$(PREFIX)/share/zsh/site-functions/_ethical-layer" && \
	install -D -m 644 "$$tmp/fish" "$(DESTDIR)$(PREFIX)/share/fish/vendor_completions.d/ethical-layer.fish" && \
	echo "installed ethical-layer, its manual page and completions under $(DESTDIR)$(PREFIX)"

## The Python package (python/, docs/python.md): a fresh virtual environment in $(PY_VENV) with
## maturin, pandas, pytest, gymnasium and tqdm from the registries, the package built into it with
## the main target/ (so the library's dependencies are compiled once), the extension's own
## formatting and clippy, then pytest against the release binary, from the root so that the
## installed package is the one imported. No test collected fails.
PYTHON ?= python3
PY_VENV ?= target/python-venv
test-python: build
	rm -rf $(PY_VENV)
	$(PYTHON) -m venv $(PY_VENV)
	$(PY_VENV)/bin/pip install --quiet --disable-pip-version-check 'maturin>=1.9,<2' pandas pytest gymnasium tqdm
	$(CARGO) fmt --manifest-path python/Cargo.toml --check
	CARGO_TARGET_DIR=$(CURDIR)/target $(CARGO) clippy --manifest-path python/Cargo.toml --all-targets --locked -- -D warnings
	PATH="$(CURDIR)/$(PY_VENV)/bin:$$PATH" CARGO_TARGET_DIR=$(CURDIR)/target \
	  $(PY_VENV)/bin/pip install --quiet --disable-pip-version-check --no-build-isolation ./python
	ETHICAL_LAYER_BIN=$(CURDIR)/$(BIN) $(PY_VENV)/bin/python -m pytest python/tests -q -p no:cacheprovider; \
	  rc=$$?; if [ $$rc -eq 5 ]; then echo "test-python: pytest collected no tests"; exit 1; fi; exit $$rc

## Formatting, clippy and rustdoc, all with warnings as errors (CI runs this).
lint:
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --locked -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --locked
	@# The two crates outside this one (their own workspaces, built by CI with --locked) keep their
	@# own Cargo.lock: fail here, not at CI's build, when a dependency change left one behind.
	for m in examples/outside-rule-set/Cargo.toml python/Cargo.toml; do \
	  $(CARGO) metadata --locked --format-version 1 --manifest-path $$m >/dev/null || { \
	    echo "$$m: its Cargo.lock is out of date; run: cargo tree --offline --manifest-path $$m"; exit 1; }; \
	done

fmt:
	$(CARGO) fmt

clean:
	$(CARGO) clean
	rm -rf results/*/
