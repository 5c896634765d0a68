# Two entry points: `make demo` and `make test`. Both set everything up first
# (idempotent: nothing is reinstalled or rebuilt when nothing changed).
SHELL := /bin/bash
VENV := $(abspath .venv)
PY := $(VENV)/bin/python
STAMPS := .stamps
export PYO3_PYTHON := $(PY)
RUST_SRC := Cargo.toml $(wildcard Cargo.lock) $(shell find crates python/native -name '*.rs' -o -name 'Cargo.toml' -o -name '*.urdf' -o -name '*.json' 2>/dev/null | grep -v /target/)
# One target dir for the extension, the CLI and the tests: the dependency tree (rapier, parry,
# mcap, clap, ...) compiles once. maturin's extension-module setting changes
# only pyo3's build script, so only pyo3 and the crates above it (planner, eval, cli, native)
# rebuild when the extension and the workspace builds alternate.
MATURIN_TARGET := $(abspath target)

.PHONY: setup demo test lint bench clean

$(PY):
	python3 -m venv $(VENV)

$(STAMPS)/deps: requirements.txt | $(PY)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.txt
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/native: $(STAMPS)/deps $(RUST_SRC) pyproject.toml
	CARGO_TARGET_DIR=$(MATURIN_TARGET) VIRTUAL_ENV=$(VENV) PATH=$(VENV)/bin:$$PATH \
		$(VENV)/bin/maturin develop --release --quiet
	@touch $@

# After the extension: `maturin develop` writes the package's own `regrasp` script (the
# extension's copy of the command line, what a wheel installs) here, and the venv keeps the
# cargo binary.
$(VENV)/bin/regrasp: $(STAMPS)/deps $(STAMPS)/native $(RUST_SRC)
	cargo build --release --locked -p regrasp-cli
	install -m 755 target/release/regrasp $@

# The optional extra `regrasp[ray]` (collect / eval on a Ray cluster), for the tests.
$(STAMPS)/ray: $(STAMPS)/deps pyproject.toml
	$(PY) -m pip install -q $$($(PY) -c 'import tomllib; print(*tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["ray"])')
	@touch $@

setup: $(STAMPS)/native $(VENV)/bin/regrasp

demo: setup
	$(VENV)/bin/regrasp demo --out out/demo

# --release: clippy's build scripts and proc macros (syn, serde_derive, zstd-sys's C build, ...)
# are then the release build's, already compiled by the set-up, instead of a dev-profile copy.
lint: setup
	cargo fmt --all --check
	cargo clippy --workspace --all-targets --locked --release -- -D warnings
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests

# --release: the tests share the optimised dependencies the CLI was just built with (one
# full compile of rapier & co. instead of two) and the simulated episodes run at full speed.
test: setup $(STAMPS)/ray lint
	cargo test --workspace --locked --release
	$(PY) -m pytest -q

bench: setup
	cargo bench --workspace
	$(PY) -m pytest -q tests/python --benchmark-enable -k bench

clean:
	rm -rf $(STAMPS) target
