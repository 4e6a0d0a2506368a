#!/usr/bin/env bash
# A single-node Slurm cluster for one command (the slurm tests, docs/cluster.md):
#
#   bash scripts/slurm-local.sh COMMAND [ARGS...]
#
# As root, from Debian's slurm-wlm and munge (scripts/install-deps.sh): makes
# a temporary directory (under $TMPDIR or /tmp) with a new munge key and a
# slurm.conf for this host (its CPU count, sockets, cores and memory as
# `slurmd -C` reports them; no cgroups: proctrack/linuxproc, task/none; no
# accounting), state and spool in that directory and free ports on 127.0.0.1;
# starts munged, slurmctld and slurmd; waits until the node is idle; runs
# COMMAND with SLURM_CONF set (sbatch, srun, squeue, scontrol, scancel then
# talk to this cluster only; PETUNE_SLURM_DIR names the directory); then
# cancels what is left of its jobs, stops the daemons it started and checks
# that no process of this cluster (daemon, slurmstepd or job) is left behind.
#
# Exit status: COMMAND's; 77 (skipped, with a "SKIP:" line) where the
# packages are missing or not run as root; 1 when a daemon does not come up
# (within PETUNE_SLURM_WAIT seconds each, 30 by default: its log is
# printed), when a process was left behind (it is killed) or on SIGINT,
# SIGTERM or SIGHUP (the command gets SIGTERM, then the cluster is stopped).
# Every wait of its own is bounded (the command's time is the command's).
# PETUNE_SLURM_KEEP=1 keeps the directory (logs, slurm.conf) for a look. A
# cluster whose slurm-local.sh was killed (no trap: SIGKILL) is stopped by
# the next slurm-local.sh.
set -euo pipefail

if [ $# -eq 0 ]; then
  echo "usage: slurm-local.sh COMMAND [ARGS...]" >&2
  exit 2
fi
for tool in munged mungekey munge unmunge slurmctld slurmd sbatch srun squeue sinfo scontrol scancel; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: no $tool: the slurm tests need Debian's slurm-wlm and munge (scripts/install-deps.sh)"
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: the single-node Slurm cluster is started as root (slurmd runs jobs as their user); not root here"
  exit 77
fi

say() { echo "slurm-local: [$SECONDS s] $*" >&2; }
# A cluster whose slurm-local.sh was killed (SIGKILL: no trap ran, as when a
# test's timeout kills it) has daemons and jobs without an owner: they are
# stopped here, before a new cluster starts. A cluster is owned by the
# slurm-local.sh whose pid its directory's owner.pid holds (written before
# any of its daemons starts), so another one running beside this one is left
# alone.
reap_orphans() {
  local f dir owner pids
  for f in $(grep -lz '^PETUNE_SLURM_CLUSTER=' /proc/[0-9]*/environ 2>/dev/null); do
    dir=$( { tr '\0' '\n' <"$f"; } 2>/dev/null | sed -n 's/^PETUNE_SLURM_CLUSTER=//p' | head -n 1 || true)
    [ -n "$dir" ] || continue
    owner=$(cat "$dir/owner.pid" 2>/dev/null || true)
    [ -n "$owner" ] && kill -0 "$owner" 2>/dev/null && continue
    pids=$( { grep -lzx -- "PETUNE_SLURM_CLUSTER=$dir" /proc/[0-9]*/environ || true
              grep -lzx -- "SLURM_CONF=$dir/slurm.conf" /proc/[0-9]*/environ || true; } 2>/dev/null |
            sed 's|^/proc/\([0-9]*\)/environ$|\1|' | sort -u | tr '\n' ' ')
    [ -n "$pids" ] || continue
    say "stopping the processes of an orphaned cluster ($dir, its slurm-local.sh is gone): $pids"
    # shellcheck disable=SC2086
    kill -KILL $pids 2>/dev/null || true
    case $dir in */petune-slurm.*) rm -rf "$dir" ;; esac
  done
}
reap_orphans

DIR=$(mktemp -d "${TMPDIR:-/tmp}/petune-slurm.XXXXXX")
echo $$ >"$DIR/owner.pid"
# munged refuses a socket in a directory not searchable by all.
chmod 755 "$DIR"
mkdir -m 700 "$DIR/munge"
mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log" "$DIR/tmp"
# Every daemon of this cluster carries this variable in its environment
# (slurmstepd inherits it from slurmd), every job SLURM_CONF: how the
# processes this cluster left behind are found (/proc, no procps needed).
MARK="PETUNE_SLURM_CLUSTER=$DIR"
NODE=$(hostname -s)
# How long each daemon may take to come up (seconds).
WAIT=${PETUNE_SLURM_WAIT:-30}
export SLURM_CONF=$DIR/slurm.conf PETUNE_SLURM_DIR=$DIR

cluster_pids() {  # the processes of this cluster, one "pid command" a line
  local f pid
  { grep -lzx -- "$MARK" /proc/[0-9]*/environ 2>/dev/null || true
    grep -lzx -- "SLURM_CONF=$SLURM_CONF" /proc/[0-9]*/environ 2>/dev/null |
      xargs -r grep -lz '^SLURM_JOB_ID=' 2>/dev/null || true
  } | sort -u | while read -r f; do
    pid=${f#/proc/}; pid=${pid%/environ}
    [ "$pid" != $$ ] || continue
    echo "$pid $(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | cut -c1-100)"
  done
}
show_logs() {
  local f
  for f in "$DIR"/munge/munged.log "$DIR"/log/*.log; do
    [ -s "$f" ] || continue
    echo "---- $f (last 20 lines)" >&2
    tail -n 20 "$f" >&2
  done
}
stop_pid() {  # PID NAME: SIGTERM, up to 10 s, then SIGKILL
  local pid=$1 name=$2
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  wait_until 10 gone "$pid" && return 0
  say "$name (pid $pid) did not stop within 10 s of SIGTERM: SIGKILL"
  kill -KILL "$pid" 2>/dev/null || true
}
wait_until() {  # SECONDS COMMAND...: true once COMMAND succeeds, false after SECONDS
  local deadline=$((SECONDS + $1))
  shift
  while :; do
    "$@" && return 0
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}
gone() { ! kill -0 "$1" 2>/dev/null; }
no_jobs() { [ -z "$(timeout -k 2 5 squeue -h -o %i 2>/dev/null)" ]; }
no_cluster_pids() { [ -z "$(cluster_pids)" ]; }
pid_of() { [ -s "$1" ] && cat "$1" || true; }
STATUS=""
cleanup() {
  local rc=$? left ids
  trap - EXIT INT TERM HUP
  STATUS=${STATUS:-$rc}
  if [ -s "$DIR/slurmctld.pid" ]; then
    # The jobs first (their slurmstepd ends them; KillWait is 5 s), bounded.
    ids=$(timeout -k 2 5 squeue -h -o %i 2>/dev/null || true)
    if [ -n "$ids" ]; then
      # shellcheck disable=SC2086
      timeout -k 2 10 scancel $ids 2>/dev/null || true
      wait_until 15 no_jobs || say "jobs still listed 15 s after scancel"
    fi
  fi
  stop_pid "$(pid_of "$DIR/slurmd.pid")" slurmd
  stop_pid "$(pid_of "$DIR/slurmctld.pid")" slurmctld
  stop_pid "$(pid_of "$DIR/munge/munged.pid")" munged
  # slurmstepd ends its job's processes and itself; give it a moment.
  wait_until 3 no_cluster_pids || true
  left=$(cluster_pids)
  if [ -n "$left" ]; then
    say "FAIL: processes of this cluster were left behind (killed now):"
    echo "$left" >&2
    echo "$left" | while read -r pid _; do kill -KILL "$pid" 2>/dev/null || true; done
    [ "$STATUS" -ne 0 ] || STATUS=1
  fi
  if [ "${PETUNE_SLURM_KEEP:-0}" = 1 ]; then
    say "kept $DIR"
  else
    rm -rf "$DIR"
  fi
  exit "$STATUS"
}
trap cleanup EXIT
COMMAND_PID=""
on_signal() {  # SIGNAL
  say "$1: stopping the command and the cluster"
  if [ -n "$COMMAND_PID" ]; then
    kill -TERM "$COMMAND_PID" 2>/dev/null || true
    wait_until 10 gone "$COMMAND_PID" || kill -KILL "$COMMAND_PID" 2>/dev/null || true
  fi
  STATUS=1
  exit 1
}
trap 'on_signal SIGINT' INT
trap 'on_signal SIGTERM' TERM
trap 'on_signal SIGHUP' HUP

fail_start() {  # WHAT: a daemon that did not come up
  say "FAIL: $1"
  show_logs
  STATUS=1
  exit 1
}

# Two free ports on 127.0.0.1 (slurmctld, slurmd): a second cluster on this
# host (another worktree's tests) does not collide.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
NODE_LINE=$(timeout 20 slurmd -C | head -n 1)
case $NODE_LINE in
  NodeName=*" CPUs="*" RealMemory="*) ;;
  *) fail_start "slurmd -C did not describe this node: $NODE_LINE" ;;
esac
NODE_LINE="NodeName=$NODE ${NODE_LINE#* }"

cat >"$SLURM_CONF" <<EOF
# petune: scripts/slurm-local.sh, a single-node cluster for one command.
ClusterName=petune-local
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/%n
TmpFS=$DIR/tmp
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
# No cgroups (a container, no systemd): processes tracked through /proc.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
# Finished jobs stay visible to scontrol show job for 5 min (no accounting).
MinJobAge=300
# SIGKILL 5 s after the SIGTERM of a time limit or scancel (Slurm's default: 30 s).
KillWait=5
# This host, as slurmd -C reports it.
$NODE_LINE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

say "starting a single-node cluster in $DIR"
# munged: a new key; up when a credential round-trips through its socket.
timeout 20 mungekey --create --keyfile="$DIR/munge/munge.key" ||
  fail_start "mungekey could not create a key"
timeout 20 env "$MARK" munged --key-file="$DIR/munge/munge.key" --socket="$DIR/munge.socket" \
  --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/munge/munged.log" \
  --seed-file="$DIR/munge/munged.seed" || fail_start "munged did not start"
munge_up() {
  timeout 5 munge -n -S "$DIR/munge.socket" 2>/dev/null |
    timeout 5 unmunge -S "$DIR/munge.socket" >/dev/null 2>&1
}
wait_until "$WAIT" munge_up ||
  fail_start "munged did not answer on $DIR/munge.socket within $WAIT s"

# slurmctld: up when scontrol ping says so.
timeout 20 env "$MARK" slurmctld || fail_start "slurmctld did not start"
ctld_up() { timeout 5 scontrol ping 2>/dev/null | grep "is UP" >/dev/null; }
wait_until "$WAIT" ctld_up || fail_start "slurmctld did not answer scontrol ping within $WAIT s"

# slurmd: up when the node is idle.
timeout 20 env "$MARK" slurmd -N "$NODE" || fail_start "slurmd did not start"
STATE=""
node_idle() {
  STATE=$(timeout 5 sinfo -h -n "$NODE" -o %t 2>/dev/null || true)
  [ "$STATE" = idle ]
}
wait_until "$WAIT" node_idle ||
  fail_start "node $NODE is not idle within $WAIT s of starting slurmd (state: ${STATE:-none})"
say "cluster up in $DIR: node $NODE idle (${NODE_LINE#* }), slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT"

# In the background, so that a SIGTERM or SIGINT to this script is handled
# at once (bash runs traps only between commands): the command is ended,
# then the cluster stopped.
set +e
"$@" <&0 &
COMMAND_PID=$!
wait "$COMMAND_PID"
STATUS=$?
COMMAND_PID=""
set -e
exit "$STATUS"
