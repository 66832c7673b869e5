#!/usr/bin/env bash
# The kill loop: kill -9 the server and the workers at random while a sweep runs, and check that
# nothing was lost or doubled. A pipeflow-server (--lease 3, so that a killed worker's job is requeued
# within seconds) on a fresh data directory, two separately started `pipeflow-worker serve`, a sweep of
# 2 x ITERATIONS short jobs (about 30 spheres, 1-2 s each); then ITERATIONS times: sleep 0.2-3 s, kill -9
# the server, a worker, or both, and start again what was killed (the server on the port it had, so that
# the workers reconnect to it). Then it lets the sweep finish and checks that
#   - every job succeeded, its result was uploaded and stored once (no job run to success twice),
#   - results/ holds exactly one file per job and nothing else (no orphan, no partial upload),
#   - every result downloads (`pipeflow get`) as the HDF5 file of the size the job states,
#   - `pipeflow study` has every point with all its seeds succeeded,
#   - some worker claimed jobs from more than one start of the server (it reconnected to a restart),
#   - no checkpoint is left, and no killed worker's temporary directory (the next worker removes it).
# It prints one line: iterations, kills, jobs, outcome; exit 1 on any loss or duplicate.
#
#   tests/service/kill_loop.sh PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT [ITERATIONS]
#
# ITERATIONS defaults to $KILL_LOOP_ITERATIONS, else 30 (about two minutes on two cores);
# $KILL_LOOP_SEED seeds the random kills (printed, to replay a failure's sequence of kills).
# Exit 77 (skipped) without jq or h5ls (deploy/install-deps.sh).
set -euo pipefail

[ $# -eq 3 ] || [ $# -eq 4 ] || {
  echo "usage: $0 PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT [ITERATIONS]" >&2
  exit 2
}
server_program="$1" worker_program="$2" client_program="$3"
iterations="${4:-${KILL_LOOP_ITERATIONS:-30}}"
[[ "$iterations" =~ ^[1-9][0-9]*$ ]] || { echo "ITERATIONS must be a positive integer, not '$iterations'" >&2; exit 2; }
seed="${KILL_LOOP_SEED:-$$}"
RANDOM="$seed"
for program in jq h5ls; do
  command -v "$program" >/dev/null || { echo "SKIP: $program is not installed (deploy/install-deps.sh)"; exit 77; }
done

source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"  # log, fail, wait_for

tmp="$(mktemp -d /tmp/pipeflow-kill-loop.XXXXXX)"
data="$tmp/data"
mkdir "$tmp/worker-tmp"  # the workers' $TMPDIR, to find what killed workers leave
server_pid="" worker_pids=("" "")

cleanup() {
  local status=$? pid
  trap - EXIT
  for pid in "$server_pid" "${worker_pids[@]}"; do
    [ -z "$pid" ] || kill "$pid" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    local file
    for file in "$tmp"/server.log "$tmp"/worker-*.log; do
      echo "---- $file (end)"
      tail -n 15 "$file"
    done
    echo "(kept $tmp; kill seed $seed)"
  else
    rm -rf "$tmp"
  fi
  exit "$status"
}
trap cleanup EXIT

pipeflow() { "$client_program" "$@"; }
server_answers() { pipeflow jobs --state running -o json >/dev/null 2>&1; }

# start_server ADDRESS: on ADDRESS, appending to one log (each start begins with its "serving" line).
start_server() {
  "$server_program" --data "$data" --listen "$1" --lease 3 2>>"$tmp/server.log" &
  server_pid=$!
}
start_worker() {
  TMPDIR="$tmp/worker-tmp" "$worker_program" serve --server "$PIPEFLOW_SERVER" 2>>"$tmp/worker-$1.log" &
  worker_pids[$1]=$!
}
# kill_hard PID: SIGKILL, and reaped, so that its port and server.lock are free.
kill_hard() { kill -9 "$1" 2>/dev/null || true; wait "$1" 2>/dev/null || true; }

start_server 127.0.0.1:0
wait_for 20 "server.address from pipeflow-server" test -s "$data/server.address"
PIPEFLOW_SERVER="$(cat "$data/server.address")"
export PIPEFLOW_SERVER
wait_for 20 "answer from pipeflow-server on $PIPEFLOW_SERVER" server_answers
start_worker 0
start_worker 1

# Two durations (two points of the study) times ITERATIONS seeds: about as long as the loop.
cat >"$tmp/kill_loop.sweep" <<EOF
base {
  particles { fill_fraction: 0.15 }
  pipe { diameter_ratio: 4 length: 0.01 }
  measure { sample_interval: 0.001 snapshot_interval: 0.1 settle_time: 0.1 }
}
axes { path: "run.duration" values: [0.6, 1.0] }
axes { path: "seed" range { first: 1 count: $iterations } }
EOF
sweep="$(pipeflow sweep "$tmp/kill_loop.sweep" 2>/dev/null)"
job_count=$((2 * iterations))
log "pipeflow-server on $PIPEFLOW_SERVER, 2 workers, sweep $sweep of $job_count jobs, $iterations kills (seed $seed)"

server_kills=0 worker_kills=0
for ((iteration = 1; iteration <= iterations; iteration++)); do
  tenths=$((2 + RANDOM % 29))  # 0.2 to 3.0 s
  sleep "$((tenths / 10)).$((tenths % 10))"
  choice=$((RANDOM % 4))  # 0: the server, 1: a worker, 2: the server and a worker, 3: a worker
  victims=()
  if [ "$choice" -eq 0 ] || [ "$choice" -eq 2 ]; then victims+=(server); fi
  if [ "$choice" -ne 0 ]; then victims+=("worker $((RANDOM % 2))"); fi
  for victim in "${victims[@]}"; do
    case "$victim" in
      server) kill_hard "$server_pid"; server_kills=$((server_kills + 1)) ;;
      worker*) kill_hard "${worker_pids[${victim#worker }]}"; worker_kills=$((worker_kills + 1)) ;;
    esac
  done
  for victim in "${victims[@]}"; do
    case "$victim" in
      server) start_server "$PIPEFLOW_SERVER" ;;
      worker*) start_worker "${victim#worker }" ;;
    esac
  done
  wait_for 20 "answer from the restarted pipeflow-server (port $PIPEFLOW_SERVER taken?)" server_answers
  log "iteration $iteration: killed ${victims[*]}; $(pipeflow jobs --sweep "$sweep" -o json | jq -r 'group_by(.state) | map("\(length) \(.[0].state | ascii_downcase)") | join(", ")')"
done

problems=()
status=0
pipeflow watch "$sweep" --for $((60 + 3 * job_count)) -o json >/dev/null 2>&1 || status=$?
pipeflow jobs --sweep "$sweep" -o json >"$tmp/jobs.json"
[ "$status" -eq 0 ] ||
  problems+=("pipeflow watch $sweep ended with exit $status: $(jq -c '[.[] | select(.state != "SUCCEEDED") | [.id, .state, .failure.kind]]' "$tmp/jobs.json")")

# Every job succeeded, its success stored once.
[ "$(jq length "$tmp/jobs.json")" -eq "$job_count" ] || problems+=("the sweep has $(jq length "$tmp/jobs.json") jobs, not $job_count")
not_succeeded="$(jq -r '[.[] | select(.state != "SUCCEEDED") | "\(.id) \(.state)"] | join(", ")' "$tmp/jobs.json")"
[ -z "$not_succeeded" ] || problems+=("not succeeded: $not_succeeded")
jobs=($(jq -r '.[].id' "$tmp/jobs.json"))
declare -A is_job
for job in "${jobs[@]}"; do
  is_job[$job]=1
  # A server killed between the commit and its log line logs no success, a worker killed before its
  # log line no upload: at most one of each, and exactly one stored result.
  # A log line is "TIME LEVEL COMPONENT: MESSAGE" (worker/logging/logging.h).
  successes="$(grep -c " pipeflow-server: $job succeeded\$" "$tmp/server.log" || true)"
  [ "$successes" -le 1 ] || problems+=("the server logged $job's success $successes times")
  uploads="$(cat "$tmp"/worker-*.log | grep -c ": $job: result uploaded\$" || true)"
  [ "$uploads" -le 1 ] || problems+=("workers uploaded $job's result $uploads times")
  results=("$data/results/$job"-*.h5)
  if [ ! -e "${results[0]}" ] || [ "${#results[@]}" -ne 1 ]; then
    problems+=("$job has $(ls "$data/results" | grep -c "^$job-" || true) result files, not 1")
  fi
done
# Nothing else in results/: no file of a job that is not in the sweep, no partial upload.
for file in "$data"/results/*; do
  [ -e "$file" ] || continue
  name="$(basename "$file")"
  if [[ ! "$name" =~ ^(j[0-9]+)-[0-9a-f]+-[0-9]+\.h5$ ]] || [ -z "${is_job[${BASH_REMATCH[1]}]:-}" ]; then
    problems+=("results/$name belongs to no job")
  fi
done
# Every result downloads as the file its job states.
for job in "${jobs[@]}"; do
  if ! pipeflow get "$job" -o "$tmp/get.h5" 2>/dev/null; then problems+=("pipeflow get $job failed"); continue; fi
  size="$(stat -c %s "$tmp/get.h5")"
  [ "$size" = "$(jq -r --arg job "$job" '.[] | select(.id == $job) | .result_size' "$tmp/jobs.json")" ] ||
    problems+=("$job downloads $size bytes, not its result_size")
  h5ls "$tmp/get.h5" >/dev/null 2>&1 || problems+=("$job's downloaded result does not open as HDF5")
done
# The study: both points, every seed of each succeeded.
pipeflow study "$sweep" -o json >"$tmp/study.json"
jq -e --argjson seeds "$iterations" '.rows | length == 2 and all(.[]; .runs == $seeds and .succeeded == $seeds)' \
  "$tmp/study.json" >/dev/null || problems+=("the study is not 2 points of $iterations seeds: $(jq -c . "$tmp/study.json")")

# Reconnects: a worker that was running when a server started again and claimed a job from that server.
# The server log holds one "serving" line per start; a claim is "... pipeflow-server: jN to HOST:PID".
reconnects="$(awk '
  / pipeflow-server: serving / { start++; next }
  / to [^ ]+:[0-9]+$/ { worker = $NF; if (!(worker in first)) first[worker] = start; else if (start > first[worker]) reconnected[worker] = 1 }
  END { n = 0; for (worker in reconnected) n++; print n }' "$tmp/server.log")"
[ "$server_kills" -eq 0 ] || [ "$reconnects" -gt 0 ] || problems+=("no worker claimed a job from a restarted server")

# A killed worker's directory is removed by the next worker to start: only the running workers' are left.
for dir in "$tmp"/worker-tmp/*; do
  [ -e "$dir" ] || continue
  case "$(basename "$dir")" in
    "pipeflow-worker-${worker_pids[0]}" | "pipeflow-worker-${worker_pids[1]}") ;;
    *) problems+=("a killed worker's $(basename "$dir") is left in \$TMPDIR") ;;
  esac
done
leftover_checkpoints="$(find "$data/checkpoints" -type f | wc -l)"
[ "$leftover_checkpoints" -eq 0 ] || problems+=("$leftover_checkpoints checkpoint files left in checkpoints/")

runs="$(cat "$tmp"/worker-*.log | grep -c ': running: ' || true)"
requeues="$(jq '[.[].lost_workers | tonumber] | add' "$tmp/jobs.json")"
outcome="nothing lost or doubled"
[ "${#problems[@]}" -eq 0 ] || outcome="${#problems[@]} problems"
summary="kill loop: $iterations iterations, $server_kills server kills, $worker_kills worker kills, $job_count jobs"
summary+=" ($runs runs started, $requeues lost-worker requeues, $reconnects workers reconnected to a restarted server), $outcome"
summary+=" ($((SECONDS - started)) s, seed $seed)"
if [ "${#problems[@]}" -ne 0 ]; then
  printf 'FAIL: %s\n' "${problems[@]}" >&2
  echo "$summary"
  exit 1
fi
echo "$summary"
