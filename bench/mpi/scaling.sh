#!/usr/bin/env bash
# docs/cluster.md's measured scaling: evaluations per second of `petune tune`
# with K = 1..4 threads (--threads K, one process), K MPI ranks under mpirun
# (`mpirun -n K`: rank 0 hands out, K - 1 ranks evaluate) and, inside a
# Slurm cluster, K tasks under `srun --mpi=pmix`, on the paper example and
# on the 256-follower tree of bench/large (`petune generate tree -N 256
# --seed 3`), both with random search (batches of 32 evaluations: the
# hand-out's case). MPI and srun with K = 1 are one rank: the threaded path
# with --threads 1. Each run is repeated REPEAT times in turn (K = 1..4, then
# again) and the table gives the median and the range of eval/s (budget /
# wall time of the whole command, petune's start and the starting design's
# evaluation included), and for MPI the median of rank 0's "eval/s in
# batches", and the CPU time per evaluation of all the run's processes
# (threads and mpirun: a measure of overhead that other load on the cores
# changes much less than the rates). Every best.json and history.csv (but wall_time) must equal the
# first run's (threads, K = 1): a line says so otherwise.
#
#   bash bench/mpi/scaling.sh
#   bash scripts/slurm-local.sh env MODES="threads mpi srun" bash bench/mpi/scaling.sh
#
# Settings (environment): OUT=runs/mpi PAPER_BUDGET=320 LARGE_BUDGET=32
# RANKS="1 2 3 4" MODES="threads mpi" (srun: needs SLURM_CONF, e.g. under
# scripts/slurm-local.sh) REPEAT=3 LARGE_REPEAT=1 NETWORKS="paper large"
# PETUNE=build/cli/petune. Needs petune built with PETUNE_WITH_MPI
# (scripts/build.sh) and python3. As root it sets OMPI_ALLOW_RUN_AS_ROOT.
# The machine's load is printed before and after: other work on the cores
# lowers every rate.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-runs/mpi}
PAPER_BUDGET=${PAPER_BUDGET:-320}
LARGE_BUDGET=${LARGE_BUDGET:-32}
RANKS=${RANKS:-1 2 3 4}
MODES=${MODES:-threads mpi}
REPEAT=${REPEAT:-3}
LARGE_REPEAT=${LARGE_REPEAT:-1}
NETWORKS=${NETWORKS:-paper large}
PETUNE=$(realpath "${PETUNE:-build/cli/petune}")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One node: shared memory and loopback (as tests/mpi and tests/slurm).
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
case " $MODES " in
  *" srun "*) [ -n "${SLURM_CONF:-}" ] || { echo "MODES has srun: run under scripts/slurm-local.sh" >&2; exit 2; } ;;
esac
rm -rf "$OUT"
mkdir -p "$OUT"
"$PETUNE" generate tree -N 256 --seed 3 -o "$OUT/tree256.json" >/dev/null 2>&1
# The specs with random search (batches) instead of their method.
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
for name, src in [("paper", "examples/paper/tune.json"), ("large", "bench/large/tune.json")]:
    spec = json.load(open(src))
    spec["method"] = {"name": "random"}
    json.dump(spec, open(f"{out}/{name}.json", "w"), indent=1)
PY
strip_time() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time") c = i }
           { out = ""; for (i = 1; i <= NF; i++) if (i != c) out = out (out == "" && i == 1 ? "" : ",") $i; print out }' "$1"
}
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores; $(mpirun --version | head -n 1)"
RESULTS=$OUT/results.tsv
: >"$RESULTS"
launch() {  # MODE K ARGS...: the run, its output in $LOG
  local mode=$1 k=$2
  shift 2
  case $mode-$k in
    threads-*) "$PETUNE" "$@" --threads "$k" >"$LOG" 2>&1 || true ;;
    mpi-1) "$PETUNE" "$@" --threads 1 >"$LOG" 2>&1 || true ;;
    mpi-*) timeout 900 mpirun --oversubscribe -n "$k" "$PETUNE" "$@" >"$LOG" 2>&1 || true ;;
    srun-*) timeout 900 srun --mpi=pmix --overcommit -n "$k" "$PETUNE" "$@" --threads 1 \
              >"$LOG" 2>&1 || true ;;
  esac
}
run() {  # NAME PROBLEM BUDGET MODE K REP
  local name=$1 problem=$2 budget=$3 mode=$4 k=$5 rep=$6 batches load cpu
  local dir="$OUT/$name-$mode-$k-$rep"
  local args=(tune "$problem" --spec "$OUT/$name.json" --budget "$budget" --out "$dir")
  LOG=$dir.log
  load=$(cut -d' ' -f1 /proc/loadavg)
  # Wall time and the CPU time of every process the run waited for (threads;
  # mpirun's ranks are its children; srun's tasks are slurmstepd's, not
  # counted: "-").
  cpu=$( { TIMEFORMAT='%R %U %S'; time launch "$mode" "$k" "${args[@]}"; } 2>&1 )
  batches=$(sed -n 's/.*, \([0-9.]*\) eval\/s in batches.*/\1/p' "$LOG")
  read -r wall user sys <<<"$cpu"
  [ "$mode" != srun ] || { user=-; sys=-; }
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$mode" "$k" "$rep" "$wall" "$user" "$sys" \
    "${batches:--}" "$load" >>"$RESULTS"
  # The network's first run is the reference (threads, K = 1 by default).
  local ref_var=REF_$name
  [ -n "${!ref_var:-}" ] || printf -v "$ref_var" '%s' "$dir"
  local ref=${!ref_var}
  if [ "$dir" != "$ref" ]; then
    if ! cmp -s "$ref/best.json" "$dir/best.json" ||
       ! cmp -s <(strip_time "$ref/history.csv") <(strip_time "$dir/history.csv"); then
      echo "  $name $mode K=$k run $rep: best.json or history.csv differs from $ref ($dir.log)"
    fi
  fi
}
for name in $NETWORKS; do
  if [ "$name" = paper ]; then problem=examples/paper/problem.json budget=$PAPER_BUDGET reps=$REPEAT
  else problem=$OUT/tree256.json budget=$LARGE_BUDGET reps=$LARGE_REPEAT; fi
  for rep in $(seq "$reps"); do
    for mode in $MODES; do
      for k in $RANKS; do
        run "$name" "$problem" "$budget" "$mode" "$k" "$rep"
      done
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$RESULTS" "$PAPER_BUDGET" "$LARGE_BUDGET" <<'PY'
import collections, statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
budget = {"paper": int(sys.argv[2]), "large": int(sys.argv[3])}
runs = collections.defaultdict(list)
for name, mode, k, rep, wall, user, sys_, batches, load in rows:
    cpu = None if user == "-" else (float(user) + float(sys_)) / budget[name]
    runs[(name, mode, int(k))].append((budget[name] / float(wall), cpu,
                                       None if batches == "-" else float(batches), float(load)))
label = {"threads": "threads (--threads K)", "mpi": "mpirun -n K", "srun": "srun --mpi=pmix -n K"}
med = statistics.median
for name in dict.fromkeys(r[0] for r in rows):
    modes = list(dict.fromkeys(r[1] for r in rows if r[0] == name))
    ks = sorted({int(r[2]) for r in rows if r[0] == name})
    n = len(runs[(name, modes[0], ks[0])])
    loads = [x[3] for key, r in runs.items() if key[0] == name for x in r]
    print(f"\n{name} (budget {budget[name]}, median of {n} run{'s' if n > 1 else ''}; load "
          f"{min(loads):.1f}-{max(loads):.1f}, median {med(loads):.1f}): eval/s [min-max]; "
          "CPU ms per evaluation (all processes); MPI: eval/s in batches")
    print("| K | " + " | ".join(label[m] for m in modes) + " |")
    print("|---|" + "---|" * len(modes))
    for k in ks:
        cells = []
        for m in modes:
            r = runs.get((name, m, k), [])
            if not r:
                cells.append("-"); continue
            rate = [x[0] for x in r]
            cell = f"{med(rate):.1f}"
            if len(rate) > 1: cell += f" [{min(rate):.1f}-{max(rate):.1f}]"
            cpu = [x[1] for x in r if x[1] is not None]
            if cpu: cell += f"; {1000 * med(cpu):.0f} ms CPU"
            inb = [x[2] for x in r if x[2] is not None]
            if inb: cell += f"; {med(inb):.1f} in batches"
            cells.append(cell)
        print(f"| {k} | " + " | ".join(cells) + " |")
PY
