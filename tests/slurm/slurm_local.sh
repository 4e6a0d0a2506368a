#!/usr/bin/env bash
# scripts/slurm-local.sh's own promises, each on a cluster of its own:
#   1. a process a job leaves behind (setsid: out of its slurmstepd's
#      tracking) is found, named and killed, and the run fails;
#   2. a daemon that does not come up (a slurmd that exits at once without
#      starting) fails the run within the bounded wait (PETUNE_SLURM_WAIT=3),
#      with the reason and the logs, and munged and slurmctld, already
#      started, are stopped;
#   3. a slurm-local.sh killed with SIGKILL (its trap cannot run) leaves its
#      daemons; the next slurm-local.sh stops them (and names the cluster),
#      runs its own command (a job step, then exit 3) and exits with its
#      status;
#   4. SIGTERM to slurm-local.sh during its command: the command is ended
#      at once (its sleep 600 does not run out), the cluster stopped, exit 1;
#   5. without the packages (a PATH without them) it skips: exit 77, a
#      "SKIP:" line.
# "Gone" is checked here, independently of slurm-local.sh's own check: no
# process on this host carries the cluster's directory in its environment.
# Usage: slurm_local.sh SOURCE_DIR WORK_DIR
set -euo pipefail
SRC=$1 WORK=$2
LOCAL=$SRC/scripts/slurm-local.sh
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "${WORK:?}/local" && mkdir -p "$WORK/local" && cd "$WORK/local"
for tool in slurmctld slurmd munged sbatch; do
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: no $tool (scripts/install-deps.sh)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: not root"; exit 77; }

cluster_dir() {  # LOG: the directory slurm-local.sh started its cluster in
  sed -n 's/^slurm-local: \[[0-9]* s\] starting a single-node cluster in \(.*\)$/\1/p' "$1"
}
procs_of() {  # DIR: the processes with DIR in their environment (grep fails on some /proc files)
  grep -lz -- "$1" /proc/[0-9]*/environ 2>/dev/null || true
}
none_left() {  # LOG: no process of that cluster is running
  local dir
  dir=$(cluster_dir "$1")
  [ -n "$dir" ] || { cat "$1" >&2; fail "$1 does not name the cluster's directory"; }
  if [ -n "$(procs_of "$dir")" ]; then
    procs_of "$dir" >&2
    fail "processes of the cluster in $dir are still running"
  fi
  [ ! -e "$dir" ] || fail "$dir was not removed"
}

# 1. A process left behind by a job: named, killed, the run fails.
set +e
timeout -k 5 120 bash "$LOCAL" bash -c '
  sbatch -o /dev/null --wrap "setsid sleep 600 </dev/null >/dev/null 2>&1 & sleep 1" >/dev/null &&
  for _ in $(seq 100); do [ -z "$(squeue -h -o %i)" ] && exit 0; sleep 0.2; done; exit 5' 2>left.log
status=$?
set -e
[ "$status" -eq 1 ] || { cat left.log >&2; fail "exit $status with a process left behind, not 1"; }
grep -q "FAIL: processes of this cluster were left behind" left.log || { cat left.log >&2; fail "no left-behind message"; }
grep -q "^[0-9]* sleep 600" left.log || { cat left.log >&2; fail "the left-behind process is not named"; }
none_left left.log

# 2. slurmd that does not come up: a bounded failure, the other daemons stopped.
mkdir -p stub
cat > stub/slurmd <<EOF
#!/bin/sh
# slurmd -C (the node's description) from the real one; otherwise start nothing.
[ "\$1" = -C ] && exec $(command -v slurmd) -C
exit 0
EOF
chmod +x stub/slurmd
set +e
PETUNE_SLURM_WAIT=3 PATH=$PWD/stub:$PATH timeout -k 5 120 bash "$LOCAL" true 2>nodaemon.log
status=$?
set -e
# 124: still waiting when timeout ended it (a hang).
[ "$status" -eq 1 ] || { cat nodaemon.log >&2; fail "exit $status without slurmd, not 1"; }
grep -q "FAIL: node $(hostname -s) is not idle within 3 s of starting slurmd" nodaemon.log ||
  { cat nodaemon.log >&2; fail "no message for the slurmd that did not come up"; }
grep -q -- "---- .*slurmctld.log (last 20 lines)" nodaemon.log || { cat nodaemon.log >&2; fail "no logs shown"; }
none_left nodaemon.log

# 3. slurm-local.sh killed (SIGKILL: no trap runs): the next one stops the
# orphaned cluster's daemons, and only those.
bash "$LOCAL" bash -c 'echo $$ >command.pid; exec sleep 100' 2>orphan.log &  # no timeout: $! is slurm-local.sh
owner=$!
for _ in $(seq 300); do [ -s command.pid ] && break; sleep 0.2; done
[ -s command.pid ] || { kill -KILL "$owner"; cat orphan.log >&2; fail "no cluster for the orphan case"; }
dir=$(cluster_dir orphan.log)
kill -KILL "$owner"
wait "$owner" 2>/dev/null || true
# Its command (not a process of the cluster) ends here.
kill -KILL "$(cat command.pid)" 2>/dev/null || true
[ -n "$(procs_of "$dir")" ] || fail "the killed cluster's daemons are already gone"
# This one's command ends with a job step and exit 3: its status is passed on.
set +e
timeout -k 5 120 bash "$LOCAL" bash -c 'srun -n 1 true && exit 3' 2>reap.log
status=$?
set -e
[ "$status" -eq 3 ] || { cat reap.log >&2; fail "exit $status, not the command's 3"; }
grep -q "stopping the processes of an orphaned cluster ($dir, its slurm-local.sh is gone)" reap.log ||
  { cat reap.log >&2; fail "the orphaned cluster was not reported"; }
none_left orphan.log
none_left reap.log

# 4. SIGTERM to slurm-local.sh while its command runs: handled at once (not
# after the command), the command ended, the cluster stopped, exit 1.
rm -f command.pid
bash "$LOCAL" bash -c 'echo $$ >command.pid; exec sleep 600' 2>term.log &
owner=$!
for _ in $(seq 300); do [ -s command.pid ] && break; sleep 0.2; done
[ -s command.pid ] || { kill -KILL "$owner"; cat term.log >&2; fail "no cluster for the SIGTERM case"; }
kill -TERM "$owner"
# Bounded: a SIGTERM handled only after the command would wait 600 s.
for _ in $(seq 300); do kill -0 "$owner" 2>/dev/null || break; sleep 0.2; done
if kill -0 "$owner" 2>/dev/null; then
  kill -KILL "$owner" "$(cat command.pid)" 2>/dev/null || true
  cat term.log >&2
  fail "slurm-local.sh still running 60 s after SIGTERM (waiting for its command?)"
fi
set +e
wait "$owner"
status=$?
set -e
[ "$status" -eq 1 ] || { cat term.log >&2; fail "exit $status after SIGTERM, not 1"; }
grep -q "SIGTERM: stopping the command and the cluster" term.log || { cat term.log >&2; fail "no SIGTERM message"; }
! kill -0 "$(cat command.pid)" 2>/dev/null || fail "the command outlived slurm-local.sh"
none_left term.log

# 5. No packages: skipped, said so.
mkdir -p bare
for t in bash env python3 mktemp id dirname; do ln -sf "$(command -v "$t")" "bare/$t"; done
set +e
PATH=$PWD/bare "$(command -v bash)" "$LOCAL" true >skip.out 2>&1
status=$?
set -e
[ "$status" -eq 77 ] || { cat skip.out >&2; fail "exit $status without the packages, not 77"; }
grep -q "^SKIP: no munged: the slurm tests need Debian's slurm-wlm and munge" skip.out ||
  { cat skip.out >&2; fail "no SKIP line"; }
echo "ok: slurm-local"
