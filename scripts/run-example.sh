#!/usr/bin/env bash
# The main job on the bundled example (the paper's): build petune, check the
# design against the theory, simulate and plot it, tune it for fewer
# messages at no slower convergence, then the Pareto front of messages
# against convergence time with its figures and the exported knee design.
# Results in ${OUT:-runs/paper}/; each run directory has its interactive
# report.html (docs/report.md), the Pareto front's printed last.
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
# The knee as a deployable C controller (docs/deploy.md), built and run on its
# C model of the plants and the network: the trigger counts of the simulation.
"$PETUNE" export "$OUT/pareto" --pick knee --format c -o "$OUT/pareto/knee_c"
cc -std=c99 -O2 "$OUT/pareto/knee_c/petune_controller.c" "$OUT/pareto/knee_c/petune_example.c" \
   -lm -o "$OUT/pareto/knee_c/loop"
"$OUT/pareto/knee_c/loop" | awk '$1 ~ /^[ABC]$/ { n[$1]++ }
  END { printf "C controller (knee_c/loop): PETM-A %d, PETM-B %d, PETM-C %d triggers\n", n["A"], n["B"], n["C"] }'
echo
"$PETUNE" simulate "$OUT/pareto/knee.json"
echo
echo "interactive report of the Pareto front (open it in a browser): $OUT/pareto/report.html"
echo "  and of the other runs: $OUT/tune/report.html, $OUT/simulate/report.html"
