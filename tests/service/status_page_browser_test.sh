#!/usr/bin/env bash
# pipeflow-server --http in a browser: headless Chromium loads the status page of a server (with a
# client token, plain HTTP on loopback) whose local worker runs a long job, and its DOM is dumped twice,
# a few seconds apart. It checks that the page
#   - lists the job as running, with its progress, which rises from the first dump to the second,
#   - shows the study of the sweep run before it (one row of two runs),
#   - draws the job's phi(t, z) and mdot(t, z) (each diagram's scale names the slabs and the time shown),
#     from more rows in the second dump than in the first,
#   - with URL#token=TOKEN sends the token, and without it shows the server's refusal (401).
#
#   tests/service/status_page_browser_test.sh PIPEFLOW_SERVER PIPEFLOW_CLIENT
#
# Exit 77 (skipped) without chromium (deploy/install-deps.sh).
set -euo pipefail

[ $# -eq 2 ] || { echo "usage: $0 PIPEFLOW_SERVER PIPEFLOW_CLIENT" >&2; exit 2; }
server_program="$1" client_program="$2"
command -v chromium >/dev/null || { echo "SKIP: chromium is not installed (deploy/install-deps.sh)"; exit 77; }
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"  # log, fail, wait_for
data="$(cd "$(dirname "${BASH_SOURCE[0]}")/data" && pwd)"  # the sweep and the scene it submits

scratch_dir pipeflow-status-browser  # $tmp, and $pids killed at exit

token="status-page-test-token"
(umask 077; echo "$token" >"$tmp/client.token")
"$server_program" --data "$tmp/data" --listen 127.0.0.1:0 --http 127.0.0.1:0 --local-workers 1 \
  --token-file "$tmp/client.token" 2>"$tmp/server.log" &
server_pid=$!
pids+=("$server_pid")
wait_for 20 "http.address from pipeflow-server" test -s "$tmp/data/http.address"
page="$(cat "$tmp/data/http.address")"
export PIPEFLOW_SERVER="$(cat "$tmp/data/server.address")"
client() { "$client_program" --token-file "$tmp/client.token" "$@"; }

# A tiny sweep of two seeds first (one worker, oldest first), for the study table.
sweep="$(client sweep "$data/tiny-two-seeds.sweep" 2>/dev/null)"
# Long enough to be running through both dumps (about a minute on a free core); stopped with the server.
job="$(client submit "$data/long-running.scene")"
running() { client jobs --state running -o json | grep -q "\"$job\""; }
wait_for 60 "$job running" running

# dump NAME URL: the DOM after 3 s of the page's (virtual) time, in $tmp/NAME.html.
dump() {
  chromium --headless --no-sandbox --disable-gpu --user-data-dir="$tmp/chromium" --virtual-time-budget=3000 \
    --dump-dom "$2" >"$tmp/$1.html" 2>>"$tmp/chromium.log" || fail "chromium could not load $2"
}
# attribute NAME ELEMENT-START ATTRIBUTE: the attribute's value in the first element that starts so.
attribute() {
  grep -o "$2[^>]*" "$tmp/$1.html" | head -n 1 | grep -o " $3=\"[^\"]*\"" | cut -d'"' -f2
}
# text NAME ID: the text of the element with that id.
text() { grep -o "id=\"$2\"[^>]*>[^<]*" "$tmp/$1.html" | head -n 1 | sed 's/^[^>]*>//'; }

rows_held() { [ "$(attribute "$1" '<div id="live"' data-rows)" -gt 0 ] 2>/dev/null; }
dump first "$page/#token=$token"
for _ in 1 2 3; do rows_held first && break; sleep 2; dump first "$page/#token=$token"; done
[ -z "$(text first error)" ] || fail "the page shows an error: $(text first error)"
[ "$(attribute first '<div id="live"' data-job)" = "$job" ] || fail "the live diagrams are not of $job"
[ "$(attribute first '<div id="live"' data-state)" = running ] || fail "the live diagrams' job is not running"
[ "$(attribute first "<tr class=\"selectable[^\"]*\" data-job=\"$job\"" data-state)" = running ] ||
  fail "the jobs table does not list $job as running"
rows_first="$(attribute first '<div id="live"' data-rows)"
progress_first="$(attribute first "<tr class=\"selectable[^\"]*\" data-job=\"$job\"" data-progress)"
[ "$rows_first" -gt 0 ] || fail "no rows in the first dump"
for diagram in phi-scale mdot-scale; do
  [[ "$(text first "$diagram")" == "t "*" s, "*" slabs, colour "* ]] || fail "$diagram reads '$(text first "$diagram")'"
done
[ "$(attribute first '<div id="updated"' data-updates)" -ge 1 ] || fail "the page did not update"
[ "$(attribute first '<div id="study"' data-sweep)" = "$sweep" ] &&
  [ "$(attribute first '<div id="study"' data-rows)" = 1 ] ||
  fail "the study shown is not that of $sweep with one row: $(grep -o '<div id="study"[^>]*>' "$tmp/first.html")"
grep -q '<td class="number">2</td><td class="number">2</td>' "$tmp/first.html" ||
  fail "the study's row does not count 2 runs, 2 succeeded"
log "first dump: $job at progress $progress_first, $rows_first rows: $(text first phi-scale)"

more_rows() {
  dump second "$page/#token=$token"
  [ "$(attribute second '<div id="live"' data-rows)" -gt "$rows_first" ]
}
wait_for 40 "more rows of $job than $rows_first in a later dump" more_rows
progress_second="$(attribute second "<tr class=\"selectable[^\"]*\" data-job=\"$job\"" data-progress)"
awk -v a="$progress_first" -v b="$progress_second" 'BEGIN { exit !(b > a) }' ||
  fail "the progress of $job went from $progress_first to $progress_second"
rows_second="$(attribute second '<div id="live"' data-rows)"
log "second dump: progress $progress_second, $rows_second rows: $(text second phi-scale)"

# Without the token, the page shows the refusal instead of data.
dump refused "$page/"
[[ "$(text refused error)" == *"401"*"needs a token"* ]] ||
  fail "without the token the page shows '$(text refused error)'"
[ "$(attribute refused '<div id="live"' data-rows)" = 0 ] || fail "without the token the page holds rows"
echo "PASS: the status page in Chromium: $job's progress $progress_first then $progress_second," \
  "rows $rows_first then $rows_second"
