#!/usr/bin/env bash
# Search-quality benchmark of `petune tune` (docs/search-benchmark.md): every
# method x seed x problem, minimising messages subject to a convergence time
# no slower than the starting design's, then one table (the best feasible
# message count per seed and its median, evaluations, wall time, evaluations
# per second).
#
#   bash bench/search/tune.sh [SEEDS] [METHODS] [PROBLEMS]
#   e.g. bash bench/search/tune.sh "1 2 3 4 5" "sbplx cobyla random" \
#          "paper heterogeneous bench/search/systems/chain8 bench/search/systems/tree6"
#
# A problem is a directory with problem.json and tune.json (examples/NAME for a
# bare name, else the path); without tune.json the parameters of its
# pareto.json are used with the objective above. Each method runs that spec
# with only method.name replaced (initial_step and everything else kept), so
# the methods see the same space, start and budget; a method written
# NAME:KEY=VALUE,... also sets those method options (e.g.
# memetic:penalty=300,segment=2000). BUDGET=N replaces the
# budget, THREADS=N the worker threads (default 2).
# Needs build/cli/petune (scripts/build.sh) and python3. Results in
# ${OUT:-runs/tune-bench}/; the table goes to stdout.
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${1:-"1 2 3 4 5"}
METHODS=${2:-"sbplx cobyla random"}
PROBLEMS=${3:-"paper heterogeneous"}
OUT=${OUT:-runs/tune-bench}
THREADS=${THREADS:-2}
PETUNE=build/cli/petune
mkdir -p "$OUT"
problem_dir() { if [ -d "$1" ]; then echo "$1"; else echo "examples/$1"; fi; }
for problem in $PROBLEMS; do
  pdir=$(problem_dir "$problem")
  tag=$(basename "$pdir")
  for method in $METHODS; do
    spec="$OUT/$tag-$method.json"
    python3 - "$pdir" "$method" "$spec" "${BUDGET:-}" <<'PY'
import json, os, sys
pdir, method, dst, budget = sys.argv[1:]
if os.path.exists(os.path.join(pdir, "tune.json")):
    spec = json.load(open(os.path.join(pdir, "tune.json")))
else:
    src = json.load(open(os.path.join(pdir, "pareto.json")))
    spec = {"parameters": src["parameters"],
            "objective": {"minimize": "messages",
                          "constraints": ["convergence_time <= baseline"]},
            "method": {"name": "sbplx", "initial_step": 0.2},
            "budget": 1500}
# "name" or "name:key=value,key=value" (method options, JSON values).
name, _, options = method.partition(":")
m = spec.setdefault("method", {})
if isinstance(m, str):
    m = spec["method"] = {"name": m}
m["name"] = name
for kv in filter(None, options.split(",")):
    k, _, v = kv.partition("=")
    m[k] = json.loads(v)
if budget:
    spec["budget"] = int(budget)
json.dump(spec, open(dst, "w"), indent=1)
PY
    for seed in $SEEDS; do
      dir="$OUT/$tag-$method-$seed"
      "$PETUNE" tune "$pdir/problem.json" --spec "$spec" --seed "$seed" --threads "$THREADS" \
        --out "$dir" --json > "$dir.summary.json" 2>/dev/null || true
    done
  done
done
python3 - "$OUT" "$SEEDS" "$METHODS" "$PROBLEMS" <<'PY'
import json, os, statistics, sys
out, seeds, methods, problems = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()
print("| problem | method | start | best feasible messages per seed | median | evaluations | wall s (median) | eval/s |")
print("|---|---|---|---|---|---|---|---|")
for problem in problems:
    tag = os.path.basename(problem.rstrip("/"))
    for method in methods:
        best, evals, walls, start = [], [], [], None
        for seed in seeds:
            try:
                s = json.load(open(os.path.join(out, f"{tag}-{method}-{seed}", "summary.json")))
            except (OSError, ValueError):
                best.append(None)
                continue
            start = s.get("baseline_objective", start)
            best.append(s["best_objective"] if s.get("best_feasible") else None)
            evals.append(s["evaluations"])
            walls.append(s["wall_time"])
        ok = [b for b in best if b is not None]
        cell = " / ".join("–" if b is None else f"{b:g}" for b in best)
        med = f"{statistics.median(ok):g}" if len(ok) == len(best) and ok else "–"
        wall = statistics.median(walls) if walls else float("nan")
        rate = statistics.median(e / w for e, w in zip(evals, walls) if w > 0) if walls else float("nan")
        print(f"| {tag} | {method} | {start if start is not None else '–'} | {cell} | {med} | "
              f"{statistics.median(evals) if evals else '–'} | {wall:.1f} | {rate:.0f} |")
PY
