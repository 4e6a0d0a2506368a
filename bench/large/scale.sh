#!/usr/bin/env bash
# `petune check` and `petune simulate` end to end on generated trees of
# N = 64, 1024, 4096, 10 000 and 100 000 followers (docs/large-networks.md,
# issue 32): wall time and peak RSS by /usr/bin/time, the median of REPEAT
# runs (one at 100 000), as a Markdown table on stdout. The trees are
# `petune generate tree -N N --T 0.002` (seed 1, N/16 cross edges, T = 𝒯^i =
# 0.002 s, 15 s): simulate's 7500 instants, as BM_SimulateNetwork.
#
#   bash bench/large/scale.sh              # SIZES="64 1024 4096 10000 100000" REPEAT=3
#
# Needs build/cli/petune (scripts/build.sh), GNU time (/usr/bin/time) and python3.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-runs/scale}
SIZES=${SIZES:-64 1024 4096 10000 100000}
REPEAT=${REPEAT:-3}
PETUNE=${PETUNE:-build/cli/petune}
mkdir -p "$OUT"

measure() {  # N COMMAND: median wall (s), that run's CPU time (user + sys) and peak RSS (MB)
  local n=$1 command=$2 runs=$REPEAT
  [ "$n" -ge 100000 ] && runs=1
  : > "$OUT/$command-$n.times"
  for _ in $(seq "$runs"); do
    # check exits 1 when not certified (T = 0.002 s is above T_max from N ≈ 256 on).
    /usr/bin/time -f "%e %M %U %S" -a -o "$OUT/$command-$n.times" \
      "$PETUNE" "$command" "$OUT/tree$n.json" > "$OUT/$command-$n.log" 2>&1 || true
  done
  python3 - "$OUT/$command-$n.times" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1]) if line.strip() and line[0].isdigit()]
rows.sort(key=lambda r: float(r[0]))
wall, rss, user, system = rows[len(rows) // 2]
print(f"{float(wall):.2f} s ({float(user) + float(system):.2f} s CPU), {int(rss) / 1024:.0f} MB", end="")
PY
}

echo "| N | \`check\`: wall (CPU), peak RSS | T_max | \`simulate\`: wall (CPU), peak RSS |"
echo "|---|---|---|---|"
for n in $SIZES; do
  [ -f "$OUT/tree$n.json" ] || "$PETUNE" generate tree -N "$n" --T 0.002 -o "$OUT/tree$n.json" > /dev/null
  check=$(measure "$n" check)
  t_max=$(sed -n 's/.*T_max = \([0-9.e+-]*\) s$/\1/p' "$OUT/check-$n.log" | head -1)
  simulate=$(measure "$n" simulate)
  echo "| $n | $check | ${t_max:-none} s | $simulate |"
done
