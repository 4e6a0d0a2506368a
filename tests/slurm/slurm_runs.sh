#!/usr/bin/env bash
# docs/cluster.md's Slurm scripts, run as written on a single-node cluster
# (scripts/slurm-local.sh starts it, as root, and stops it), against
# threaded runs. The scripts are taken from docs/cluster.md (the fenced
# block after each "tests/slurm/slurm_runs.sh runs this block as NAME"
# comment); only their paths and sizes are set, through the environment
# they read and sbatch's command line (--ntasks, --array: the node has the
# machine's cores, so 3 tasks need --overcommit):
#   tune     tune.sbatch with 3 tasks under srun --mpi=pmix: the paper's own
#            spec (sbplx, budget 12) and random search (batches, budget 24)
#            equal the threaded runs byte for byte (best.json, history.csv
#            without its wall_time column), rank 0 says 3 ranks, 2 evaluating;
#            srun --mpi=none: every task refuses (3 copies of the run), and
#            --mpi=pmi2 fails in Open MPI's MPI_Init: pmix is the plugin;
#   seeds    seeds.sbatch as an array --array=1-3 (pareto, budget 48): one
#            journal per seed, each equal to the threaded run's with that
#            seed (every evaluation but its wall_time), as are front.csv and
#            hypervolume.csv, and the seeds' journals differ;
#   resume   the chain (tune.sbatch and three jobs depending on it,
#            afterany): the first job is stopped mid-run by `scancel
#            --signal=TERM` (what a time limit sends), writes its outputs and
#            fails; the next one resumes its journal and the chain ends equal
#            to an uninterrupted threaded run.
# Usage: slurm_runs.sh PETUNE SOURCE_DIR WORK_DIR tune|seeds|resume
# Exit 77 (skipped) where Slurm or munge is missing or not root.
set -euo pipefail
PETUNE=$1 SRC=$2 WORK=$3 CASE=$4
if [ -z "${PETUNE_SLURM_DIR:-}" ]; then
  exec bash "$SRC/scripts/slurm-local.sh" bash "$0" "$@"
fi
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v sqlite3 >/dev/null || fail "no sqlite3 shell (scripts/install-deps.sh installs it)"
rm -rf "${WORK:?}/$CASE" && mkdir -p "$WORK/$CASE" && cd "$WORK/$CASE"
# The jobs find petune on PATH (sbatch hands the environment on).
PATH=$(dirname "$PETUNE"):$PATH
export PATH
[ "$(command -v petune)" = "$PETUNE" ] || fail "petune on PATH is $(command -v petune), not $PETUNE"
# Open MPI inside the jobs: shared memory and loopback only, as tests/mpi.
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
PROBLEM=$SRC/examples/paper/problem.json

doc_block() {  # NAME: the fenced block docs/cluster.md marks as NAME, to ./NAME
  awk -v name="$1" '
    $0 ~ "^<!-- tests/slurm/slurm_runs.sh runs this block as " name " -->$" { found = 1; next }
    found == 1 && /^```/ { found = 2; next }
    found == 2 && /^```/ { exit }
    found == 2 { print }' "$SRC/docs/cluster.md" >"$1"
  [ -s "$1" ] || fail "docs/cluster.md has no block marked $1"
}
# history.csv without wall_time (the one column measured, not computed).
strip_time() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time") c = i }
           { out = ""; for (i = 1; i <= NF; i++) if (i != c) out = out (out == "" && i == 1 ? "" : ",") $i; print out }' "$1"
}
same_tune() {  # DIR_A DIR_B
  cmp "$1/best.json" "$2/best.json" || fail "best.json differs: $1 $2"
  cmp <(strip_time "$1/history.csv") <(strip_time "$2/history.csv") ||
    fail "history.csv differs: $1 $2"
}
same_pareto() {
  for f in front.csv hypervolume.csv; do cmp "$1/$f" "$2/$f" || fail "$f differs: $1 $2"; done
}
job_field() {  # JOBID FIELD: e.g. JobState, ExitCode (one job, not an array)
  timeout 10 scontrol show job -o "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1
}
wait_jobs() {  # SECONDS JOBID...: until none is pending or running
  local deadline=$((SECONDS + $1)) ids
  shift
  ids=$(IFS=,; echo "$*")
  while [ -n "$(timeout 10 squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      timeout 10 squeue -j "$ids" >&2 || true
      fail "jobs $ids not done within $1 s"
    fi
    sleep 0.2
  done
}
job_log() {  # FILE: print it (on a failure)
  echo "---- $1" >&2
  cat "$1" >&2 || true
}
journal_rows() {  # DIR: evaluations journalled so far (0 before the journal exists)
  local n=""
  [ -e "$1/run.sqlite" ] &&
    n=$(timeout 10 sqlite3 -readonly "$1/run.sqlite" "SELECT count(*) FROM evaluations" 2>/dev/null)
  echo "${n:-0}"
}
journal_dump() {  # DIR: every journalled evaluation but its wall_time, in order
  timeout 10 sqlite3 -readonly -quote "$1/run.sqlite" \
    "SELECT id, x, parameters, metrics, fitness, residuals, status, reason, seed
     FROM evaluations ORDER BY id"
}

# Random search, as tests/mpi: batches, so the hand-out is exercised.
cat > random.json <<'JSON'
{"parameters": [
   {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
   {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log", "per_follower": true},
   {"name": "T_fraction", "lower": 0.2, "upper": 0.95}],
 "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]},
 "method": {"name": "random"}, "budget": 24, "seed": 5}
JSON

case $CASE in
tune)
  doc_block tune.sbatch
  # The paper's spec as the script has it (sbplx) and random search.
  j1=$(PROBLEM=$PROBLEM SPEC=$SRC/examples/paper/tune.json OUT=$PWD/sbplx_slurm BUDGET=12 \
    timeout 30 sbatch --parsable --ntasks=3 --overcommit tune.sbatch)
  j2=$(PROBLEM=$PROBLEM SPEC=$PWD/random.json OUT=$PWD/random_slurm \
    timeout 30 sbatch --parsable --ntasks=3 --overcommit tune.sbatch)
  timeout -k 5 300 "$PETUNE" tune "$PROBLEM" --spec "$SRC/examples/paper/tune.json" --budget 12 \
    --out sbplx_threads --threads 1 >/dev/null 2>&1
  timeout -k 5 300 "$PETUNE" tune "$PROBLEM" --spec random.json --out random_threads --threads 2 >/dev/null 2>&1
  wait_jobs 90 "$j1" "$j2"
  for j in "$j1" "$j2"; do
    [ "$(job_field "$j" JobState)" = COMPLETED ] ||
      { job_log "petune-tune-$j.log"; fail "job $j: $(job_field "$j" JobState), not COMPLETED"; }
    [ "$(job_field "$j" NumTasks)" = 3 ] || fail "job $j had $(job_field "$j" NumTasks) tasks, not 3"
  done
  grep -q "MPI: 3 ranks (2 evaluating), 12 evaluations" "petune-tune-$j1.log" ||
    { job_log "petune-tune-$j1.log"; fail "job $j1 did not run 3 MPI ranks"; }
  grep -q "MPI: 3 ranks (2 evaluating), 24 evaluations" "petune-tune-$j2.log" ||
    { job_log "petune-tune-$j2.log"; fail "job $j2 did not run 3 MPI ranks"; }
  same_tune sbplx_threads sbplx_slurm
  same_tune random_threads random_slurm
  # srun without PMIx: --mpi=none (many clusters' MpiDefault) starts 3
  # copies of the whole run, which every task refuses before reading
  # anything; --mpi=pmi2 fails in Open MPI's MPI_Init (Debian's has no PMI-2).
  for m in none pmi2; do
    set +e
    timeout -k 5 60 srun --mpi=$m --overcommit -n 3 petune tune "$PROBLEM" --spec random.json \
      --out "mpi_$m" >"mpi_$m.out" 2>"mpi_$m.err"
    status=$?
    set -e
    [ "$status" -ne 0 ] && [ "$status" -ne 124 ] ||
      { cat "mpi_$m.err" >&2; fail "srun --mpi=$m: exit $status"; }
    [ ! -e "mpi_$m" ] || fail "srun --mpi=$m wrote mpi_$m"
  done
  [ "$(grep -c "^petune: srun: task [0-2] of 3 of a Slurm step, but not started through MPI" mpi_none.err)" = 3 ] ||
    { cat mpi_none.err >&2; fail "srun --mpi=none: not every task refused"; }
  grep -q "OMPI was not built with SLURM's PMI support" mpi_pmi2.err ||
    { cat mpi_pmi2.err >&2; fail "srun --mpi=pmi2 did not fail in Open MPI's MPI_Init"; }
  ;;
seeds)
  doc_block seeds.sbatch
  a=$(PROBLEM=$PROBLEM SPEC=$SRC/examples/paper/pareto.json RUNS=$PWD/runs BUDGET=48 \
    timeout 30 sbatch --parsable --array=1-3 --ntasks=3 --overcommit seeds.sbatch)
  for s in 1 2 3; do
    timeout -k 5 300 "$PETUNE" pareto "$PROBLEM" --spec "$SRC/examples/paper/pareto.json" --budget 48 --seed "$s" \
      --out "threads-seed-$s" --threads 2 >/dev/null 2>&1
  done
  wait_jobs 120 "$a"
  for s in 1 2 3; do
    log=petune-seeds-${a}_$s.log
    [ "$(job_field "${a}_$s" JobState)" = COMPLETED ] ||
      { job_log "$log"; fail "array task ${a}_$s: $(job_field "${a}_$s" JobState), not COMPLETED"; }
    grep -q "MPI: 3 ranks (2 evaluating), 48 evaluations" "$log" ||
      { job_log "$log"; fail "array task ${a}_$s did not run 3 MPI ranks"; }
    d=runs/paper-pareto-seed-$s
    [ "$(journal_rows "$d")" = 48 ] || fail "$d/run.sqlite does not hold 48 evaluations"
    journal_dump "$d" >"slurm-seed-$s.journal"
    journal_dump "threads-seed-$s" >"threads-seed-$s.journal"
    cmp "threads-seed-$s.journal" "slurm-seed-$s.journal" ||
      fail "seed $s: the array task's journal differs from the threaded run's"
    same_pareto "threads-seed-$s" "$d"
  done
  # One journal per seed, and three searches: the seeds differ.
  [ "$(find runs -name run.sqlite | wc -l)" = 3 ] || fail "not one journal per seed: $(find runs -name run.sqlite)"
  ! cmp -s slurm-seed-1.journal slurm-seed-2.journal || fail "seeds 1 and 2 journalled the same evaluations"
  ! cmp -s slurm-seed-2.journal slurm-seed-3.journal || fail "seeds 2 and 3 journalled the same evaluations"
  ;;
resume)
  doc_block tune.sbatch
  doc_block chain.sh
  # 9 simulations an evaluation: about 10 s for the 400 on 2 cores, so the
  # first job is stopped in the middle (after its first batch).
  sed 's/"budget": 24/"budget": 400, "scenarios": {"count": 8}/' random.json > long.json
  export PROBLEM SPEC=$PWD/long.json OUT=$PWD/chain BUDGET=400
  # The chain as written; it gives sbatch no options, so the sizes are the
  # script's --ntasks line (3: this node's 2 cores) and SBATCH_OVERCOMMIT
  # (sbatch's --overcommit from the environment).
  export SBATCH_OVERCOMMIT=1
  sed -i 's/^#SBATCH --ntasks=32 /#SBATCH --ntasks=3  /' tune.sbatch
  grep -q '^#SBATCH --ntasks=3 ' tune.sbatch || fail "tune.sbatch has no --ntasks line"
  timeout 60 bash chain.sh
  unset SBATCH_OVERCOMMIT
  mapfile -t jobs < <(timeout 10 squeue -h -o %i --sort=i)
  [ ${#jobs[@]} = 4 ] || fail "the chain is not 4 jobs: ${jobs[*]}"
  first=${jobs[0]}
  # Stop the first job once it has journalled its first batch.
  deadline=$((SECONDS + 60))
  while [ "$(journal_rows chain)" -lt 24 ]; do
    case $(job_field "$first" JobState) in
      PENDING | CONFIGURING | RUNNING) ;;
      *) job_log "petune-tune-$first.log"; fail "job $first ended before it was stopped" ;;
    esac
    [ "$SECONDS" -lt "$deadline" ] || fail "job $first journalled nothing within 60 s"
    sleep 0.1
  done
  timeout 10 scancel --signal=TERM "$first"
  timeout -k 5 300 "$PETUNE" tune "$PROBLEM" --spec long.json --out uninterrupted --threads 2 >/dev/null 2>&1
  wait_jobs 120 "${jobs[@]}"
  log=petune-tune-$first.log
  [ "$(job_field "$first" JobState)" = FAILED ] ||
    { job_log "$log"; fail "job $first: $(job_field "$first" JobState), not FAILED after SIGTERM"; }
  n=$(sed -n 's/^petune: interrupted after \([0-9]*\) evaluations; continue with --resume$/\1/p' "$log")
  [ -n "$n" ] || { job_log "$log"; fail "job $first did not stop with the resume hint"; }
  [ "$n" -lt 400 ] || fail "job $first was not stopped in the middle ($n evaluations)"
  for j in "${jobs[@]:1}"; do
    [ "$(job_field "$j" JobState)" = COMPLETED ] ||
      { job_log "petune-tune-$j.log"; fail "job $j: $(job_field "$j" JobState), not COMPLETED"; }
  done
  # The second job resumed the first one's journal (not a new run) and ran 3 ranks.
  grep -q "MPI: 3 ranks (2 evaluating), $((400 - n)) evaluations" "petune-tune-${jobs[1]}.log" ||
    { job_log "petune-tune-${jobs[1]}.log"; fail "job ${jobs[1]} did not run the $((400 - n)) evaluations left"; }
  [ "$(journal_rows chain)" = 400 ] || fail "the journal does not hold 400 evaluations"
  same_tune uninterrupted chain
  ;;
*) fail "unknown case $CASE" ;;
esac
echo "ok: $CASE"
