#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: dependencies, Release
# build (tests, benchmark, executable), ctest, the benchmark smoke run, then
# the build without the tuning wing (PETUNE_SKIP_MINIMAL=1 skips it), then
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
# The build without the tuning wing (PETUNE_BUILD_TUNING=OFF: no NLopt,
# SQLite or pagmo2; docs/design.md §4.1): the executable, the C controller's
# and the robustness study's suites, and tune's unavailable answer. Only the
# dynamic follower kernel (the fixed-size ones are the main build's).
if [ "${PETUNE_SKIP_MINIMAL:-0}" != 1 ]; then
  MIN_DIR=${MIN_BUILD_DIR:-build-notuning}
  T0=$SECONDS
  cmake -S . -B "$MIN_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPETUNE_BUILD_TUNING=OFF \
    -DPETUNE_FIXED_KERNELS=OFF -DPETUNE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$MIN_DIR" --parallel "$(nproc)" --target petune test_export_c test_objectives \
    test_robustness_cli test_cli_without_tuning
  ctest --test-dir "$MIN_DIR" --output-on-failure --parallel "$(nproc)" --timeout 600 \
    -R '^(ExportC|Metrics|MetricTable|Certificate|Quantile|RobustnessStudy|Scenarios|UncertainPlants|RobustnessCli|CliWithoutTuning)\.'
  echo "build without the tuning wing: ok ($((SECONDS - T0)) s)"
fi
bash scripts/sanitize.sh
