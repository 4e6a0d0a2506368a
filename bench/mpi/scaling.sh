#!/usr/bin/env bash
# docs/cluster.md's scaling table: evaluations per second of `mpirun -n K
# petune tune` for K = 1..4 on this machine, on the paper example and on the
# 256-follower tree of bench/large (`petune generate tree -N 256 --seed 3`),
# both with random search (batches of 32 evaluations: the hand-out's case).
# K = 1 is the threaded path with --threads 1 (one process, no workers); with
# K >= 2, K - 1 ranks evaluate and rank 0 hands out. Prints one line per run:
# wall time, evaluations per second (whole run and inside batches) and rank
# 0's MPI line (bytes and seconds per evaluation).
#
#   bash bench/mpi/scaling.sh        # OUT=runs/mpi PAPER_BUDGET=320 LARGE_BUDGET=32 RANKS="1 2 3 4"
#
# Needs build/cli/petune built with PETUNE_WITH_MPI (scripts/build.sh) and
# python3. As root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-runs/mpi}
PAPER_BUDGET=${PAPER_BUDGET:-320}
LARGE_BUDGET=${LARGE_BUDGET:-32}
RANKS=${RANKS:-1 2 3 4}
PETUNE=$PWD/build/cli/petune
rm -rf "$OUT"
mkdir -p "$OUT"
"$PETUNE" generate tree -N 256 --seed 3 -o "$OUT/tree256.json" >/dev/null
# The specs with random search (batches) instead of their method.
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
for name, src in [("paper", "examples/paper/tune.json"), ("large", "bench/large/tune.json")]:
    spec = json.load(open(src))
    spec["method"] = {"name": "random"}
    json.dump(spec, open(f"{out}/{name}.json", "w"), indent=1)
PY
run() {  # NAME PROBLEM BUDGET K
  local name=$1 problem=$2 budget=$3 k=$4 start end
  local dir="$OUT/$name-$k"
  start=$(date +%s.%N)
  if [ "$k" = 1 ]; then
    "$PETUNE" tune "$problem" --spec "$OUT/$name.json" --budget "$budget" --out "$dir" \
      --threads 1 >"$dir.log" 2>&1 || true
  else
    mpirun --oversubscribe -n "$k" "$PETUNE" tune "$problem" --spec "$OUT/$name.json" \
      --budget "$budget" --out "$dir" >"$dir.log" 2>&1 || true
  fi
  end=$(date +%s.%N)
  python3 -c 'import sys; w = float(sys.argv[3]) - float(sys.argv[2]); print(f"{sys.argv[1]} K={sys.argv[4]}: {w:.2f} s wall, {int(sys.argv[5]) / w:.1f} eval/s")' \
    "$name" "$start" "$end" "$k" "$budget"
  grep "MPI:" "$dir.log" || true
  cmp -s "$OUT/$name-1/best.json" "$dir/best.json" || echo "  best.json differs from K=1"
}
for k in $RANKS; do run paper examples/paper/problem.json "$PAPER_BUDGET" "$k"; done
for k in $RANKS; do run large "$OUT/tree256.json" "$LARGE_BUDGET" "$k"; done
