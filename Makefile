# RapierWorld: the commands a user and CI run. `make help` lists them.
CARGO ?= cargo
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip

.PHONY: help lint test test-rust test-learning test-python python compare compare-sequence compare-quick compare-fidelity demo bench bench-anchors bench-python bench-train clean

help:
	@echo "make test           the whole test suite (what CI runs): lint, Rust tests, then the Python tests in $(VENV)"
	@echo "make lint           cargo fmt --check, clippy and rustdoc with warnings as errors, ruff (ruff.toml)"
	@echo "make test-rust      cargo test --workspace --release"
	@echo "make test-learning  the long learning tests: SAC learns reach on every task over 5 seeds, on two model sets (26 min measured for the first)"
	@echo "make test-python    build the rapierworld package into $(VENV) (created if missing) and run python_tests/"
	@echo "make python         create $(VENV) with the rapierworld package and its test dependencies"
	@echo "make compare        main job: stable-baselines3 SAC and Rust SAC learn drawer-close side by side (2 seeds,"
	@echo "                    30 000 env steps, about 4 min); writes results/demo/report.md and its plots"
	@echo "make compare-sequence  the paper's study at this machine's scale: HASAC over the four-task sequence vs SAC"
	@echo "                    from scratch, with the ablations (about an hour on 2 cores): results/sequence-quick/"
	@echo "make compare-quick  the single-task study on drawer-open (14.8 min measured on 2 cores): results/quick/report.md"
	@echo "make compare-fidelity  stable-baselines3 SAC on RapierWorld and on MuJoCo Meta-World (MT1), drawer-close"
	@echo "                    and window-open, 3 seeds (about an hour on 2 cores): results/fidelity/, docs/studies/fidelity.md"
	@echo "make demo           run Meta-World's scripted controllers on the four tasks and print their results"
	@echo "make bench          criterion benchmarks of step/reset (env crate)"
	@echo "make bench-anchors  Rust env throughput vs Meta-World (MuJoCo) and envpool, same machine, same run"
	@echo "make bench-python   Gymnasium env / vector env throughput vs Meta-World and envpool, same run"
	@echo "make bench-train    training throughput: stable-baselines3, sbx, Rust fp32 and bf16, same run"

test: lint test-rust test-python

# The linter, pinned so that a fresh machine checks with the same rules (ruff.toml).
RUFF_VERSION := 0.17.7
$(VENV)/.ruff:
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q "ruff==$(RUFF_VERSION)"
	touch $@

# Formatting, lints (warnings are errors) and docs (broken links are errors) of the Rust crates; ruff over the Python.
lint: $(VENV)/.ruff
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps
	$(VENV)/bin/ruff check .

test-rust:
	$(CARGO) test --workspace --release

# Not in `make test`: learning over several seeds at the pilot's budgets (agents/tests/learning.rs).
test-learning:
	$(CARGO) test --release -p rapierworld-agents --test learning -- --ignored --nocapture

# The virtual environment: the package's dependencies and the test extras (torch comes with
# stable-baselines3: a few minutes and ~6 GB the first time). Rebuilt when pyproject.toml changes.
$(VENV)/.deps: bindings/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "./bindings[test]"
	touch $@ $(VENV)/.wheel-built  # that install built the wheel from the current sources

# The anchors of the speed comparisons (Meta-World, envpool).
$(VENV)/.bench: $(VENV)/.deps
	$(PIP) install -q "./bindings[bench]"
	touch $@ $(VENV)/.wheel-built

# The wheel is rebuilt (about 3.6 min) only when a source it is built from changed since the last install, and not
# right after an install of the package with its extras (.wheel-built: that built it from the sources of its time, so
# it counts only while no source is newer than it: a source edited after `make bench-anchors` still rebuilds).
WHEEL_SOURCES := $(shell find env/src agents/src bindings/src bindings/python -type f -not -path '*/__pycache__/*') \
	Cargo.toml Cargo.lock env/Cargo.toml agents/Cargo.toml bindings/Cargo.toml bindings/pyproject.toml
$(VENV)/.wheel: $(VENV)/.deps $(WHEEL_SOURCES)
	if [ -f $(VENV)/.wheel-built ] && [ -z "$$(find $(WHEEL_SOURCES) -newer $(VENV)/.wheel-built)" ]; then \
		rm $(VENV)/.wheel-built; \
	else \
		rm -f $(VENV)/.wheel-built; $(PIP) install -q --no-deps --force-reinstall ./bindings; \
	fi
	touch $@

python: $(VENV)/.wheel

# Under `make test` (and CI) a test requirement that is missing fails its tests instead of skipping them.
test-python: python
	cd python_tests && RAPIERWORLD_TEST_REQUIRE_ALL=1 ../$(PY) -m pytest -q -p no:cacheprovider .

compare: python
	$(PY) -m rapierworld.compare run --preset demo --out results/demo --jobs 2
	$(PY) -m rapierworld.compare report results/demo

compare-sequence: python
	$(PY) -m rapierworld.compare run --preset sequence-quick --out results/sequence-quick --jobs 2
	$(PY) -m rapierworld.compare report results/sequence-quick

compare-quick: python
	$(PY) -m rapierworld.compare run --preset quick --out results/quick --jobs 2
	$(PY) -m rapierworld.compare report results/quick

compare-fidelity: python
	$(PY) -m rapierworld.compare run --preset fidelity --out results/fidelity --jobs 2
	$(PY) -m rapierworld.compare report results/fidelity

# Built like the tests (--workspace, release): after `make test` nothing is compiled again.
demo:
	$(CARGO) build --workspace --release --examples --bins
	target/release/examples/scripted 20

bench:
	$(CARGO) bench -p rapierworld-env --bench step

bench-anchors: $(VENV)/.bench
	$(CARGO) build --profile dist -p rapierworld-env --examples
	$(PY) benches/env_anchors.py --rust target/dist/examples/speed

bench-python: $(VENV)/.bench python
	$(PY) benches/python_anchors.py

bench-train: $(VENV)/.bench python
	$(PY) benches/train_throughput.py

clean:
	$(CARGO) clean
	rm -rf $(VENV)
