#!/usr/bin/env bash
# Realisations of cases/lobovsky-2d.toml at one dp, to read the impact peak and the pressure after
# it as distributions (the experiments' band comes from about 100 repeats; one run is one draw).
#
#   scripts/lobovsky-ensemble.sh DP N OUT [JOBS [RUN-ARGS...]]
#
# Run k (0 … N−1) is the case with the CFL number 0.2·(1 + k·10⁻³) and the experiment's 20 kHz
# gauge rate, to t = 0.615 s (t/T 3.52), one thread each, JOBS at a time (default: the number of
# cores); RUN-ARGS go to each `debris-sph run` (a formulation variant, say --set
# formulation.slip=noslip; give each variant its own OUT). The CFL change alters only the
# time-step sequence (by 0.1 % per k, far below the time discretisation error), so the runs are
# the same model on the same particles; the differences between them are what the flow does with
# a perturbation that small. A run that finished in OUT before (its log ends with the summary) is
# kept, so a larger N extends an ensemble. Then scripts/compare-lobovsky.py prints every run and
# the ensemble's medians and ranges.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ $# -lt 3 ]; then
    sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
dp="$1" n="$2" out="$3" jobs="${4:-$(nproc)}"
shift $(($# < 4 ? $# : 4))
bin="${DEBRIS_SPH_BIN:-$root/target/release/debris-sph}"
[ -x "$bin" ] || { echo "no $bin: build it with cargo build --release (or set DEBRIS_SPH_BIN)" >&2; exit 1; }
python="${PYTHON:-$root/.venv/bin/python}"
mkdir -p "$out"
todo=()
for k in $(seq 0 $((n - 1))); do
    if [ -f "$out/k$k/lobovsky-2d-k$k.h5" ] && grep -q '^output ' "$out/k$k.log" 2>/dev/null; then
        echo "run k$k: finished before, kept ($out/k$k)"
        continue
    fi
    todo+=("$k")
    cfl=$(awk -v k="$k" 'BEGIN { printf "%.6f", 0.2 * (1 + k * 1e-3) }')
    sed -e "s/^cfl = 0\.2\b.*/cfl = $cfl/" \
        -e "s/^gauge_interval = .*/gauge_interval = 0.00005/" \
        -e "s/^name = \"lobovsky-2d\"/name = \"lobovsky-2d-k$k\"/" \
        "$root/cases/lobovsky-2d.toml" > "$out/lobovsky-2d-k$k.toml"
    grep -q "^cfl = $cfl" "$out/lobovsky-2d-k$k.toml" || { echo "could not set cfl in the case copy" >&2; exit 1; }
done
[ ${#todo[@]} -eq 0 ] || printf '%s\n' "${todo[@]}" | xargs -P "$jobs" -I{} sh -c \
    'b="$0" o="$1" d="$2"; shift 2; "$b" run "$o/lobovsky-2d-k{}.toml" --dp "$d" --t-end 0.615 --threads 1 --no-snapshots --out "$o/k{}" "$@" > "$o/k{}.log" 2>&1 || { echo "run k{} failed: $o/k{}.log" >&2; exit 255; }' \
    "$bin" "$out" "$dp" "$@"
files=()
for k in $(seq 0 $((n - 1))); do files+=("$out/k$k/lobovsky-2d-k$k.h5=k$k"); done
"$python" "$root/scripts/compare-lobovsky.py" "${files[@]}"
