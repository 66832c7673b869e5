#!/usr/bin/env bash
# pipeflow-server --http, its JSON as a script reads it (curl, jq): a server with one local worker runs a
# tiny sweep of two seeds, then a long job (cancelled once checked). It checks that
#   - /api/jobs lists the jobs with their states, and a running job's progress rises between two reads,
#   - /api/jobs/ID/live gives a running job's field rows from the sample asked for, and a finished job's
#     every row (from its result file), one row per sample with a value per slab,
#   - /api/study?sweep_id= is the sweep's study (one row of two runs),
#   - other methods get 405, other paths 404, bad parameters 400 and unknown ids 404, each with a message,
#   - the JSON is not compressed for a browser that accepts brotli,
#   - without a token, /api/ answers only requests whose Host is a loopback address or localhost,
#   - off loopback --http is refused as --listen is (exit 2), as are an address without a port number
#     and the port of another server's page,
#   - with a token configured /api/ needs it (401 without or wrong, 403 for the worker token), over
#     HTTPS with the server's certificate,
#   - SIGTERM stops the server with its page (exit 0).
#
#   tests/service/status_page_test.sh PIPEFLOW_SERVER PIPEFLOW_CLIENT
#
# Exit 77 (skipped) without curl, jq or openssl (deploy/install-deps.sh).
set -euo pipefail

[ $# -eq 2 ] || { echo "usage: $0 PIPEFLOW_SERVER PIPEFLOW_CLIENT" >&2; exit 2; }
server_program="$1" client_program="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
for program in curl jq openssl; do
  command -v "$program" >/dev/null || { echo "SKIP: $program is not installed (deploy/install-deps.sh)"; exit 77; }
done
source "$root/tests/support/test_helpers.sh"  # log, fail, wait_for

scratch_dir pipeflow-status-page  # $tmp, and $pids killed at exit

# get PATH [CURL OPTIONS...]: the body of GET $page$PATH; the HTTP status in $tmp/status.
get() {
  local path="$1"
  shift
  curl -sS -o "$tmp/body.json" -w '%{http_code}' "$@" "$page$path" >"$tmp/status"
  cat "$tmp/body.json"
}
# expect_status CODE PATH [CURL OPTIONS...]: GET answers CODE with an error message.
expect_status() {
  local code="$1" path="$2"
  shift 2
  get "$path" "$@" >/dev/null
  [ "$(cat "$tmp/status")" = "$code" ] ||
    fail "GET $path: status $(cat "$tmp/status"), not $code: $(cat "$tmp/body.json")"
  jq -e '.error | length > 0' "$tmp/body.json" >/dev/null || fail "GET $path: no error message: $(cat "$tmp/body.json")"
}

# Off loopback, the page needs TLS and a token as the gRPC side does; nor does it take a unix socket.
status=0
"$server_program" --data "$tmp/refused" --listen 127.0.0.1:0 --http 0.0.0.0:0 2>"$tmp/refused.log" || status=$?
[ "$status" -eq 2 ] || fail "--http 0.0.0.0:0 without TLS: exit $status, not 2"
grep -q "0.0.0.0:0 is not a loopback address" "$tmp/refused.log" || fail "no reason given: $(cat "$tmp/refused.log")"
for address in unix:/tmp/x 127.0.0.1 127.0.0.1:http 127.0.0.1:65536; do
  status=0
  "$server_program" --data "$tmp/refused" --http "$address" 2>"$tmp/refused.log" || status=$?
  [ "$status" -eq 2 ] || fail "--http $address: exit $status, not 2"
  grep -q "takes HOST:PORT" "$tmp/refused.log" || fail "--http $address: no reason given: $(cat "$tmp/refused.log")"
done

"$server_program" --data "$tmp/data" --listen 127.0.0.1:0 --http 127.0.0.1:0 --local-workers 1 2>"$tmp/server.log" &
server_pid=$!
pids+=("$server_pid")
wait_for 20 "http.address from pipeflow-server" test -s "$tmp/data/http.address"
page="$(cat "$tmp/data/http.address")"
export PIPEFLOW_SERVER="$(cat "$tmp/data/server.address")"
[[ "$page" == http://127.0.0.1:* ]] || fail "http.address holds '$page'"
log "pipeflow-server on $PIPEFLOW_SERVER, its page on $page"

# A second server cannot take the page's port (no SO_REUSEPORT), and says so.
status=0
"$server_program" --data "$tmp/second" --listen 127.0.0.1:0 --http "${page#http://}" 2>"$tmp/second.log" || status=$?
[ "$status" -eq 2 ] || fail "a second server on the page's port: exit $status, not 2"
grep -q "${page#http://} is in use" "$tmp/second.log" || fail "no reason given: $(cat "$tmp/second.log")"

# A tiny sweep of two seeds, then a job long enough to be running through the checks below (about a
# minute on a free core); cancelled then.
sweep="$("$client_program" sweep "$root/tests/service/data/tiny-two-seeds.sweep" 2>/dev/null)"
long="$("$client_program" submit "$root/tests/service/data/long-running.scene")"

# The page itself, with no token configured.
get / | grep -q "<title>pipeflow status</title>" || fail "GET / is not the page"
[ "$(cat "$tmp/status")" = 200 ] || fail "GET /: status $(cat "$tmp/status")"

# The sweep's jobs finish first (one worker, oldest first); then the long one runs.
sweep_done() { [ "$(get "/api/jobs?sweep_id=$sweep&state=succeeded" | jq '.jobs | length')" -eq 2 ]; }
wait_for 60 "two succeeded jobs of $sweep" sweep_done
get "/api/jobs" | jq -e --arg long "$long" '[.jobs[] | select(.id == $long)] | length == 1' >/dev/null ||
  fail "/api/jobs does not list $long: $(cat "$tmp/body.json")"
first_tiny="$(get "/api/jobs?sweep_id=$sweep" | jq -r '.jobs[0].id')"

# A finished job's every row, from its result file: 0.002 s sampled every 0.2 ms, a dozen samples.
get "/api/jobs/$first_tiny/live?from=0" >"$tmp/tiny_rows.json"
jq -e '.finished and .state == "succeeded" and .more == false and .next >= 10 and (.rows | length) == .next
       and ([.rows[].sample | tonumber] == [range(.next)])
       and all(.rows[]; (.packing_fraction | length) > 0
                        and (.slab_mass_flux | length) == (.packing_fraction | length))' \
  "$tmp/tiny_rows.json" >/dev/null || fail "the rows of $first_tiny: $(head -c 600 "$tmp/tiny_rows.json")"
samples="$(jq .next "$tmp/tiny_rows.json")"
get "/api/jobs/$first_tiny/live?from=7" | jq -e --argjson samples "$samples" \
  '[.rows[].sample | tonumber] == [range(7; $samples)] and .next == $samples' >/dev/null ||
  fail "rows from sample 7 of $first_tiny: $(head -c 300 "$tmp/body.json")"

# The study of the sweep: one point, both seeds.
get "/api/study?sweep_id=$sweep" | jq -e '(.rows | length) == 1 and .rows[0].runs == 2 and .rows[0].succeeded == 2
                                          and .rows[0].mass_flux.mean > 0' >/dev/null ||
  fail "the study of $sweep: $(cat "$tmp/body.json")"

# The long job runs: its progress rises, and its rows come in from where the last read ended.
step_of() { get "/api/jobs/$long" | jq -r '.progress.step | tonumber'; }
running_with_rows() {
  [ "$(get "/api/jobs/$long" | jq -r .state)" = RUNNING ] && [ "$(step_of)" -gt 0 ] &&
    [ "$(get "/api/jobs/$long/live" | jq '.rows | length')" -gt 0 ]
}
wait_for 60 "$long running with rows" running_with_rows
step="$(step_of)"
next="$(get "/api/jobs/$long/live?from=0" | jq .next)"
jq -e '.finished == false and .state == "running" and .rows[0].sample == "0"' "$tmp/body.json" >/dev/null ||
  fail "the live rows of $long: $(head -c 300 "$tmp/body.json")"
get "/api/jobs?state=running" | jq -e --arg long "$long" '[.jobs[].id] == [$long]' >/dev/null ||
  fail "/api/jobs?state=running: $(cat "$tmp/body.json")"
progressed() {
  [ "$(step_of)" -gt "$step" ] && [ "$(get "/api/jobs/$long/live?from=$next" | jq '.rows | length')" -gt 0 ]
}
wait_for 30 "progress of $long past step $step and rows after sample $next" progressed
get "/api/jobs/$long/live?from=$next" |
  jq -e --argjson next "$next" '(.rows[0].sample | tonumber) == $next' >/dev/null ||
  fail "rows from sample $next of $long: $(head -c 300 "$tmp/body.json")"
log "$long running: step $step, then $(step_of); rows up to sample $next, then $(get "/api/jobs/$long/live" | jq .next)"

# Read-only, and precise about what it refuses.
curl -sS -o "$tmp/body.json" -w '%{http_code}' -X POST "$page/api/jobs" >"$tmp/status"
[ "$(cat "$tmp/status")" = 405 ] || fail "POST /api/jobs: status $(cat "$tmp/status"), not 405"
curl -sS -D "$tmp/headers" -o /dev/null -X DELETE "$page/api/jobs/$long"
grep -qi "^Allow: GET, HEAD" "$tmp/headers" || fail "DELETE: no Allow header: $(cat "$tmp/headers")"
[ "$(get "/api/jobs/$long" | jq -r .state)" = RUNNING ] || fail "a DELETE changed $long"
# JSON goes uncompressed: httplib's brotli, which a browser asks for, takes seconds a megabyte.
curl -sS -D "$tmp/headers" -o /dev/null -H "Accept-Encoding: br, gzip" "$page/api/jobs/$long/live"
if grep -qi "^Content-Encoding" "$tmp/headers"; then fail "a live answer was compressed: $(cat "$tmp/headers")"; fi
# Without a token, only requests that name the server by a loopback address (no DNS rebinding).
expect_status 403 /api/jobs -H "Host: rebound.example:${page##*:}"
get /api/jobs -H "Host: localhost:${page##*:}" >/dev/null
[ "$(cat "$tmp/status")" = 200 ] || fail "Host: localhost got status $(cat "$tmp/status")"
expect_status 404 /nope
expect_status 404 /api/jobs/
expect_status 404 /api/jobs/j999
expect_status 404 /api/study?sweep_id=s999
expect_status 400 /api/jobs?state=bogus
grep -q "state: 'bogus' is not one of" "$tmp/body.json" || fail "the message for state=bogus: $(cat "$tmp/body.json")"
expect_status 400 "/api/jobs?colour=red"
expect_status 400 "/api/jobs?page_size=many"
expect_status 400 "/api/jobs/zz"
expect_status 400 "/api/jobs/$long/live?from=-1"
expect_status 400 "/api/jobs/$long/live?from=1&from=2"
expect_status 400 "/api/study"
expect_status 400 "/api/study?sweep_id=$sweep&fit=astrology"

"$client_program" cancel "$long" >/dev/null
cancelled() { [ "$(get "/api/jobs/$long" | jq -r .state)" = CANCELLED ]; }
wait_for 30 "$long cancelled" cancelled

kill -TERM "$server_pid"
status=0
wait "$server_pid" || status=$?
pids=()
[ "$status" -eq 0 ] || fail "pipeflow-server ended with exit $status after SIGTERM"
if curl -s -o /dev/null "$page/"; then fail "the page still answers after the server stopped"; fi

# With TLS and tokens (deploy/credentials.sh), over HTTPS: /api/ needs the client token.
cred="$tmp/credentials"
"$root/deploy/credentials.sh" "$cred" localhost 127.0.0.1 >/dev/null
"$server_program" --data "$tmp/tls-data" --listen 127.0.0.1:0 --http 127.0.0.1:0 --tls-cert "$cred/server.pem" \
  --tls-key "$cred/server.key" --token-file "$cred/client.token" --worker-token-file "$cred/worker.token" \
  2>"$tmp/tls-server.log" &
pids+=($!)
wait_for 20 "http.address from the TLS pipeflow-server" test -s "$tmp/tls-data/http.address"
page="$(cat "$tmp/tls-data/http.address")"
[[ "$page" == https://127.0.0.1:* ]] || fail "the TLS server's http.address holds '$page'"
tls=(--cacert "$cred/ca.pem")
expect_status 401 /api/jobs "${tls[@]}"
expect_status 401 /api/jobs "${tls[@]}" -H "Authorization: Bearer not-the-token"
expect_status 403 /api/jobs "${tls[@]}" -H "Authorization: Bearer $(cat "$cred/worker.token")"
get /api/jobs "${tls[@]}" -H "Authorization: Bearer $(cat "$cred/client.token")" | jq -e '.jobs == []' >/dev/null ||
  fail "the client token: status $(cat "$tmp/status"): $(cat "$tmp/body.json")"
get / "${tls[@]}" | grep -q "<title>pipeflow status</title>" || fail "GET / over HTTPS is not the page"
if curl -s -o /dev/null "http://${page#https://}/"; then fail "the TLS server's page answers plain HTTP"; fi
echo "PASS: the status page's JSON, its refusals and its token"
