#!/usr/bin/env bash
# The GPU throughput benchmark (benches/gpu_step.rs) on a machine with a real GPU, from a bench
# binary built elsewhere (such machines may have no compiler and no network). On the build machine:
#
#   ./scripts/gpu-bench-device.sh --prepare      # builds the bench, copies it (stripped) to .device/
#
# then, on the GPU machine, from the repository root (with .device/ and the cases/ folder):
#
#   ./scripts/gpu-bench-device.sh [OUT_DIR]      # dp 0.024 .. 0.0021: 1.2e4 .. 1.0e7 particles, ~10 s each
#
# It prints and writes OUT_DIR/gpu-bench.md: particles, s/step, particle-steps/s, bytes per
# particle, GPU memory, and the adapter. GPU_BENCH_DP and GPU_BENCH_SECONDS override the sizes
# and the time per size. Vulkan loaders: if `ldconfig -p` lists no libvulkan, the .deb files in
# .gl/ (libvulkan1) are unpacked first when present.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--prepare" ]]; then
    cargo build --release --locked --bench gpu_step
    bin=$(ls -t target/release/deps/gpu_step-* | grep -v '\.d$' | head -1)
    mkdir -p .device
    cp "$bin" .device/gpu_step
    strip .device/gpu_step 2>/dev/null || true
    ls -l .device/gpu_step
    exit 0
fi
out=${1:-${OUT:-out/gpu-bench}}
mkdir -p "$out"
if ! ldconfig -p 2>/dev/null | grep -q libvulkan && compgen -G ".gl/*.deb" >/dev/null; then
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
fi
export GPU_BENCH_DP=${GPU_BENCH_DP:-0.024,0.011,0.0077,0.005,0.0035,0.0021}
export GPU_BENCH_SECONDS=${GPU_BENCH_SECONDS:-10}
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv 2>/dev/null | tee "$out/nvidia-smi.csv" || true
# The bench reads cases/dambreak-3d.toml from the folder it was built in: point it here.
CARGO_MANIFEST_DIR=$PWD .device/gpu_step | tee "$out/gpu-bench.md"
