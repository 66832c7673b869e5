#!/usr/bin/env bash
# A private single-node Slurm in one directory, for tests and for trying the batch script without a
# cluster: its own munged (own key and socket), slurmctld and slurmd, on free loopback ports, with no
# systemd, cgroups or accounting database. Needs root and the Debian packages slurm-wlm and munge.
#
#   deploy/slurm/private-slurm.sh start DIR   # DIR is created; prints the line to use it:
#                                             #   export SLURM_CONF=DIR/slurm.conf
#   deploy/slurm/private-slurm.sh stop DIR    # stops the daemons that start left in DIR, nothing else
#
# Environment: PRIVATE_SLURM_CPUS (default: nproc) CPUs the node offers; KillWait (seconds between
# SIGTERM and SIGKILL when a job is killed) is PRIVATE_SLURM_KILL_WAIT (default 30). A requeued job waits
# cred_expire before it may start again (Slurm's default 120 s); here it is 10 s.
#
# The node is named after this host (`hostname -s`, which slurmctld must match) and every address is
# 127.0.0.1. Completed jobs are listed by `sacct -c` from DIR/log/jobcomp.txt (sacct itself needs
# slurmdbd). Logs: DIR/log/{munged,slurmctld,slurmd}.log.
set -euo pipefail

usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "private-slurm.sh: $*" >&2; exit 1; }

case "${1:-}" in -h|--help) usage; exit 0 ;; esac
[ $# -eq 2 ] || { usage >&2; exit 2; }
action="$1"
dir="$2"

# The daemons, in the order they start.
daemons=(munged slurmctld slurmd)

pid_file() { echo "$dir/run/$1.pid"; }

# Whether the process in the daemon's pid file is that daemon of this directory (its command line names
# DIR): a stale pid file or a reused pid is never killed.
daemon_pid() {
  local name="$1" file pid
  file="$(pid_file "$name")"
  [ -s "$file" ] || return 1
  pid="$(tr -dc 0-9 <"$file")"
  [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
  local cmdline
  cmdline="$(tr '\0' ' ' <"/proc/$pid/cmdline")"
  case "$cmdline" in
    *"$name"*"$dir/"*) echo "$pid" ;;
    *) return 1 ;;
  esac
}

# The state letter of a process (R, S, Z for a zombie nobody reaped, ...); builtins only, no forks.
process_state() {
  local stat
  read -r stat 2>/dev/null <"/proc/$1/stat" || return 0
  stat="${stat##*) }"  # after the command name, which may hold spaces
  echo "${stat%% *}"
}

# Whether process PID works in DIR or holds a file of it open (one find, not a readlink per file).
in_dir() {
  [ -n "$(find "/proc/$1/cwd" "/proc/$1/fd" -maxdepth 1 -lname "$dir/*" -print -quit 2>/dev/null)" ]
}

# The job steps of this cluster: slurmstepd processes whose working directory or open files lie in DIR,
# and every process below them. Reads /proc with builtins (a fork per process would take seconds).
leftover_steps() {
  local proc pid comm stat parent all=() parents=()
  declare -A parent_of=()
  for proc in /proc/[0-9]*; do
    pid="${proc#/proc/}"
    read -r stat 2>/dev/null <"$proc/stat" || continue
    stat="${stat##*) }"  # state, parent, ...
    [ "${stat%% *}" != Z ] || continue
    parent="${stat#* }"
    parent_of[$pid]="${parent%% *}"
    read -r comm 2>/dev/null <"$proc/comm" || continue
    if [ "$comm" = slurmstepd ] && in_dir "$pid"; then all+=("$pid"); fi
  done
  [ ${#all[@]} -gt 0 ] || return 0
  # Descendants, breadth first.
  parents=("${all[@]}")
  while [ ${#parents[@]} -gt 0 ]; do
    local children=()
    for pid in "${!parent_of[@]}"; do
      case " ${parents[*]} " in *" ${parent_of[$pid]} "*) children+=("$pid") ;; esac
    done
    all+=("${children[@]}")
    parents=("${children[@]}")
  done
  echo "${all[@]}"
}

stop() {
  local jobs
  # Jobs first, killed outright, so that no task outlives the node: scancel's SIGKILL for running jobs,
  # and for those already being cancelled (they wait out KillWait) SIGKILL to their steps directly.
  if daemon_pid slurmctld >/dev/null; then
    export SLURM_CONF="$dir/slurm.conf"
    jobs="$(squeue -h -o %A 2>/dev/null | tr '\n' ' ')"
    if [ -n "${jobs// /}" ]; then
      # shellcheck disable=SC2086 # one word per job
      scancel --full --signal=KILL $jobs 2>/dev/null || true
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      kill_leftover_steps
      # Until slurmd has told slurmctld that the jobs are done (else slurmd waits for it on the way out).
      for _ in $(seq 25); do [ -z "$(squeue -h -t R,CG,S -o %A 2>/dev/null)" ] && break; sleep 0.2; done
    fi
  fi
  # slurmd first, while slurmctld can still answer it; then slurmctld and munged together. Each takes
  # about a second after SIGTERM.
  stop_daemons slurmd
  stop_daemons slurmctld munged
  kill_leftover_steps
}

# Sends SIGTERM to the named daemons of DIR and waits for them, up to 10 s; SIGKILL to what is left.
stop_daemons() {
  local name pid i pids=() names=() running
  for name in "$@"; do
    pid="$(daemon_pid "$name")" || continue
    kill -TERM "$pid" 2>/dev/null && pids+=("$pid") && names+=("$name")
  done
  for _ in $(seq 100); do
    running=0
    for pid in "${pids[@]}"; do [ -d "/proc/$pid" ] && [ "$(process_state "$pid")" != Z ] && running=1; done
    [ "$running" -eq 0 ] && break
    sleep 0.1
  done
  for i in "${!pids[@]}"; do
    if [ -d "/proc/${pids[i]}" ] && [ "$(process_state "${pids[i]}")" != Z ]; then
      echo "private-slurm.sh: ${names[i]} (${pids[i]}) still running 10 s after SIGTERM; killing it" >&2
      kill -KILL "${pids[i]}" 2>/dev/null || true
    fi
    rm -f "$(pid_file "${names[i]}")"
  done
}

# SIGKILL to the job steps of DIR still there and everything below them.
kill_leftover_steps() {
  local left
  left="$(leftover_steps)"
  [ -n "$left" ] || return 0
  # shellcheck disable=SC2086 # one word per process
  kill -KILL $left 2>/dev/null || true
  for _ in $(seq 50); do [ -z "$(leftover_steps)" ] && return 0; sleep 0.1; done
  echo "private-slurm.sh: job steps still running after SIGKILL: $(leftover_steps)" >&2
}

# A TCP port on 127.0.0.1 that nothing listens on, away from the ones handed out for outgoing connections.
free_port() {
  local port
  for _ in $(seq 50); do
    port=$((20000 + RANDOM % 12000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
      echo "$port"
      return 0
    fi
  done
  die "no free port found"
}

# Waits up to 20 s for CHECK (a command) to succeed; prints LOG and fails otherwise.
wait_for() {
  local what="$1" log="$2"
  shift 2
  for _ in $(seq 200); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.1
  done
  echo "private-slurm.sh: $what did not come up within 20 s; $log:" >&2
  tail -n 30 "$log" >&2 || true
  stop
  exit 1
}

start() {
  [ "$(id -u)" -eq 0 ] || die "needs root (slurmd starts jobs as their users)"
  local program
  for program in munged mungekey slurmctld slurmd scontrol sinfo; do
    command -v "$program" >/dev/null || [ -x "/usr/sbin/$program" ] ||
      die "$program is not installed (deploy/install-deps.sh installs slurm-wlm and munge)"
  done
  export PATH="$PATH:/usr/sbin"
  for program in "${daemons[@]}"; do
    if daemon_pid "$program" >/dev/null; then die "$program of $dir is already running (stop it first)"; fi
  done

  mkdir -p "$dir"
  dir="$(cd "$dir" && pwd)"
  mkdir -p "$dir/munge" "$dir/munge-socket" "$dir/run" "$dir/log" "$dir/state" "$dir/spool"
  # munged runs as the munge user; it refuses a key that others could read and a socket that not all
  # can reach.
  chmod 0700 "$dir/munge"
  chmod 0755 "$dir" "$dir/munge-socket" "$dir/run" "$dir/log"
  [ -s "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key"
  chown -R munge:munge "$dir/munge" "$dir/munge-socket"
  runuser -u munge -- test -x "$dir/munge-socket" ||
    die "the munge user cannot reach $dir (a directory above it is closed to others: chmod o+x it)"
  touch "$dir/log/munged.log"
  chown munge:munge "$dir/log/munged.log"
  touch "$(pid_file munged)"
  chown munge:munge "$(pid_file munged)"

  local cpus="${PRIVATE_SLURM_CPUS:-$(nproc)}" node
  node="$(hostname -s)"
  local controller_port slurmd_port
  controller_port="$(free_port)"
  slurmd_port="$(free_port)"
  [ "$slurmd_port" != "$controller_port" ] || slurmd_port=$((controller_port + 1))

  cat >"$dir/slurm.conf" <<EOF
# Written by deploy/slurm/private-slurm.sh: a single-node Slurm in $dir.
ClusterName=pipeflow
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$controller_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire is also how long a requeued job waits before it may start again (default 120 s).
AuthInfo=socket=$dir/munge-socket/munge.socket,cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$(pid_file slurmctld)
SlurmdPidFile=$(pid_file slurmd)
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups and no systemd: processes are tracked through /proc, tasks are not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Pending jobs (a requeued one among them) are looked at every 2 s, not every 60.
SchedulerParameters=sched_interval=2,bf_interval=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
ReturnToService=2
KillWait=${PRIVATE_SLURM_KILL_WAIT:-30}
MinJobAge=300
InactiveLimit=0
# The node may offer more CPUs than the machine has (PRIVATE_SLURM_CPUS).
SlurmdParameters=config_overrides
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus State=UNKNOWN
PartitionName=pipeflow Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"

  runuser -u munge -- munged --socket="$dir/munge-socket/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$(pid_file munged)" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munge.seed"
  wait_for munged "$dir/log/munged.log" test -S "$dir/munge-socket/munge.socket"
  slurmctld -f "$dir/slurm.conf"
  wait_for slurmctld "$dir/log/slurmctld.log" scontrol ping
  slurmd -f "$dir/slurm.conf" -N "$node"
  wait_for slurmd "$dir/log/slurmd.log" node_is_idle "$node"
  echo "export SLURM_CONF=$dir/slurm.conf"
}

node_is_idle() { [ "$(sinfo -h -n "$1" -o %t)" = idle ]; }

case "$action" in
  start) start ;;
  stop)
    [ -d "$dir" ] || exit 0
    dir="$(cd "$dir" && pwd)"
    stop
    ;;
  *) usage >&2; exit 2 ;;
esac
