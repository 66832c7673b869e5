#!/usr/bin/env bash
# pipeflow workers as a Slurm job array, preempted: a private single-node Slurm
# (deploy/slurm/private-slurm.sh), a pipeflow-server with no workers of its own, the sweep
# tests/slurm/preemption.sweep (four short jobs and one long one), and two workers as array tasks of
# deploy/slurm/pipeflow-workers.sbatch. Once the long job is a quarter done, its array task is requeued
# (`scontrol requeue`, as a preemption does): Slurm sends the worker SIGTERM, the worker checkpoints the
# job and hands it back, the other worker (or the task restarted by Slurm) resumes it.
#
# It checks that every job succeeded once, that the long job was handed back (releases >= 1) from a
# checkpoint (checkpoint_step > 0) and its downloaded run file holds the same /particles, /observables
# and /parameters, bit for bit (h5diff), as an uninterrupted local run of its scene, that the preempted
# worker exited on its own before Slurm's KillWait, that the array tasks ended when the queue was empty
# (exit 0), and that no worker, srun or job step is left. It stops only the daemons it started.
#
#   tests/slurm/slurm_test.sh PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT
#
# Exit 77 (skipped) without root or without slurm-wlm, munge, h5diff or jq (deploy/install-deps.sh).
# About a minute on two cores.
set -euo pipefail

[ $# -eq 3 ] || { echo "usage: $0 PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT" >&2; exit 2; }
absolute() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }
server_program="$(absolute "$1")" worker_program="$(absolute "$2")" client_program="$(absolute "$3")"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export PATH="$PATH:/usr/sbin"

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (the private slurmd starts jobs as their users)"
for program in munged mungekey slurmctld slurmd sbatch srun squeue scontrol; do
  command -v "$program" >/dev/null || skip "$program is not installed (deploy/install-deps.sh installs slurm-wlm and munge)"
done
for program in h5diff jq; do
  command -v "$program" >/dev/null || skip "$program is not installed (deploy/install-deps.sh)"
done

source "$root/tests/support/test_helpers.sh"  # log, fail, wait_for

tmp="$(mktemp -d /tmp/pipeflow-slurm-test.XXXXXX)"
chmod 0755 "$tmp"  # munged runs as the munge user and must reach its socket below
slurm_dir="$tmp/slurm"
server_pid="" local_pid="" daemon_pids=()

# Whether a process runs (a zombie nobody reaped does not).
running() { [ -r "/proc/$1/stat" ] && [[ "$(cat "/proc/$1/stat" 2>/dev/null)" != *") Z "* ]]; }
ended() { ! running "$1"; }

cleanup() {
  local status=$? pid
  trap - EXIT
  [ -z "$local_pid" ] || kill "$local_pid" 2>/dev/null || true
  if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  "$root/deploy/slurm/private-slurm.sh" stop "$slurm_dir" || status=1
  for pid in "${daemon_pids[@]}"; do
    if running "$pid"; then echo "FAIL: Slurm daemon $pid still running after stop" >&2; status=1; fi
  done
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    local file
    for file in "$tmp"/server.log "$tmp"/workers-*.log "$tmp"/local.log "$slurm_dir"/log/slurmctld.log; do
      [ -f "$file" ] || continue
      echo "---- $file (end)"
      tail -n 25 "$file"
    done
    echo "(kept $tmp)"
  else
    rm -rf "$tmp"
  fi
  log "done"
  exit "$status"
}
trap cleanup EXIT

pipeflow() { "$client_program" "$@"; }
show() { pipeflow show "$1" -o json; }

# Slurm: one node with two CPUs, whatever the machine has.
PRIVATE_SLURM_CPUS=2 "$root/deploy/slurm/private-slurm.sh" start "$slurm_dir" >/dev/null
export SLURM_CONF="$slurm_dir/slurm.conf"
for name in munged slurmctld slurmd; do daemon_pids+=("$(cat "$slurm_dir/run/$name.pid")"); done
log "private Slurm up in $slurm_dir"

mkdir -p "$tmp/data"
# A lease of 6 s: the workers report progress every 1.5 s (a quarter of it), so the long job is seen a
# quarter done, and preempted, well before its end (at the default 20 s the first report came after 5 s).
"$server_program" --data "$tmp/data" --listen 127.0.0.1:0 --lease 6 2>"$tmp/server.log" &
server_pid=$!
wait_for 20 "server.address from pipeflow-server" test -s "$tmp/data/server.address"
PIPEFLOW_SERVER="$(cat "$tmp/data/server.address")"
export PIPEFLOW_SERVER
log "pipeflow-server on $PIPEFLOW_SERVER"

sweep="$(pipeflow sweep "$root/tests/slurm/preemption.sweep" 2>/dev/null)"
jobs_json() { pipeflow jobs --sweep "$sweep" -o json; }
long_job="$(jobs_json | jq -r '.[] | select((.sweep_point | tonumber) == 0) | .id')"
job_count="$(jobs_json | jq length)"
if [ -z "$long_job" ] || [ "$job_count" -ne 5 ]; then fail "sweep $sweep has $job_count jobs, not 5"; fi

# The workers take the address from PIPEFLOW_SERVER (sbatch passes the environment on). No periodic
# checkpoints (--checkpoint-interval 0): the one the long job resumes from is the one SIGTERM made.
array="$(sbatch --parsable --array=1-2 --cpus-per-task=1 --time=10 --chdir="$tmp" \
  --output="$tmp/workers-%A_%a.log" --export="ALL,PIPEFLOW_WORKER=$worker_program" \
  "$root/deploy/slurm/pipeflow-workers.sbatch" --exit-when-idle 10 --checkpoint-interval 0)"
log "sweep $sweep ($job_count jobs, $long_job the long one) on array job $array"

# The long job a quarter done.
quarter_done() {
  local state step total
  read -r state step total < <(show "$long_job" | jq -r '[.state, .progress.step, .progress.total_steps] | @tsv')
  [ -n "$(squeue -h -j "$array" -o %i)" ] || fail "the array tasks ended before $long_job was a quarter done"
  [ "$state" = RUNNING ] && [ "$total" -gt 0 ] && [ $((4 * step)) -ge "$total" ]
}
wait_for 90 "progress past a quarter of $long_job" quarter_done
worker_id="$(show "$long_job" | jq -r .worker_id)"
worker_pid="${worker_id##*:}"
if [ "${worker_id%:*}" != "$(hostname)" ] || [ ! -r "/proc/$worker_pid/environ" ]; then
  fail "$long_job runs on $worker_id, not a process of this machine"
fi
task_of_worker() { tr '\0' '\n' <"/proc/$worker_pid/environ" | sed -n "s/^$1=//p"; }
task="$(task_of_worker SLURM_ARRAY_JOB_ID)_$(task_of_worker SLURM_ARRAY_TASK_ID)"
[ "${task%_*}" = "$array" ] || fail "worker $worker_pid of $long_job is not a task of array job $array"
preempted_at="$(show "$long_job" | jq -r .progress.step)"
log "preempting $long_job at step $preempted_at: scontrol requeue $task (worker $worker_id)"
scontrol requeue "$task"

# Slurm's KillWait is 30 s: a worker gone within 20 s left on its own, after handing the job back.
wait_for 20 "exit of the preempted worker $worker_pid after SIGTERM" ended "$worker_pid"
# Handed back with a checkpoint (the job keeps it while it is queued or running).
released() {
  read -r releases checkpoint_step < <(show "$long_job" | jq -r '[.releases // 0, .checkpoint_step // 0] | @tsv')
  [ "$releases" -ge 1 ]
}
wait_for 10 "release of $long_job by its worker (a worker that dies leaves it to the lease)" released
[ "$checkpoint_step" -gt 0 ] || fail "$long_job was handed back without a checkpoint"
log "worker $worker_id exited and handed $long_job back with a checkpoint at step $checkpoint_step"

# The same scene uninterrupted, here, while the sweep finishes.
show "$long_job" | jq .scene >"$tmp/long.json"
"$worker_program" run "$tmp/long.json" --out "$tmp/local.h5" >/dev/null 2>"$tmp/local.log" &
local_pid=$!

status=0
pipeflow watch "$sweep" --for 150 -o json >"$tmp/watched.json" 2>/dev/null || status=$?
[ "$status" -eq 0 ] || fail "pipeflow watch $sweep ended with exit $status: $(jobs_json | jq -c '[.[] | [.id, .state, .failure]]')"
log "sweep $sweep finished"

# Every job succeeded once: no failed attempt, one stored result each.
jobs_json >"$tmp/jobs.json"
jq -e 'all(.[]; .state == "SUCCEEDED" and ((.attempts // 0) | tonumber) == 0)' "$tmp/jobs.json" >/dev/null ||
  fail "not every job succeeded at its first attempt: $(jq -c '[.[] | [.id, .state, .attempts]]' "$tmp/jobs.json")"
for job in $(jq -r '.[].id' "$tmp/jobs.json"); do
  results="$(find "$tmp/data/results" -name "$job-*.h5" | wc -l)"
  [ "$results" -eq 1 ] || fail "$job has $results stored results, not 1"
done
releases="$(show "$long_job" | jq -r '.releases // 0')"
[ "$releases" -eq 1 ] || fail "$long_job was handed back $releases times, not once"
# Resumed, not run again from the start (which would give the same file too).
# A log line is "TIME LEVEL pipeflow-worker HOST:PID: JOB: MESSAGE" (worker/logging/logging.h).
grep -q ": $long_job: resuming from the checkpoint at step $checkpoint_step\$" "$tmp"/workers-*.log ||
  fail "no worker says it resumed $long_job from step $checkpoint_step: $(grep -h ": $long_job: " "$tmp"/workers-*.log)"
if grep -q ": $long_job: cannot resume" "$tmp"/workers-*.log; then fail "$long_job did not resume"; fi

# Its result, bit for bit that of the uninterrupted run (wall times are in none of these groups).
pipeflow get "$long_job" -o "$tmp/slurm.h5" 2>/dev/null
wait_for 120 "end of the local run of $long_job" ended "$local_pid"
wait "$local_pid" || fail "the local run of $long_job failed: $(tail -n 5 "$tmp/local.log")"
local_pid=""
for group in /particles /observables /parameters; do
  if ! h5diff "$tmp/local.h5" "$tmp/slurm.h5" "$group" "$group" >"$tmp/h5diff.txt" 2>&1; then
    head -n 30 "$tmp/h5diff.txt" >&2
    fail "$group of $long_job after preemption differs from the uninterrupted run (h5diff above)"
  fi
done
log "$long_job's /particles, /observables and /parameters equal the uninterrupted run's"

# Slurm's side: the preempted task was requeued and ran again, and every task ended by itself (exit 0)
# once the queue stayed empty.
array_done() { [ -z "$(squeue -h -j "$array" -o %i)" ]; }
wait_for 60 "end of the array tasks (--exit-when-idle 10)" array_done
scontrol -o show job "$task" | grep -q 'Restarts=1' || fail "$task was not requeued: $(scontrol -o show job "$task")"
scontrol -o show job "$array" >"$tmp/array.txt"
while read -r line; do
  [[ "$line" == *"JobState=COMPLETED"* && "$line" == *" ExitCode=0:0"* ]] ||
    fail "an array task did not end by itself with exit 0: $line"
done <"$tmp/array.txt"
log "array tasks done: $task requeued once, all COMPLETED with exit 0"

# Nothing of this cluster left running: no worker, srun or job step with its SLURM_CONF.
for proc in /proc/[0-9]*; do
  case "$(cat "$proc/comm" 2>/dev/null)" in pipeflow-worke* | srun | slurmstepd) ;; *) continue ;; esac
  running "${proc#/proc/}" || continue
  if tr '\0' '\n' <"$proc/environ" 2>/dev/null | grep -qx "SLURM_CONF=$SLURM_CONF"; then
    fail "left running: ${proc#/proc/} $(tr '\0' ' ' <"$proc/cmdline")"
  fi
done
echo "PASS: $job_count jobs on a Slurm array, $long_job preempted at step $preempted_at and resumed bit for bit"
