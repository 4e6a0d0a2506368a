#!/usr/bin/env bash
# The main job on the bundled example: build petune, check the paper's design
# against the theory, simulate it and write the results to runs/paper/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
PETUNE=build/cli/petune
OUT=${OUT:-runs/paper}
"$PETUNE" check examples/paper/problem.json
echo
"$PETUNE" simulate examples/paper/problem.json --out "$OUT/simulate"
