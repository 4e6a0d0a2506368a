#!/usr/bin/env bash
# Bounded sanitizer and fuzz jobs (run by scripts/test.sh after the main
# suite). One clang build in ${SAN_BUILD_DIR:-build-san}: ASan + UBSan
# (-fno-sanitize-recover=all: every finding is fatal), libFuzzer coverage,
# only the Eigen::Dynamic follower kernel (PETUNE_FIXED_KERNELS=OFF) and no
# benchmark, tuning or CLI targets, so that it builds in a few minutes.
#   1. the core, io and theory test suites (simulator loop, problem parser and
#      its error paths, theory) under ASan + UBSan + LeakSanitizer;
#   2. fuzz/petune_fuzz_problem (ReadJsonFile, --set, ParseProblem and the
#      ProblemToJson round trip) for ${PETUNE_FUZZ_SECONDS:-60} s, seeded
#      with examples/*/problem.json.
# PETUNE_SKIP_SANITIZE=1 skips both, PETUNE_SKIP_FUZZ=1 only the fuzzing.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${PETUNE_SKIP_SANITIZE:-0}" = 1 ]; then
  echo "sanitizer and fuzz jobs: skipped (PETUNE_SKIP_SANITIZE=1)"
  exit 0
fi
bash scripts/install-deps.sh
BUILD_DIR=${SAN_BUILD_DIR:-build-san}
FUZZ_SECONDS=${PETUNE_FUZZ_SECONDS:-60}
START=$SECONDS

echo "== sanitizer build (clang-14, ASan+UBSan, Dynamic kernel only) in $BUILD_DIR"
# -O1 keeps the tests fast enough, -g1 gives file:line in reports; NDEBUG
# stays undefined so that Eigen's own index and size assertions are on too.
# Warnings are GCC's job (the main build has -Werror); clang's extra ones
# must not fail this job. A unity build compiles Eigen's decompositions once
# per target instead of once per file (about a third less build time); it
# needs distinct names for file-local helpers within a target, so when it
# fails the build is done again file by file.
configure() {
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    -DPETUNE_SANITIZE=ON -DPETUNE_FUZZ=ON -DPETUNE_FIXED_KERNELS=OFF \
    -DPETUNE_BUILD_BENCHMARKS=OFF -DPETUNE_WERROR=OFF -DCMAKE_UNITY_BUILD="$1" >/dev/null
}
build() {
  cmake --build "$BUILD_DIR" --parallel "$(nproc)" \
    --target test_simulator test_io test_theory petune_fuzz_problem
}
configure ON
if ! build; then
  echo "sanitizer build: the unity build failed (two files of a target defining the same" \
    "file-local name?); building file by file" >&2
  configure OFF
  build
fi
echo "sanitizer build: $((SECONDS - START)) s"

# Reports with function names and file:line.
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"

echo "== ASan+UBSan: core, io and theory tests"
T0=$SECONDS
# Only these three test executables are built; the others' placeholders
# (<target>_NOT_BUILT) are excluded.
ctest --test-dir "$BUILD_DIR" -E '_NOT_BUILT$' --output-on-failure --parallel "$(nproc)" \
  --timeout 600
echo "ASan+UBSan tests: ok ($((SECONDS - T0)) s)"

if [ "${PETUNE_SKIP_FUZZ:-0}" = 1 ]; then
  echo "fuzzing: skipped (PETUNE_SKIP_FUZZ=1)"
  exit 0
fi
echo "== fuzz: problem file parser and --set overrides, ${FUZZ_SECONDS} s"
T0=$SECONDS
FUZZ_DIR=$BUILD_DIR/fuzz
# Seeds: fuzz/seeds/ and the bundled problems, bare and followed by --set
# assignments after NUL bytes (the input format of fuzz/fuzz_problem.cpp).
# The corpus grows in the build directory and is kept between runs (never
# committed).
mkdir -p "$FUZZ_DIR/seeds" "$FUZZ_DIR/corpus" "$FUZZ_DIR/artifacts"
for problem in examples/*/problem.json; do
  name=$(basename "$(dirname "$problem")")
  cp "$problem" "$FUZZ_DIR/seeds/$name.json"
  { cat "$problem"
    printf '\0%s' sigma.1=0.5 T=0.02 petm_c=true trigger_rule=and observer_input=omega \
      horizon=1e400 'K.1=[[-6,-4]]' zeta2=0.5 rho=0 max_step=0.001
  } >"$FUZZ_DIR/seeds/$name-overrides"
done
rm -f "$FUZZ_DIR"/artifacts/*
status=0
"$FUZZ_DIR/petune_fuzz_problem" -max_total_time="$FUZZ_SECONDS" -timeout=10 \
  -dict=fuzz/problem.dict -artifact_prefix="$FUZZ_DIR/artifacts/" -print_final_stats=1 \
  "$FUZZ_DIR/corpus" "$FUZZ_DIR/seeds" fuzz/seeds >"$FUZZ_DIR/fuzz.log" 2>&1 || status=$?
grep -E '^(Done|stat::(number_of_executed_units|average_exec_per_sec|new_units_added))' \
  "$FUZZ_DIR/fuzz.log" || true
if [ "$status" -ne 0 ]; then
  # The report: libFuzzer's own lines and the sanitizer's, without the
  # per-input progress lines.
  grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)|^[[:space:]]+NEW_FUNC' \
    "$FUZZ_DIR/fuzz.log" | tail -n 80 >&2
  echo "fuzz: FAILED (exit $status); log $FUZZ_DIR/fuzz.log; reproduce with" >&2
  for artifact in "$FUZZ_DIR"/artifacts/*; do
    [ -e "$artifact" ] && echo "  $FUZZ_DIR/petune_fuzz_problem $artifact" >&2
  done
  exit 1
fi
echo "fuzz: ok ($((SECONDS - T0)) s)"
echo "sanitizer and fuzz jobs: ok ($((SECONDS - START)) s in all)"
