#!/usr/bin/env bash
# Sets up (idempotently) and runs every test: the Rust suites of all crates and the Python tests
# of the command line, its HDF5 output and the Python package (built as a wheel and installed in .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# The code's layout (rustfmt.toml); skipped where the toolchain has no rustfmt.
if cargo fmt --version >/dev/null 2>&1; then cargo fmt --all --check; else echo "rustfmt not installed: layout check skipped"; fi
# Lints of every target, warnings as errors (the workspace's lint table in Cargo.toml); skipped
# where the toolchain has no clippy.
if cargo clippy --version >/dev/null 2>&1; then
    cargo clippy --release --locked --workspace --all-targets -- -D warnings
else
    echo "clippy not installed: lint check skipped"
fi
cargo build --release --locked --workspace --all-targets
cargo test --release --locked --workspace
./scripts/build-wheel.sh
DEBRIS_SPH_BIN="$PWD/target/release/debris-sph" .venv/bin/python -m pytest -q tests/python
