# Sourced by the deploy and example scripts: starts pipeflow-server with local workers on a data
# directory, on a free loopback port, stopped when the calling script exits.
#
#   start_local_server BIN DATA LOG WORKERS    # then PIPEFLOW_SERVER is its address
start_local_server() {
  local bin="$1" data="$2" log="$3" workers="$4"
  rm -f "$data/server.address"
  "$bin/pipeflow-server" --data "$data" --listen 127.0.0.1:0 --local-workers "$workers" 2>"$log" &
  local_server_pid=$!
  trap 'kill $local_server_pid 2>/dev/null; wait $local_server_pid 2>/dev/null || true' EXIT
  for _ in $(seq 100); do [ -s "$data/server.address" ] && break; sleep 0.1; done
  [ -s "$data/server.address" ] || { cat "$log" >&2; return 1; }
  PIPEFLOW_SERVER="$(cat "$data/server.address")"
  export PIPEFLOW_SERVER
  echo "== pipeflow-server on $PIPEFLOW_SERVER with $workers local workers (log: $log)" >&2
}
