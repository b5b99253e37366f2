#!/usr/bin/env bash
# Coverage-guided fuzzing of case parsing and validation (fuzz/fuzz_targets/parse_case.rs) with
# cargo-fuzz/libFuzzer, on stable Rust (no sanitizer, so no nightly needed).
#   scripts/fuzz.sh [seconds]     (default 600)
#   FUZZ_OVERFLOW_CHECKS=0 scripts/fuzz.sh   release build as in `cargo test --release` (default:
#                                            debug assertions and overflow checks on, as in `cargo test`)
# New inputs go to fuzz/corpus/parse_case (git-ignored); the kept corpora (tests/fuzz-corpus,
# tests/fuzz-corpus-libfuzzer, replayed by tests/fuzz_corpus.rs) and the shipped cases are
# read-only seeds. To refresh the kept libFuzzer corpus after a run:
#   cargo fuzz cmin -s none -a parse_case fuzz/corpus/parse_case
#   rm -r tests/fuzz-corpus-libfuzzer && cp -r fuzz/corpus/parse_case tests/fuzz-corpus-libfuzzer
# A panic is kept in fuzz/artifacts/parse_case/ and fails the script.
set -euo pipefail

secs="${1:-600}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install --locked cargo-fuzz
fi

corpus=fuzz/corpus/parse_case
seeds=fuzz/corpus/parse_case-seeds
mkdir -p "$corpus" fuzz/artifacts
# The shipped and test cases, refreshed each run.
rm -rf "$seeds" && mkdir -p "$seeds"
cp cases/*.toml tests/data/*.toml "$seeds"/
log=fuzz/artifacts/parse_case.log

# -s none: no sanitizer (works on stable). -a: debug assertions and overflow checks; -O: without.
# -timeout=1: a second per input at most; rss limit: libFuzzer's 2048 MB.
build=-a
if [[ "${FUZZ_OVERFLOW_CHECKS:-1}" == 0 ]]; then build=-O; fi
set +e
cargo fuzz run -s none "$build" parse_case "$corpus" "$seeds" tests/fuzz-corpus tests/fuzz-corpus-libfuzzer -- \
    -max_total_time="$secs" -timeout=1 -rss_limit_mb=2048 -print_final_stats=1 2>&1 |
    tee "$log" | grep --line-buffered -v -E '^#[0-9]+\s+(NEW|REDUCE)|^\s+NEW_FUNC'
rc="${PIPESTATUS[0]}"
set -e

echo "--- final stats (full log: $log)"
grep -E 'DONE|^Done|^stat::|panicked|SUMMARY|Test unit written' "$log" || true
exit "$rc"
