# RapierWorld: the commands a user and CI run. `make help` lists them.
CARGO ?= cargo
PYTHON ?= python3
VENV ?= .venv

.PHONY: help test demo bench bench-anchors clean

help:
	@echo "make test           build and run the whole test suite (what CI runs)"
	@echo "make demo           run Meta-World's scripted controllers on the four tasks and print their results"
	@echo "make bench          criterion benchmarks of step/reset (env crate)"
	@echo "make bench-anchors  env throughput vs Meta-World (MuJoCo) and envpool, same machine, same run"

test:
	$(CARGO) test --workspace --release

demo:
	$(CARGO) run --release -p rapierworld-env --example scripted -- 20

bench:
	$(CARGO) bench -p rapierworld-env --bench step

$(VENV)/.anchors:
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q "metaworld>=3.0" "envpool>=1.2" numpy
	touch $@

bench-anchors: $(VENV)/.anchors
	$(CARGO) build --release -p rapierworld-env --examples
	$(VENV)/bin/python benches/env_anchors.py --rust target/release/examples/speed

clean:
	$(CARGO) clean
	rm -rf $(VENV)
