#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: dependencies, Release
# build (tests, benchmark, executable), ctest, the benchmark smoke run, then
# the sanitizer and fuzz jobs (scripts/sanitize.sh; PETUNE_SKIP_SANITIZE=1
# skips them, PETUNE_SKIP_FUZZ=1 only the fuzzing).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build} bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure --parallel "$(nproc)" --timeout 600
# The benchmark must run (its figures are reported from separate, longer runs).
# The network benchmarks stop at N = 64 here (PETUNE_BENCH_MAX_N).
PETUNE_BENCH_MAX_N=64 "$BUILD_DIR/bench/petune_bench" --benchmark_min_time=0.05 >/dev/null
echo "benchmark smoke run: ok"
bash scripts/sanitize.sh
