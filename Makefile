# ethical-layer: the commands a newcomer needs. `make run` and `make test` are the two that matter.
CARGO ?= cargo
BIN := target/release/ethical-layer
CHECK_TRIALS ?= 50

.PHONY: all build run figures test check bench lint fmt clean

all: build

build:
	$(CARGO) build --release --locked

## Run every paper scenario with its own trial count into results/.
run: build
	$(BIN) run scenarios/ --out results/

## Run the paper scenarios with the paper's trial counts (5; 10 for the equal-speed case, as in
## the files) and draw every results figure into results/figures/.
figures: build
	rm -rf results/paper
	$(BIN) run scenarios/ --out results/paper
	$(BIN) plot results/paper --out results/figures
	$(BIN) plot results/paper/two_humans_fast_b results/paper/two_humans_fast_a --side-by-side fig9_two_humans_fast --out results/figures

## Unit, property and integration tests, then every scenario's expectations at $(CHECK_TRIALS) trials.
test: build
	$(CARGO) test --release --locked
	$(BIN) check scenarios/ --trials $(CHECK_TRIALS)

## The expectations alone, at the files' own trial counts and at $(CHECK_TRIALS).
check: build
	$(BIN) check scenarios/
	$(BIN) check scenarios/ --trials $(CHECK_TRIALS)

## Criterion benchmarks (layer cycle, whole trials, decide latency), then end-to-end throughput:
## trials per second of summaries-only batches of experiment 3 on 1 and 2 threads.
BENCH_TRIALS ?= 20000
bench: build
	$(CARGO) bench --locked --bench layer
	@for t in 1 2; do \
	  start=$$(date +%s.%N); \
	  $(BIN) check scenarios/exp3_human_safety.toml --trials $(BENCH_TRIALS) --threads $$t > /dev/null; \
	  end=$$(date +%s.%N); \
	  awk -v n=$(BENCH_TRIALS) -v s=$$start -v e=$$end -v t=$$t 'BEGIN { printf "exp3, %d trials, summaries only, %d thread(s): %.0f trials/s\n", n, t, n / (e - s) }'; \
	done

lint:
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets --locked -- -D warnings

fmt:
	$(CARGO) fmt

clean:
	$(CARGO) clean
	rm -rf results/*/
