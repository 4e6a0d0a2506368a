#!/usr/bin/env bash
# The main job on the bundled example (the paper's): build petune, check the
# design against the theory, simulate and plot it, tune it for fewer
# messages at no slower convergence, then the Pareto front of messages
# against convergence time with its figures and the exported knee design.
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
# Progress figure, and the tuned design simulated and drawn (figures/best/).
"$PETUNE" plot "$OUT/tune"
echo
# The main job: the Pareto front of messages against convergence time; its
# figures with the knee design simulated and drawn (figures/knee/); the knee
# exported as a problem file and a C header, and the exported file simulated
# (the same numbers as the front's knee).
"$PETUNE" pareto "$EXAMPLE" --spec examples/paper/pareto.json --out "$OUT/pareto"
"$PETUNE" plot "$OUT/pareto"
"$PETUNE" export "$OUT/pareto" --pick knee -o "$OUT/pareto/knee.json"
"$PETUNE" export "$OUT/pareto" --pick knee --format c-header -o "$OUT/pareto/knee.h"
echo
"$PETUNE" simulate "$OUT/pareto/knee.json"
