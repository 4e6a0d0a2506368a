#!/usr/bin/env bash
# MPI runs of petune tune and pareto (docs/cluster.md) against threaded ones:
#   matches   mpirun -n 3 tune and pareto on the paper example equal the
#             threaded runs byte for byte (best.json, history.csv without its
#             wall_time column; front.csv, hypervolume.csv), pareto's
#             asynchronous mode (evaluation "steady-state": points streamed
#             to whichever rank is free) equals its threaded run, and a tune run
#             stopped by its budget and continued with --resume under MPI
#             equals an uninterrupted one;
#   faults    a worker killed (SIGKILL) mid-run: the job ends, the journal
#             survives and a threaded --resume ends where an uninterrupted
#             run does; SIGTERM to rank 0: every rank ends, the outputs are
#             written (exit 1, "continue with --resume") and --resume under
#             MPI completes the same run; a worker stopped (SIGSTOP) is
#             taken as hung after 2 x evaluation_time_limit + 5 s: rank 0
#             writes the outputs, names the rank, the job ends, --resume
#             completes;
#   lost      a worker killed (SIGKILL) during the paper example's sbplx run
#             (issue 31, item 21: rank 0 blocked for ever sending it work and
#             was killed without outputs): rank 0 names the lost rank, writes
#             the outputs of what was journalled and ends the job at once;
#             --resume under MPI and then without it completes the same run.
# Usage: mpi_runs.sh PETUNE MPIEXEC SOURCE_DIR WORK_DIR matches|faults|lost
set -euo pipefail
PETUNE=$1 MPIEXEC=$2 SRC=$3 WORK=$4 CASE=$5
# CI runs as root (Open MPI refuses root without these); --oversubscribe:
# 3 ranks on a 2-core machine.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
# Shared memory and loopback only: no network interfaces to probe.
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
PROBLEM=$SRC/examples/paper/problem.json
rm -rf "$WORK/$CASE" && mkdir -p "$WORK/$CASE" && cd "$WORK/$CASE"
mpi() { timeout -k 5 120 "$MPIEXEC" --oversubscribe -n 3 "$PETUNE" "$@"; }
fail() { echo "FAIL: $*" >&2; exit 1; }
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
# A tune run of random search: batches, so the hand-out is exercised.
cat > random.json <<'JSON'
{"parameters": [
   {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
   {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log", "per_follower": true},
   {"name": "T_fraction", "lower": 0.2, "upper": 0.95}],
 "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]},
 "method": {"name": "random"}, "budget": 24, "seed": 5}
JSON
TUNE=(tune "$PROBLEM" --spec random.json)
PARETO=(pareto "$PROBLEM" --spec "$SRC/examples/paper/pareto.json" --budget 48 --seed 2)

rank_pid() {  # the pid of MPI rank $1 of the run writing to --out $2 (no procps needed)
  local d
  for d in /proc/[0-9]*; do
    grep -qzx -- "$2" "$d/cmdline" 2>/dev/null || continue
    if grep -qzx "OMPI_COMM_WORLD_RANK=$1" "$d/environ" 2>/dev/null; then
      echo "${d#/proc/}"; return
    fi
  done
}

case $CASE in
matches)
  "$PETUNE" "${TUNE[@]}" --out tune_threads --threads 2 >/dev/null
  mpi "${TUNE[@]}" --out tune_mpi >/dev/null 2>mpi.err || { cat mpi.err; fail "mpirun tune"; }
  grep -q "MPI: 3 ranks (2 evaluating), 24 evaluations" mpi.err || { cat mpi.err; fail "no MPI summary"; }
  same_tune tune_threads tune_mpi
  # sbplx (one evaluation per batch) with the paper's own spec.
  "$PETUNE" tune "$PROBLEM" --spec "$SRC/examples/paper/tune.json" --budget 12 \
    --out sbplx_threads --threads 1 >/dev/null
  mpi tune "$PROBLEM" --spec "$SRC/examples/paper/tune.json" --budget 12 --out sbplx_mpi >/dev/null 2>&1 ||
    fail "mpirun tune sbplx"
  same_tune sbplx_threads sbplx_mpi
  "$PETUNE" "${PARETO[@]}" --out pareto_threads --threads 2 >/dev/null
  mpi "${PARETO[@]}" --out pareto_mpi >/dev/null 2>&1 || fail "mpirun pareto"
  same_pareto pareto_threads pareto_mpi
  sed 's/"algorithm": "nsga2",/"algorithm": "nsga2", "evaluation": "steady-state", "lag": 12,/' \
    "$SRC/examples/paper/pareto.json" > steady.json
  grep -q steady-state steady.json || fail "steady.json"
  STEADY=(pareto "$PROBLEM" --spec steady.json --budget 160 --seed 3)
  "$PETUNE" "${STEADY[@]}" --out steady_threads --threads 2 >/dev/null
  mpi "${STEADY[@]}" --out steady_mpi >/dev/null 2>&1 || fail "mpirun pareto steady-state"
  same_pareto steady_threads steady_mpi
  # Stopped by its budget, continued under MPI: the uninterrupted run.
  mpi "${TUNE[@]}" --budget 10 --out tune_resumed >/dev/null 2>&1 || fail "mpirun tune --budget 10"
  mpi "${TUNE[@]}" --resume --out tune_resumed >/dev/null 2>&1 || fail "mpirun tune --resume"
  same_tune tune_threads tune_resumed
  ;;
faults)
  # 9 simulations an evaluation and a budget of 2000 (half a minute): a run
  # is always stopped in the middle, however fast the machine. The resumed
  # runs and the uninterrupted one stop at 80 (--budget: the journal's
  # identity leaves the budget out), about 1.5 s on 2 cores.
  sed 's/"budget": 24/"budget": 2000, "scenarios": {"count": 8}/' random.json > long.json
  LONG=(tune "$PROBLEM" --spec long.json)
  "$PETUNE" "${LONG[@]}" --budget 80 --out uninterrupted --threads 2 >/dev/null 2>&1
  start_mpi() {  # OUT: the run in the background (pid $MPIRUN) once its journal has rows
    timeout -k 5 120 "$MPIEXEC" --oversubscribe -n 3 "$PETUNE" "${LONG[@]}" \
      --out "$1" >"$1.out" 2>"$1.err" &
    MPIRUN=$!
    for _ in $(seq 200); do [ -s "$1/run.sqlite" ] && break; sleep 0.05; done
    sleep 0.5
    for _ in $(seq 100); do
      [ -n "$(rank_pid 1 "$1")" ] && [ -n "$(rank_pid 0 "$1")" ] && return
      sleep 0.05
    done
    fail "no mpirun ranks for $1"
  }
  # 1. A worker killed: the job ends, bounded; --resume without MPI completes.
  start_mpi killed
  kill -KILL "$(rank_pid 1 killed)"
  set +e; wait "$MPIRUN"; status=$?; set -e
  [ "$status" -ne 0 ] || fail "a killed worker went unnoticed"
  [ "$status" -ne 124 ] || fail "mpirun hung after a worker died"
  "$PETUNE" "${LONG[@]}" --budget 80 --resume --out killed --threads 2 >/dev/null 2>&1 ||
    fail "resume after a killed worker"
  same_tune uninterrupted killed
  # 2. SIGTERM to rank 0: outputs written, every rank ends, resume completes.
  start_mpi terminated
  kill -TERM "$(rank_pid 0 terminated)"
  set +e; wait "$MPIRUN"; status=$?; set -e
  [ "$status" -eq 1 ] || { cat terminated.err; fail "SIGTERM on rank 0: exit $status, not 1"; }
  grep -q "continue with --resume" terminated.err || { cat terminated.err; fail "no resume hint"; }
  [ -s terminated/best.json ] && [ -s terminated/history.csv ] || fail "no outputs after SIGTERM"
  mpi "${LONG[@]}" --budget 80 --resume --out terminated >/dev/null 2>&1 ||
    fail "resume after SIGTERM"
  same_tune uninterrupted terminated
  # 3. A worker stopped (SIGSTOP, as a hung one): with evaluation_time_limit
  # 1 s, rank 0 gives up on it after 2 x 1 + 5 s, writes the outputs, says
  # which rank, and the job ends; --resume completes the same run.
  sed 's/"seed": 5}/"seed": 5, "evaluation_time_limit": 1}/' long.json > hung.json
  LONG=(tune "$PROBLEM" --spec hung.json)
  start_mpi hung
  kill -STOP "$(rank_pid 2 hung)"
  set +e; wait "$MPIRUN"; status=$?; set -e
  [ "$status" -ne 0 ] || fail "a hung worker went unnoticed"
  [ "$status" -ne 124 ] || { cat hung.err; fail "mpirun hung with a stopped worker"; }
  grep -q "MPI rank 2 has not answered an evaluation for 7 s" hung.err || { cat hung.err; fail "no hung-worker message"; }
  grep -q "continue with --resume" hung.err || { cat hung.err; fail "no resume hint"; }
  [ -s hung/best.json ] && [ -s hung/history.csv ] || fail "no outputs after a hung worker"
  mpi "${LONG[@]}" --budget 80 --resume --out hung >/dev/null 2>&1 || fail "resume after a hung worker"
  same_tune uninterrupted hung
  ;;
lost)
  # The issue's command: sbplx hands every evaluation to rank 1 (the first
  # idle worker), about 250 a second; a budget of 3000 is never reached.
  SBPLX=(tune "$PROBLEM" --spec "$SRC/examples/paper/tune.json")
  timeout -k 5 120 "$MPIEXEC" --oversubscribe -n 3 "$PETUNE" "${SBPLX[@]}" --budget 3000 \
    --out lost >lost.out 2>lost.err &
  MPIRUN=$!
  for _ in $(seq 200); do [ -s lost/run.sqlite ] && break; sleep 0.05; done
  sleep 1
  for _ in $(seq 100); do [ -n "$(rank_pid 1 lost)" ] && break; sleep 0.05; done
  [ -n "$(rank_pid 1 lost)" ] || fail "no MPI rank 1 for lost"
  kill -KILL "$(rank_pid 1 lost)"
  start=$(date +%s)
  set +e; wait "$MPIRUN"; status=$?; set -e
  # Open MPI ends the job and exits with the killed rank's status (137): the
  # first rank to fail decides, whatever rank 0 returns (docs/cluster.md).
  [ "$status" -ne 0 ] || { cat lost.err; fail "a killed worker went unnoticed"; }
  [ "$status" -ne 124 ] || { cat lost.err; fail "mpirun hung after a worker died"; }
  [ $(($(date +%s) - start)) -le 10 ] || { cat lost.err; fail "the job took more than 10 s to end"; }
  grep -q "petune: MPI rank 1 (pid [0-9]*) has ended during the run (killed or crashed); the run stops" \
    lost.err || { cat lost.err; fail "no message naming the lost rank"; }
  n=$(sed -n 's/^petune: interrupted after \([0-9]*\) evaluations; continue with --resume$/\1/p' lost.err)
  [ -n "$n" ] || { cat lost.err; fail "no resume hint"; }
  for f in best.json history.csv summary.json report.md; do
    [ -s "lost/$f" ] || { cat lost.err; fail "no lost/$f after a lost worker"; }
  done
  # The outputs are those of what was journalled: n evaluations.
  grep -q "^  \"evaluations\": $n,\$" lost/summary.json || fail "summary.json does not say $n evaluations"
  [ "$(($(wc -l <lost/history.csv) - 1))" -eq "$n" ] || fail "history.csv does not hold $n evaluations"
  [ "$(grep -c '"status": "stopped"' lost/summary.json)" -eq 1 ] || fail "summary.json status is not stopped"
  # --resume under MPI, then without it: the uninterrupted run of n + 40.
  mpi "${SBPLX[@]}" --budget $((n + 20)) --resume --out lost >/dev/null 2>resume.err ||
    { cat resume.err; fail "mpirun --resume after a lost worker"; }
  grep -q "^  \"evaluations\": $((n + 20)),\$" lost/summary.json || fail "the MPI resume did not continue"
  "$PETUNE" "${SBPLX[@]}" --budget $((n + 40)) --resume --out lost --threads 2 >/dev/null 2>&1 ||
    fail "threaded --resume after a lost worker"
  # The uninterrupted run of the same plan (a run's stages and AUGLAG's local
  # budget are planned for the budget it started with, 3000): run whole,
  # then read back to n + 40 by a resume with that budget.
  "$PETUNE" "${SBPLX[@]}" --budget 3000 --out uninterrupted --threads 2 >/dev/null 2>&1 ||
    fail "threaded run of 3000"
  "$PETUNE" "${SBPLX[@]}" --budget $((n + 40)) --resume --out uninterrupted --threads 2 \
    >/dev/null 2>&1 || fail "threaded --resume --budget $((n + 40))"
  same_tune uninterrupted lost
  ;;
*) fail "unknown case $CASE" ;;
esac
echo "ok: $CASE"
