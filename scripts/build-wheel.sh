#!/usr/bin/env bash
# Builds the Python wheel of debris-sph (abi3, Python >= 3.9) into target/wheels and installs it
# into .venv. For development, `.venv/bin/maturin develop --release -m crates/py/Cargo.toml`
# (inside an activated .venv) rebuilds it in place.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
rm -f target/wheels/debris_sph-*.whl
# maturin bundles libhdf5 into the wheel and patches the library it links in place: relink it
# so that a second build starts from a clean one.
touch crates/py/src/lib.rs
(cd crates/py && maturin build --release --locked -i "$PWD/../../.venv/bin/python")
.venv/bin/python -m pip install -q --force-reinstall --no-deps target/wheels/debris_sph-*.whl
.venv/bin/python -c "import debris_sph; print('debris_sph', debris_sph.__version__, 'installed from', debris_sph.__file__)"
