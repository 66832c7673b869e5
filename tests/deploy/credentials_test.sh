#!/usr/bin/env bash
# deploy/credentials.sh as a person uses it: makes the credentials, and the server, worker and client
# command lines it prints work as printed (only the server's --listen is narrowed to loopback): a TLS
# server with both tokens, a worker that runs a job through it, the client that submits and watches it.
# It refuses to overwrite, and leaves its files 0600 in a 0700 directory.
#
#   tests/deploy/credentials_test.sh PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT
#
# Fails when openssl is not installed: deploy/install-deps.sh installs it.
set -euo pipefail

[ $# -eq 3 ] || { echo "usage: $0 PIPEFLOW_SERVER PIPEFLOW_WORKER PIPEFLOW_CLIENT" >&2; exit 2; }
server_program="$1" worker_program="$2" client_program="$3"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
command -v openssl >/dev/null || { echo "FAIL: openssl is not installed (deploy/install-deps.sh installs it)" >&2; exit 1; }

fail() { echo "FAIL: $*" >&2; exit 1; }
tmp="$(mktemp -d /tmp/pipeflow-credentials-test.XXXXXX)"
pids=()
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT

# The client as the printed lines name it; the server and the worker are exec'd (their pids are theirs).
pipeflow() { "$client_program" "$@"; }

# A port nothing listens on, for the printed lines to use as they are.
port=""
for _ in $(seq 50); do
  candidate=$((20000 + RANDOM % 12000))
  if ! (exec 3<>"/dev/tcp/127.0.0.1/$candidate") 2>/dev/null; then port="$candidate"; break; fi
done
[ -n "$port" ] || fail "no free port"

cred="$tmp/credentials"
"$root/deploy/credentials.sh" --port "$port" --data "$tmp/data" "$cred" localhost 127.0.0.1 >"$tmp/printed.txt"
cat "$tmp/printed.txt"

[ "$(stat -c %a "$cred")" = 700 ] || fail "$cred has mode $(stat -c %a "$cred"), not 700"
for file in ca.pem server.pem server.key client.token worker.token; do
  [ -s "$cred/$file" ] || fail "no $cred/$file"
  [ "$(stat -c %a "$cred/$file")" = 600 ] || fail "$cred/$file has mode $(stat -c %a "$cred/$file"), not 600"
done
[ ! -e "$cred/ca.key" ] || fail "the CA's key was left in $cred"
[ "$(cat "$cred/client.token")" != "$(cat "$cred/worker.token")" ] || fail "the two tokens are the same"
openssl x509 -in "$cred/server.pem" -noout -ext subjectAltName | grep -q 'DNS:localhost, IP Address:127.0.0.1' ||
  fail "server.pem does not name localhost and 127.0.0.1"

before="$(cat "$cred"/*)"
if "$root/deploy/credentials.sh" "$cred" localhost >"$tmp/again.txt" 2>&1; then fail "a second run over $cred succeeded"; fi
grep -q "not overwriting" "$tmp/again.txt" || fail "the second run did not say why: $(cat "$tmp/again.txt")"
[ "$(cat "$cred"/*)" = "$before" ] || fail "the second run changed $cred"

line() { grep -E "^  $1" "$tmp/printed.txt" || fail "no line starting with '$1' printed"; }
server_line="$(line 'pipeflow-server ')"
worker_line="$(line 'pipeflow-worker serve ')"
export_line="$(line 'export PIPEFLOW_SERVER=')"
client_line="$(line 'pipeflow --tls-ca ')"
[[ "$server_line" == *"--listen 0.0.0.0:$port "* ]] || fail "the server line does not listen on port $port"
server_line="${server_line/--listen 0.0.0.0:$port/--listen 127.0.0.1:$port}"

mkdir -p "$tmp/data"
server_line="$(printf %q "$server_program")${server_line#  pipeflow-server}"
worker_line="$(printf %q "$worker_program")${worker_line#  pipeflow-worker}"
eval "exec $server_line" 2>"$tmp/server.log" &
pids+=($!)
for _ in $(seq 100); do [ -s "$tmp/data/server.address" ] && break; sleep 0.1; done
[ -s "$tmp/data/server.address" ] || fail "the server did not start: $(cat "$tmp/server.log")"
eval "exec $worker_line" 2>"$tmp/worker.log" &
pids+=($!)

eval "$export_line"
eval "$client_line" >"$tmp/jobs.txt" || fail "the printed client line failed"
client_options="${client_line% jobs}"
cat >"$tmp/tiny.scene" <<'EOF'
seed: 3
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.002 }
measure { sample_interval: 0.0002 snapshot_interval: 0.001 }
EOF
job="$(eval "$client_options submit $(printf %q "$tmp/tiny.scene")")" || fail "submit failed"
eval "$client_options watch $job" >"$tmp/watch.txt" ||
  fail "$job did not succeed: $(cat "$tmp/watch.txt") $(cat "$tmp/worker.log")"

# The server speaks TLS only: without --tls-ca the client cannot reach it.
status=0
pipeflow --token-file "$cred/client.token" --timeout 3 jobs >/dev/null 2>"$tmp/plaintext.txt" || status=$?
[ "$status" -eq 5 ] || fail "a plaintext client got exit $status, not 5 (unreachable): $(cat "$tmp/plaintext.txt")"
echo "PASS: credentials, a TLS server with both tokens, a worker and a client, as printed"
