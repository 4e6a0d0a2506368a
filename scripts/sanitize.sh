#!/usr/bin/env bash
# Bounded sanitizer and fuzz jobs (run by scripts/test.sh after the main
# suite). Two clang builds, kept between runs:
#   ${SAN_BUILD_DIR:-build-san}: ASan + UBSan (-fno-sanitize-recover=all:
#     every finding is fatal) and libFuzzer coverage, every target (the
#     libraries, the petune executable, every test suite, the fuzzers) but
#     only the Eigen::Dynamic follower kernel (PETUNE_FIXED_KERNELS=OFF: the
#     fixed-size kernels are most of the build time and the same template;
#     test_simulator_variants compares them with the dynamic kernel in the
#     main build) and no benchmark;
#   ${TSAN_BUILD_DIR:-build-tsan}: ThreadSanitizer, test_tuning and test_search only.
# Jobs:
#   1. every test suite under ASan + UBSan + LeakSanitizer (core, io,
#      theory, objectives, tuning, export, CLI and plot tests), except the
#      tests labelled `asan_slow` (tests/asan_slow.cmake says which and why:
#      whole searches and many full simulations, hours in this build);
#   2. ThreadSanitizer over the thread pool and the batch evaluator
#      (ThreadPool.*, BatchEvaluator.*: tests/search/test_thread_pool.cpp)
#      and whole tune / pareto runs compared across thread counts;
#   3. libFuzzer, ${PETUNE_FUZZ_SECONDS:-30} s per target: petune_fuzz_problem
#      (ReadJsonFile, --set, ParseProblem and the ProblemToJson round trip),
#      petune_fuzz_spec (the tuning spec, its parameter space and pareto
#      section) and petune_fuzz_journal (--resume's reader on a corrupted
#      run.sqlite).
# PETUNE_SKIP_SANITIZE=1 skips everything, PETUNE_SKIP_FUZZ=1 the fuzzing,
# PETUNE_SKIP_TSAN=1 the ThreadSanitizer job.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${PETUNE_SKIP_SANITIZE:-0}" = 1 ]; then
  echo "sanitizer and fuzz jobs: skipped (PETUNE_SKIP_SANITIZE=1)"
  exit 0
fi
bash scripts/install-deps.sh
BUILD_DIR=${SAN_BUILD_DIR:-build-san}
TSAN_DIR=${TSAN_BUILD_DIR:-build-tsan}
FUZZ_SECONDS=${PETUNE_FUZZ_SECONDS:-30}
START=$SECONDS

# Reports with function names and file:line.
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
  export TSAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi

echo "== sanitizer build (clang-14, ASan+UBSan, Dynamic kernel only) in $BUILD_DIR"
T0=$SECONDS
# -O1 keeps the tests fast enough, -g1 gives file:line in reports; NDEBUG
# stays undefined so that Eigen's own index and size assertions are on too.
# Warnings are GCC's job (the main build has -Werror); clang's extra ones
# must not fail this job. core, io, theory, objectives, the executable and
# the test targets of several files are unity builds, as in the main build,
# and tuning, the executable and the tests have precompiled headers, as in
# every clang build (cmake/build_speed.cmake: PETUNE_UNITY, PETUNE_PCH).
CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD_DIR" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  -DPETUNE_SANITIZE=ON -DPETUNE_FUZZ=ON -DPETUNE_FIXED_KERNELS=OFF \
  -DPETUNE_BUILD_BENCHMARKS=OFF -DPETUNE_WERROR=OFF -DCMAKE_UNITY_BUILD=OFF \
  -UCMAKE_PROJECT_INCLUDE >/dev/null  # a build dir of before cmake/build_speed.cmake cached it
cmake --build "$BUILD_DIR" --parallel "$(nproc)"
echo "sanitizer build: $((SECONDS - T0)) s"

echo "== ASan+UBSan: every test suite (label asan_slow excluded)"
T0=$SECONDS
(
  export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:${ASAN_OPTIONS:-}"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
  # The runs' report.html without simulating their designs again (docs/report.md):
  # seconds per simulation here, for pages the Release tests check.
  export PETUNE_REPORT_SIMULATIONS=0
  ctest --test-dir "$BUILD_DIR" -LE asan_slow --output-on-failure --parallel "$(nproc)" \
    --timeout 600
)
echo "ASan+UBSan tests: ok ($((SECONDS - T0)) s)"

if [ "${PETUNE_SKIP_TSAN:-0}" = 1 ]; then
  echo "ThreadSanitizer: skipped (PETUNE_SKIP_TSAN=1)"
else
  echo "== ThreadSanitizer build (clang-14, test_tuning and test_search only) in $TSAN_DIR"
  T0=$SECONDS
  # The flags by hand (PETUNE_SANITIZE is ASan's); one test target.
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$TSAN_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    "-DCMAKE_CXX_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
    "-DCMAKE_C_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DPETUNE_FIXED_KERNELS=OFF \
    -DPETUNE_BUILD_BENCHMARKS=OFF -DPETUNE_WERROR=OFF -DCMAKE_UNITY_BUILD=OFF \
    -UCMAKE_PROJECT_INCLUDE >/dev/null  # as above
  cmake --build "$TSAN_DIR" --parallel "$(nproc)" --target test_tuning test_search
  echo "ThreadSanitizer build: $((SECONDS - T0)) s"
  T0=$SECONDS
  # The pool itself, the batch evaluator (in order, exceptions), one
  # Simulator shared by the pool's threads, and whole tune and pareto runs
  # on 1 and 2 threads (about 50 s: this build has no coverage counters).
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:${TSAN_OPTIONS:-}" \
    ctest --test-dir "$TSAN_DIR" --output-on-failure --parallel "$(nproc)" --timeout 600 \
    -R '^(ThreadPool|BatchEvaluator|EvaluateSteady)\.|^Run\.(Nlopt)?DeterministicAcrossThreadCounts$|^ParetoRun\.IdenticalFrontsWithOneAndTwoThreads$'
  echo "ThreadSanitizer tests: ok ($((SECONDS - T0)) s)"
fi

if [ "${PETUNE_SKIP_FUZZ:-0}" = 1 ]; then
  echo "fuzzing: skipped (PETUNE_SKIP_FUZZ=1)"
  exit 0
fi
export ASAN_OPTIONS="detect_leaks=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
FUZZ_BIN=$BUILD_DIR/fuzz
FUZZ_DIR=$BUILD_DIR/fuzz-runs

# fuzz TARGET EXTRA_ARGS...: one libFuzzer run of FUZZ_SECONDS over
# $FUZZ_DIR/TARGET/{corpus,seeds} (the corpus grows in the build directory
# and is kept between runs, never committed); on a finding, the report and
# how to reproduce it.
fuzz() {
  local target=$1
  shift
  local dir=$FUZZ_DIR/$target
  local t0=$SECONDS
  echo "== fuzz: $target, ${FUZZ_SECONDS} s"
  mkdir -p "$dir/corpus" "$dir/seeds" "$dir/artifacts"
  rm -f "$dir"/artifacts/*
  local status=0
  "$FUZZ_BIN/$target" -max_total_time="$FUZZ_SECONDS" -timeout=10 \
    -artifact_prefix="$dir/artifacts/" -print_final_stats=1 "$@" \
    "$dir/corpus" "$dir/seeds" >"$dir/fuzz.log" 2>&1 || status=$?
  grep -E '^(Done|stat::(number_of_executed_units|average_exec_per_sec|new_units_added))' \
    "$dir/fuzz.log" || true
  if [ "$status" -ne 0 ]; then
    # libFuzzer's own lines and the sanitizer's, without the per-input
    # progress lines.
    grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)|^[[:space:]]+NEW_FUNC' \
      "$dir/fuzz.log" | tail -n 80 >&2
    echo "fuzz: $target FAILED (exit $status); log $dir/fuzz.log; reproduce with" >&2
    for artifact in "$dir"/artifacts/*; do
      [ -e "$artifact" ] && echo "  $FUZZ_BIN/$target $artifact" >&2
    done
    exit 1
  fi
  echo "fuzz: $target ok ($((SECONDS - t0)) s)"
}

# Problem files: fuzz/seeds/ and the bundled problems, bare and followed by
# --set assignments after NUL bytes (the input format of fuzz/fuzz_problem.cpp).
mkdir -p "$FUZZ_DIR/petune_fuzz_problem/seeds"
cp fuzz/seeds/*.json "$FUZZ_DIR/petune_fuzz_problem/seeds/"
for problem in examples/*/problem.json; do
  name=$(basename "$(dirname "$problem")")
  cp "$problem" "$FUZZ_DIR/petune_fuzz_problem/seeds/$name.json"
  { cat "$problem"
    printf '\0%s' sigma.1=0.5 T=0.02 petm_c=true trigger_rule=and observer_input=omega \
      horizon=1e400 'K.1=[[-6,-4]]' zeta2=0.5 rho=0 max_step=0.001 step_limit=10
  } >"$FUZZ_DIR/petune_fuzz_problem/seeds/$name-overrides"
done
# Nesting past the reader's depth limit (io::kMaxJsonDepth = 256; issue 31,
# item 1): under a known key of the file and in a --set value.
deep=$(printf '%.0s[' $(seq 300))$(printf '%.0s]' $(seq 300))
printf '{"system": {"leader": {"S": %s}}}' "$deep" \
  >"$FUZZ_DIR/petune_fuzz_problem/seeds/deep-nesting.json"
{ cat examples/paper/problem.json; printf '\0sigma=%s' "$deep"; } \
  >"$FUZZ_DIR/petune_fuzz_problem/seeds/deep-nesting-override"
fuzz petune_fuzz_problem -dict=fuzz/problem.dict

# Tuning specs: every bundled spec (tune, pareto, design files).
mkdir -p "$FUZZ_DIR/petune_fuzz_spec/seeds"
for spec in examples/*/*.json; do
  case $spec in */problem.json) continue ;; esac
  cp "$spec" "$FUZZ_DIR/petune_fuzz_spec/seeds/$(basename "$(dirname "$spec")")-$(basename "$spec")"
done
sed "s/\"budget\": *[0-9]*/\"budget\": $deep/" examples/paper/tune.json \
  >"$FUZZ_DIR/petune_fuzz_spec/seeds/deep-nesting.json"
fuzz petune_fuzz_spec -dict=fuzz/spec.dict

# Journals: a real one, written by a short tune run of the sanitizer build
# (1 s horizon: quick in this build; a run.sqlite of a few pages, which
# -max_len lets mutations keep whole).
seed_journal=$FUZZ_DIR/petune_fuzz_journal/seeds/run.sqlite
if [ ! -s "$seed_journal" ]; then
  mkdir -p "$FUZZ_DIR/petune_fuzz_journal/seeds" "$FUZZ_DIR/journal-run"
  # A numeric limit: with a 1 s horizon the start does not converge, so a
  # "baseline" constraint would be refused (issue 16).
  sed 's/convergence_time <= baseline/convergence_time <= 100/' examples/paper/tune.json \
    >"$FUZZ_DIR/journal-spec.json"
  "$BUILD_DIR/cli/petune" tune examples/paper/problem.json --set horizon=1 \
    --spec "$FUZZ_DIR/journal-spec.json" --budget 3 --threads 1 --out "$FUZZ_DIR/journal-run" \
    >/dev/null 2>&1 || true
  cp "$FUZZ_DIR/journal-run/run.sqlite" "$seed_journal"
fi
fuzz petune_fuzz_journal -max_len=65536
echo "sanitizer and fuzz jobs: ok ($((SECONDS - START)) s in all)"
