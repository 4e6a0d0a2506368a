#!/usr/bin/env bash
# The peer of the search benchmark (docs/search-benchmark.md, "The peer:
# Optuna"): Optuna's NSGA-II or TPE through petune's Python module
# (bench/search/peer_optuna.py), over seeds x peers x problems, then one
# table with petune's runs of bench/search/run.sh side by side
# (bench/search/peer_table.py: the ratio petune / peer of the median
# hypervolume).
#
#   bash bench/search/peer.sh [SEEDS] [PEERS] [PROBLEMS]
#   e.g. bash bench/search/peer.sh "1 2 3" "nsga2-per-follower nsga2-shared" paper
#
# A peer is SAMPLER-SPACE[-noscope]: SAMPLER nsga2 or tpe, SPACE per-follower
# (the spec's parameters as they are) or shared (one variable per
# per-follower parameter, petune's tied space); -noscope: the reference
# point only measures (by default designs outside it are infeasible, as
# petune's scope).
#
# Budget: the spec's (pareto.json "budget"), or BUDGET=N for every peer;
# TPE_BUDGET=N (default 1000) caps TPE, whose cost per trial grows with the
# trials. Equal wall time: WALL=SECONDS, or WALL=petune for the wall time of
# petune's run of the same problem and seed ($OUT/<problem>-petune-<seed>/
# front.json, from bench/search/run.sh with the same OUT); the peer then
# stops starting trials when the time is up (the budget, if given, still
# caps it) and its rows are named <peer>@wall.
# POP=N: NSGA-II population (50); JOBS=N: Optuna threads (1: deterministic).
# Needs petune's Python module (PYTHONPATH, default build/python) and
# Optuna (Debian: python3-optuna). Results in ${OUT:-runs/search-bench}/.
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${1:-"1 2 3"}
PEERS=${2:-"nsga2-per-follower nsga2-shared"}
PROBLEMS=${3:-"paper heterogeneous"}
OUT=${OUT:-runs/search-bench}
PYTHON=${PYTHON:-/usr/bin/python3}
export PYTHONPATH=${PYTHONPATH:-build/python}
# Optuna from Debian's archive when it is missing (as root; a Debian package,
# like every dependency).
if ! "$PYTHON" -c 'import optuna' 2>/dev/null; then
  apt-get install -y python3-optuna >/dev/null || { apt-get update >/dev/null && apt-get install -y python3-optuna >/dev/null; }
fi
mkdir -p "$OUT"
problem_dir() { if [ -d "$1" ]; then echo "$1"; else echo "examples/$1"; fi; }
labels=""
for problem in $PROBLEMS; do
  pdir=$(problem_dir "$problem")
  tag=$(basename "$pdir")
  for peer in $PEERS; do
    sampler=${peer%%-*}
    rest=${peer#*-}
    scope=spec
    if [ "${rest%-noscope}" != "$rest" ]; then scope=off; rest=${rest%-noscope}; fi
    space=$rest
    label="optuna-$peer"
    [ -n "${WALL:-}" ] && label="$label@wall"
    case " $labels " in *" $label "*) ;; *) labels="$labels $label" ;; esac
    for seed in $SEEDS; do
      args=(--sampler "$sampler" --space "$space" --scope "$scope" --seed "$seed"
            --population "${POP:-50}" --jobs "${JOBS:-1}")
      budget=${BUDGET:-}
      if [ "$sampler" = tpe ]; then
        cap=${TPE_BUDGET:-1000}
        spec_budget=$("$PYTHON" -c 'import json,sys; print(json.load(open(sys.argv[1])).get("budget", 1000))' "$pdir/pareto.json")
        budget=${budget:-$spec_budget}
        [ "$budget" -gt "$cap" ] && budget=$cap
      fi
      if [ -n "${WALL:-}" ]; then
        wall=$WALL
        if [ "$WALL" = petune ]; then
          wall=$("$PYTHON" -c 'import json,sys
try: print(json.load(open(sys.argv[1]))["wall_time"])
except Exception: print("")' "$OUT/$tag-petune-$seed/front.json")
          if [ -z "$wall" ]; then
            echo "peer.sh: no $OUT/$tag-petune-$seed/front.json: skipping $tag $peer seed $seed" >&2
            continue
          fi
        fi
        args+=(--wall-time "$wall")
      fi
      [ -n "$budget" ] && args+=(--budget "$budget")
      dir="$OUT/$tag-$label-$seed"
      echo "peer.sh: $tag $label seed $seed: ${args[*]}" >&2
      "$PYTHON" bench/search/peer_optuna.py "$pdir" "${args[@]}" --out "$dir" > "$dir.log" 2>&1 ||
        echo "peer.sh: $dir failed (see $dir.log)" >&2
    done
  done
done
"$PYTHON" bench/search/peer_table.py "$OUT" "$SEEDS" "petune$labels" "$PROBLEMS"
