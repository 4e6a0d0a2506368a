#!/usr/bin/env bash
# Search-quality benchmark (docs/search-benchmark.md): every method x seed x
# problem as a `petune pareto` run, then one table (hypervolume at the
# problem's fixed reference point, fewest messages at the starting design's
# convergence time, evaluations, wall time, evaluations per second).
#
#   bash bench/search/run.sh [SEEDS] [METHODS] [PROBLEMS]
#   e.g. bash bench/search/run.sh "1 2 3 4 5" "petune nsga2-before random" "paper heterogeneous"
#
# Methods: petune (the problem's spec as it is), nsga2-before (the same spec
# as petune's NSGA-II ran before the scope and the tied stage: no tied stage,
# no scope, nothing pruned), random (uniform batches, the same scope).
# Needs build/cli/petune (scripts/build.sh) and python3. Results in
# ${OUT:-runs/search-bench}/; the table goes to stdout.
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${1:-"1 2 3 4 5"}
METHODS=${2:-"petune nsga2-before random"}
PROBLEMS=${3:-"paper heterogeneous"}
OUT=${OUT:-runs/search-bench}
PETUNE=build/cli/petune
mkdir -p "$OUT"
for problem in $PROBLEMS; do
  for method in $METHODS; do
    spec="$OUT/$problem-$method.json"
    python3 - "examples/$problem/pareto.json" "$method" "$spec" <<'PY'
import json, sys
src, method, dst = sys.argv[1:]
spec = json.load(open(src))
p = spec.setdefault("pareto", {})
if method == "nsga2-before":
    p["tied_fraction"] = 0
    p["scope"] = False
    p["initial_spread"] = 0
elif method == "random":
    p["algorithm"] = "random"
json.dump(spec, open(dst, "w"), indent=1)
PY
    for seed in $SEEDS; do
      dir="$OUT/$problem-$method-$seed"
      "$PETUNE" pareto "examples/$problem/problem.json" --spec "$spec" --seed "$seed" \
        --out "$dir" --json > "$dir.summary.json" 2>/dev/null || true
    done
  done
done
python3 bench/search/table.py "$OUT" "$SEEDS" "$METHODS" "$PROBLEMS"
