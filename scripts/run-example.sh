#!/usr/bin/env bash
# The main job on the bundled example (the paper's): build petune, check the
# design against the theory, simulate and plot it, tune it for fewer
# messages at no slower convergence, and simulate the tuned design.
# Results in ${OUT:-runs/paper}/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
PETUNE=build/cli/petune
OUT=${OUT:-runs/paper}
EXAMPLE=examples/paper/problem.json
mkdir -p "$OUT"
"$PETUNE" check "$EXAMPLE"
echo
"$PETUNE" simulate "$EXAMPLE" --out "$OUT/simulate"
"$PETUNE" plot "$OUT/simulate"
echo
"$PETUNE" tune "$EXAMPLE" --spec examples/paper/tune.json --out "$OUT/tune"
echo
"$PETUNE" simulate "$OUT/tune/best.json" --out "$OUT/tune/simulate"
"$PETUNE" plot "$OUT/tune/simulate"
echo
# The main job: the Pareto front of messages against convergence time, its
# figures, and the knee design exported and simulated.
"$PETUNE" pareto "$EXAMPLE" --spec examples/paper/pareto.json --out "$OUT/pareto"
"$PETUNE" plot "$OUT/pareto"
"$PETUNE" export "$OUT/pareto" --pick knee -o "$OUT/pareto/knee.json"
"$PETUNE" export "$OUT/pareto" --pick knee --format c-header -o "$OUT/pareto/knee.h"
"$PETUNE" simulate "$OUT/pareto/knee.json" --out "$OUT/pareto/knee"
"$PETUNE" plot "$OUT/pareto/knee"
