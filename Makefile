# RapierWorld: the commands a user and CI run. `make help` lists them.
CARGO ?= cargo
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip

.PHONY: help lint check check-rust check-python test test-rust test-learning test-python python wheel compare compare-sequence compare-quick compare-fidelity demo bench bench-anchors bench-python bench-train clean

help:
	@echo "make test           the whole test suite (what CI runs): lint, every Rust test, then every Python test in $(VENV)"
	@echo "make check          the contributors' fast lane: lint and the tests that take under a few seconds each"
	@echo "                    (not those marked slow, ray or mujoco; README.md, For contributors)"
	@echo "make lint           cargo fmt --check, clippy and rustdoc with warnings as errors, ruff (ruff.toml)"
	@echo "make test-rust      cargo test --workspace --release, the slow (#[ignore]d) tests included"
	@echo "make test-learning  the long learning tests: SAC learns reach on every task over 5 seeds, on two model sets"
	@echo "make test-python    build the wheel, install it into $(VENV) (created if missing) and run python_tests/"
	@echo "make wheel          the Python wheel (abi3, manylinux), built by maturin from the release build: $(WHEEL_DIR)/"
	@echo "make python         create $(VENV) with the rapierworld package and its test dependencies"
	@echo "make compare        main job: stable-baselines3 SAC and Rust SAC learn drawer-close side by side (2 seeds,"
	@echo "                    30 000 env steps); writes results/demo/report.md and its plots"
	@echo "make compare-sequence  the paper's study at this machine's scale: HASAC over the four-task sequence vs SAC"
	@echo "                    from scratch, with the ablations: results/sequence-quick/"
	@echo "make compare-quick  the single-task study on drawer-open: results/quick/report.md"
	@echo "make compare-fidelity  stable-baselines3 SAC on RapierWorld and on MuJoCo Meta-World (MT1), drawer-close"
	@echo "                    and window-open, 3 seeds: results/fidelity/, docs/studies/fidelity.md"
	@echo "make demo           run Meta-World's scripted controllers on the four tasks and print their results"
	@echo "make bench          criterion benchmarks of step/reset (env crate)"
	@echo "make bench-anchors  Rust env throughput vs Meta-World (MuJoCo) and envpool, same machine, same run"
	@echo "make bench-python   Gymnasium env / vector env throughput vs Meta-World and envpool, same run"
	@echo "make bench-train    training throughput: stable-baselines3, sbx, Rust fp32 and bf16, same run"

test: lint test-rust test-python

check: lint check-rust check-python

# The virtual environment's base: pip, the pinned linter (ruff.toml's rules) and maturin, the wheel's build backend
# (bindings/pyproject.toml), so that a fresh machine checks and builds with the same tools.
RUFF_VERSION := 0.17.7
MATURIN_VERSION := 1.16.0
$(VENV)/.base:
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "ruff==$(RUFF_VERSION)" "maturin==$(MATURIN_VERSION)"
	touch $@

# Formatting, lints (warnings are errors) and docs (broken links are errors) of the Rust crates; ruff over the Python.
lint: $(VENV)/.base
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps
	$(VENV)/bin/ruff check .

# Every Rust test: the slow ones are #[ignore]d (with the reason "slow") so that `check-rust` leaves them out.
test-rust:
	$(CARGO) test --workspace --release -- --include-ignored

check-rust:
	$(CARGO) test --workspace --release

# Not in `make test`: learning over several seeds at the pilot's budgets (agents/tests/learning_seeds.rs).
test-learning:
	$(CARGO) test --release -p rapierworld-agents --test learning_seeds -- --nocapture

# The wheel: maturin builds it from the workspace's release build, the one `cargo test --workspace --release` and
# the CLI use (so after `make test-rust` only the bindings crate is compiled), abi3 for CPython >= 3.10 and tagged
# manylinux where the build machine's glibc allows. Rebuilt when a source it is built from changed (bindings/build.rs
# records the commit of the same list, CODE, for every run.json).
WHEEL_DIR := target/wheels
WHEEL_SOURCES := $(shell find env/src agents/src bindings/src bindings/python -type f -not -path '*/__pycache__/*') \
	bindings/build.rs Cargo.toml Cargo.lock env/Cargo.toml agents/Cargo.toml bindings/Cargo.toml bindings/pyproject.toml
$(WHEEL_DIR)/.built: $(VENV)/.base $(WHEEL_SOURCES)
	rm -f $(WHEEL_DIR)/rapierworld-*.whl
	cd bindings && ../$(VENV)/bin/maturin build --release --out ../$(WHEEL_DIR)
	touch $@
wheel: $(WHEEL_DIR)/.built

# The package's dependencies and the test extras, read from the wheel's metadata (torch comes with stable-baselines3:
# a few minutes and ~6 GB the first time). Installed again when pyproject.toml changes.
$(VENV)/.deps: bindings/pyproject.toml | $(WHEEL_DIR)/.built
	$(PIP) install -q "$$(ls $(WHEEL_DIR)/rapierworld-*.whl)[test]"
	touch $@

# The anchors of the speed comparisons (Meta-World, envpool).
$(VENV)/.bench: $(VENV)/.deps
	$(PIP) install -q "$$(ls $(WHEEL_DIR)/rapierworld-*.whl)[bench]"
	touch $@

# The package itself, installed from the wheel whenever the wheel is newer than the last install.
$(VENV)/.wheel: $(VENV)/.deps $(WHEEL_DIR)/.built
	$(PIP) install -q --no-deps --force-reinstall $(WHEEL_DIR)/rapierworld-*.whl
	touch $@

python: $(VENV)/.wheel

# Under `make test` (and CI) a test requirement that is missing fails its tests instead of skipping them, and the
# wheel test installs $(WHEEL_DIR)'s wheel into a new virtual environment without cargo (python_tests/test_wheel.py).
PYTEST := cd python_tests && RAPIERWORLD_TEST_REQUIRE_ALL=1 ../$(PY) -m pytest -q -p no:cacheprovider
# Two workers (pytest-xdist), one file at a time on each, so a file's session fixtures (a smoke study, a Ray
# cluster) are made once per worker that runs it.
test-python: python
	$(PYTEST) -n 2 --dist loadfile --durations=15 .

check-python: python
	$(PYTEST) -m "not slow and not ray and not mujoco" .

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
	$(CARGO) build --release -p rapierworld-env --examples
	$(PY) benches/env_anchors.py --rust target/release/examples/speed

bench-python: $(VENV)/.bench python
	$(PY) benches/python_anchors.py

bench-train: $(VENV)/.bench python
	$(PY) benches/train_throughput.py

clean:
	$(CARGO) clean
	rm -rf $(VENV)
