#!/usr/bin/env bash
# What the service adds to a job's wall time: the same scene run standalone (pipeflow-worker run) and as
# a job through a local pipeflow-server with one pipeflow-worker serve, alternating, R times each.
#
#   bench/service_overhead.sh [--repeat R] [--duration SECONDS | --full] [--scene FILE]...
#                             [--checkpoint-interval SECONDS] [--smoke] [--bin DIR] [--work DIR]
#
# The job is a normal one: the worker streams its field rows, heartbeats (every lease / 4 = 5 s),
# checkpoints at its default interval (300 s of wall time; --checkpoint-interval to take some in a short
# run), uploads the HDF5 file; the standalone run writes the same HDF5 file. Per case, medians over the
# repeats of:
#   wall        standalone: the worker process; service: the job's submitted_at to finished_at on the
#               server (claim, scene, run, upload, store); in brackets the client's submit to the end of
#               `pipeflow watch`, which adds two client processes;
#   not core    the job's wall time outside the core's steps: before and after the time loop (process,
#               scene, construction, commit; for the job the claim, upload and store) plus, within the
#               loop, the summary's wall_time_outside_core (sampling, HDF5 writes, the rows for the
#               server, checkpoints). Its service - standalone difference over the standalone wall is
#               "accounted": the core's steps cancel, so the machine's noise (about +-30 % on a shared
#               machine) does not swamp it as it does the plain difference of the walls;
#   CPU         standalone: the process's user + system time; service: the worker's and the server's
#               over the job (the worker's reporter thread and the server run beside the core's steps).
# The default --duration 0.2 s of simulated time is about 25 s per run of the 1 m helix scene: per
# simulated second the rows, HDF5 writes and heartbeats cost what they cost in the full run, but the
# per-job costs (claim, scene, upload, store) weigh more on it than on the paper's 3 s, and it takes no
# checkpoint, as a full run takes one (or more) every 300 s; --full runs the scenes' own duration.
# --smoke: a 0.1 m scene for 0.02 s, once, and a check that the table came out (ctest bench_smoke_service).
#
# Default scene: examples/df3.5-helix25.scene (1 m, 2297 spheres, 1760 beads). Binaries from --bin (default
# $BUILD_DIR/bin, BUILD_DIR default ./build: targets pipeflow-worker, pipeflow-server, pipeflow); files under
# --work (default $BUILD_DIR/bench-run/service-overhead).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath -m "${BUILD_DIR:-$root/build}")"
bin="$build/bin"
work="$build/bench-run/service-overhead"
repeat=3
duration=0.2
scenes=()
checkpoint_interval=
smoke=0

usage() { sed -n '2,31p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --full) duration=; shift ;;
    --scene) scenes+=("$(realpath "$2")"); shift 2 ;;
    --checkpoint-interval) checkpoint_interval="$2"; shift 2 ;;
    --smoke) smoke=1; shift ;;
    --bin) bin="$(realpath "$2")"; shift 2 ;;
    --work) work="$(realpath -m "$2")"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "service_overhead.sh: unknown option $1 (--help)" >&2; exit 2 ;;
  esac
done
if [ "$smoke" = 1 ]; then
  scenes=("$root/examples/df3.5-helix25-short.scene")
  duration=0.02
  repeat=1
fi
[ ${#scenes[@]} -gt 0 ] || scenes=("$root/examples/df3.5-helix25.scene")
for program in pipeflow-worker pipeflow-server pipeflow; do
  [ -x "$bin/$program" ] || { echo "no $bin/$program (build it, or --bin DIR)" >&2; exit 2; }
done
rm -rf "$work"
mkdir -p "$work/data"

# The server and its one worker, stopped when the script exits.
pids=()
trap 'for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done; wait 2>/dev/null || true' EXIT
"$bin/pipeflow-server" --data "$work/data" --listen 127.0.0.1:0 2>"$work/server.log" &
server_pid=$!
pids+=("$server_pid")
for _ in $(seq 100); do [ -s "$work/data/server.address" ] && break; sleep 0.1; done
[ -s "$work/data/server.address" ] || { cat "$work/server.log" >&2; exit 1; }
export PIPEFLOW_SERVER="$(cat "$work/data/server.address")"
"$bin/pipeflow-worker" serve ${checkpoint_interval:+--checkpoint-interval "$checkpoint_interval"} 2>"$work/worker.log" &
worker_pid=$!
pids+=("$worker_pid")

now() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.6f", a - b }'; }
json_number() {  # json_number FIELD FILE: the number after "FIELD": in a JSON message, quoted or not
  grep -o "\"$1\":[[:space:]]*\"\{0,1\}[-+0-9.eE]*" "$2" | head -n 1 | sed 's/.*:[[:space:]]*"\{0,1\}//'
}
json_time() {  # json_time FIELD FILE: a timestamp of the job as seconds since the epoch
  date -d "$(grep -o "\"$1\":[[:space:]]*\"[^\"]*\"" "$2" | head -n 1 | sed 's/.*:[[:space:]]*"//; s/"$//')" +%s.%N
}
ticks="$(getconf CLK_TCK)"
cpu_seconds() {  # cpu_seconds PID: user + system time of a running process
  awk -v ticks="$ticks" '{ sub(/^.*\) /, ""); print ($12 + $13) / ticks }' "/proc/$1/stat"
}
children_cpu() {  # children_cpu FILE: the user + system time of the children in `times`' output
  sed -n 2p "$1" | awk '{ t = 0; for (i = 1; i <= 2; i++) { split($i, p, /[ms]/); t += p[1] * 60 + p[2] }; print t }'
}

record() {  # record FILE VALUE...: appends the values as a line, each one present
  local file="$1" value
  shift
  for value in "$@"; do [ -n "$value" ] || { echo "a figure is missing from $file: '$*'" >&2; exit 1; }; done
  echo "$*" >>"$file"
}

# standalone SCENE N: one run of the worker alone; appends "wall loop outside cpu" to $work/CASE.standalone.
standalone() {
  local out="$work/$case.standalone.$2"
  local started ended
  started="$(now)"
  # In a subshell of its own, whose `times` (a builtin, written without a fork) is then the run's alone.
  # One thread, as a served job runs by default (--threads-per-job 1).
  ("$bin/pipeflow-worker" run "$1" "${overrides[@]}" --threads 1 --out "$out.h5" --json >"$out.json" 2>"$out.log"
   times >"$out.times")
  ended="$(now)"
  record "$work/$case.standalone" "$(minus "$ended" "$started")" "$(json_number wall_time "$out.json")" \
    "$(json_number wall_time_outside_core "$out.json")" "$(children_cpu "$out.times")"
}

# service SCENE N: one job through the server; appends "wall client loop outside worker_cpu server_cpu".
service() {
  local out="$work/$case.service.$2"
  local started ended worker_cpu server_cpu job
  worker_cpu="$(cpu_seconds "$worker_pid")" server_cpu="$(cpu_seconds "$server_pid")"
  started="$(now)"
  job="$("$bin/pipeflow" submit "$1" "${overrides[@]}" --force)"
  "$bin/pipeflow" watch "$job" >"$out.watch" 2>&1
  ended="$(now)"
  worker_cpu="$(minus "$(cpu_seconds "$worker_pid")" "$worker_cpu")"
  server_cpu="$(minus "$(cpu_seconds "$server_pid")" "$server_cpu")"
  "$bin/pipeflow" show "$job" -o json >"$out.json"
  grep -q '"state":[[:space:]]*"SUCCEEDED"' "$out.json" || { echo "job $job did not succeed" >&2; cat "$out.watch" >&2; exit 1; }
  record "$work/$case.service" "$(minus "$(json_time finished_at "$out.json")" "$(json_time submitted_at "$out.json")")" \
    "$(minus "$ended" "$started")" "$(json_number wall_time "$out.json")" \
    "$(json_number wall_time_outside_core "$out.json")" "$worker_cpu" "$server_cpu"
}

median_of() {  # the median of the numbers on stdin, one a line
  sort -g | awk '{ v[NR] = $1 } END { print NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
median() { awk -v c="$1" '{ print $c }' "$2" | median_of; }  # median COLUMN FILE

echo "== pipeflow-server on $PIPEFLOW_SERVER, one worker (log: $work/worker.log); $repeat x ${duration:-full}${duration:+ s} per case" >&2
{
  echo "| case | standalone wall [s] | service wall [s] (client) | overhead, wall [%] | not core: standalone / service [s] | overhead, accounted [%] | CPU: standalone / worker + server [s] | overhead, CPU [%] |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$work/table.md"
for scene in "${scenes[@]}"; do
  case="$(basename "$scene" .scene)"
  overrides=()
  # The scene's statistics from half the shortened run on (its settle time may lie beyond it).
  [ -z "$duration" ] || overrides=(--set "run.duration=$duration" --set "measure.settle_time=$(awk -v d="$duration" 'BEGIN { print d / 2 }')")
  : >"$work/$case.standalone"
  : >"$work/$case.service"
  for n in $(seq "$repeat"); do
    # Alternating which goes first cancels a drift of the machine's load.
    if [ $((n % 2)) = 1 ]; then standalone "$scene" "$n"; service "$scene" "$n"
    else service "$scene" "$n"; standalone "$scene" "$n"; fi
    echo "   $case $n/$repeat: standalone $(tail -n 1 "$work/$case.standalone"); service $(tail -n 1 "$work/$case.service")" >&2
  done
  # Per repeat, what is not the core's steps: standalone wall - loop + outside; service likewise.
  paste -d ' ' "$work/$case.standalone" "$work/$case.service" |
    awk '{ print $1 - $2 + $3, $5 - $7 + $8, $4, $9 + $10, $1 }' >"$work/$case.paired"
  a_wall="$(median 1 "$work/$case.standalone")"
  b_wall="$(median 1 "$work/$case.service")"
  b_client="$(median 2 "$work/$case.service")"
  a_not_core="$(median 1 "$work/$case.paired")"
  b_not_core="$(median 2 "$work/$case.paired")"
  accounted="$(awk '{ print 100 * ($2 - $1) / $5 }' "$work/$case.paired" | median_of)"
  a_cpu="$(median 3 "$work/$case.paired")"
  b_cpu="$(median 4 "$work/$case.paired")"
  awk -v c="$case" -v aw="$a_wall" -v bw="$b_wall" -v bc="$b_client" -v an="$a_not_core" -v bn="$b_not_core" \
      -v acc="$accounted" -v ac="$a_cpu" -v bcpu="$b_cpu" 'BEGIN {
    printf "| %s | %.2f | %.2f (%.2f) | %+.1f | %.3f / %.3f | %+.3f | %.2f / %.2f | %+.1f |\n",
           c, aw, bw, bc, 100 * (bw - aw) / aw, an, bn, acc, ac, bcpu, 100 * (bcpu - ac) / ac }' >>"$work/table.md"
done
cat "$work/table.md"

if [ "$smoke" = 1 ]; then
  # One row of numbers per case, each cell a number (or two).
  awk -F'|' 'NR > 2 { for (i = 3; i <= 9; i++) if ($i !~ /^ *[-+]?[0-9.]+( *[(\/] *[-+]?[0-9.]+\)?)? *$/) bad = 1; n++ }
             END { exit !(n == 1 && !bad) }' "$work/table.md" || { echo "the table did not parse" >&2; exit 1; }
  echo "service overhead smoke test passed"
fi
