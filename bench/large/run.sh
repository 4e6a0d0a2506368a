#!/usr/bin/env bash
# Tuning on a large network end to end (docs/large-networks.md): a 256-follower
# random tree (`petune generate tree -N 256 --seed 3`), a `petune tune` and a
# `petune pareto` run with the shared (tied) parameter spaces of
# bench/large/tune.json and pareto.json, each journalled; then the pareto run
# again, stopped by SIGTERM after STOP_AFTER seconds and resumed, which must
# end with the same front as the uninterrupted run. Prints one line per run
# with its wall time.
#
#   bash bench/large/run.sh            # OUT=runs/large THREADS=2 STOP_AFTER=60
#
# Needs build/cli/petune (scripts/build.sh) and python3.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-runs/large}
THREADS=${THREADS:-2}
STOP_AFTER=${STOP_AFTER:-60}
PETUNE=build/cli/petune
rm -rf "$OUT"
mkdir -p "$OUT"
"$PETUNE" generate tree -N 256 --seed 3 -o "$OUT/problem.json"

timed() {  # NAME COMMAND...: runs it, prints NAME and the wall time
  local name=$1 start end
  shift
  start=$(date +%s.%N)
  "$@" > "$OUT/$name.log" 2>&1
  end=$(date +%s.%N)
  python3 -c 'import sys; print(f"{sys.argv[1]}: {float(sys.argv[3]) - float(sys.argv[2]):.1f} s wall")' \
    "$name" "$start" "$end"
}

timed check "$PETUNE" check "$OUT/problem.json"
timed tune "$PETUNE" tune "$OUT/problem.json" --spec bench/large/tune.json --out "$OUT/tune" \
  --threads "$THREADS"
timed pareto "$PETUNE" pareto "$OUT/problem.json" --spec bench/large/pareto.json \
  --out "$OUT/pareto" --threads "$THREADS"
tail -n 2 "$OUT/tune.log" | head -n 1
grep -m 1 -i "front" "$OUT/pareto.log" || true

# Interrupted and resumed: the same front as the uninterrupted run. SIGTERM
# (petune stops on it as on Ctrl-C; a script's background job ignores SIGINT).
"$PETUNE" pareto "$OUT/problem.json" --spec bench/large/pareto.json --out "$OUT/resumed" \
  --threads "$THREADS" > "$OUT/interrupted.log" 2>&1 &
pid=$!
sleep "$STOP_AFTER"
kill -TERM "$pid" 2> /dev/null || true
wait "$pid" || true
done_before=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["evaluations"])' \
  "$OUT/resumed/front.json")
echo "interrupted after $STOP_AFTER s: $done_before evaluations journalled"
timed resume "$PETUNE" pareto "$OUT/problem.json" --spec bench/large/pareto.json \
  --out "$OUT/resumed" --threads "$THREADS" --resume
for f in front.csv hypervolume.csv; do
  cmp "$OUT/pareto/$f" "$OUT/resumed/$f"
done
echo "resumed run = uninterrupted run (front.csv and hypervolume.csv identical)"
