#!/usr/bin/env bash
# Installs what debris-sph needs, idempotently: Debian packages (HDF5 for the output files, the
# Mesa lavapipe Vulkan driver for the GPU tests), and a Python virtual environment in .venv with
# h5py, numpy, pytest, matplotlib, maturin, tqdm, pandas and dask. Rust (cargo) must already be installed (https://rustup.rs).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(pkg-config libhdf5-dev mesa-vulkan-drivers)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

command -v cargo >/dev/null || { echo "setup: cargo not found; install Rust from https://rustup.rs" >&2; exit 1; }

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
if ! .venv/bin/python -c "import h5py, numpy, pytest, matplotlib, tqdm, pandas, dask.distributed, maturin" 2>/dev/null \
   || [ ! -x .venv/bin/patchelf ]; then
  echo "setup: installing Python packages into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  # maturin builds the wheel of the Python package (patchelf lets it bundle libhdf5 in it);
  # tqdm, pandas and dask are the package's optional progress bar and ensembles.
  .venv/bin/python -m pip install -q h5py numpy pytest matplotlib tqdm pandas "dask[distributed]" "maturin>=1.5,<2" patchelf
fi
