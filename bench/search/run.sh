#!/usr/bin/env bash
# Search-quality benchmark (docs/search-benchmark.md): every method x seed x
# problem as a `petune pareto` run, then one table (hypervolume at the
# problem's fixed reference point, fewest messages at the starting design's
# convergence time, evaluations, wall time, evaluations per second).
#
#   bash bench/search/run.sh [SEEDS] [METHODS] [PROBLEMS]
#   e.g. bash bench/search/run.sh "1 2 3 4 5" "petune nsga2-before random" \
#          "paper heterogeneous bench/search/systems/chain8 bench/search/systems/tree6"
#
# Methods: petune (the problem's spec as it is), nsga2-before (the same spec
# as petune's NSGA-II ran before the scope and the tied stage: no tied stage,
# no scope, nothing pruned), random (uniform batches, the same scope),
# steady (the spec with `evaluation: steady-state`: asynchronous evaluation,
# docs/pareto.md; LAG=N sets its lag).
# BUDGET=N replaces every spec's budget (equal for all methods; the tied
# stage stays its share of it).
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
# A problem is a directory with problem.json and pareto.json: examples/NAME
# for a bare name, else the path (bench/search/systems/chain8, tree6: the
# generated 8- and 6-follower third-order systems).
problem_dir() { if [ -d "$1" ]; then echo "$1"; else echo "examples/$1"; fi; }
for problem in $PROBLEMS; do
  pdir=$(problem_dir "$problem")
  tag=$(basename "$pdir")
  for method in $METHODS; do
    spec="$OUT/$tag-$method.json"
    python3 - "$pdir/pareto.json" "$method" "$spec" "${BUDGET:-}" <<'PY'
import json, os, sys
src, method, dst, budget = sys.argv[1:]
spec = json.load(open(src))
if budget:
    spec["budget"] = int(budget)
p = spec.setdefault("pareto", {})
if method == "nsga2-before":
    p["tied_fraction"] = 0
    p["scope"] = False
    p["initial_spread"] = 0
elif method == "random":
    p["algorithm"] = "random"
elif method == "steady":
    p["evaluation"] = "steady-state"
    if os.environ.get("LAG"):
        p["lag"] = int(os.environ["LAG"])
json.dump(spec, open(dst, "w"), indent=1)
PY
    for seed in $SEEDS; do
      dir="$OUT/$tag-$method-$seed"
      "$PETUNE" pareto "$pdir/problem.json" --spec "$spec" --seed "$seed" \
        --out "$dir" --json > "$dir.summary.json" 2>/dev/null || true
    done
  done
done
python3 bench/search/table.py "$OUT" "$SEEDS" "$METHODS" "$PROBLEMS"
