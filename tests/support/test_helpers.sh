# Helpers of the bash tests (tests/slurm/, tests/service/, tests/install/), sourced.
# log MESSAGE: with the seconds since the test started. fail MESSAGE: exit 1 saying why.
started=$SECONDS
log() { echo "[$((SECONDS - started)) s] $*"; }
fail() { echo "FAIL: $*" >&2; exit 1; }
# wait_for SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s; fails naming WHAT when it keeps failing.
wait_for() {
  local limit="$1" what="$2" deadline=$((SECONDS + $1))
  shift 2
  until "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || fail "no $what within $limit s"
    sleep 0.2
  done
}
# scratch_dir PREFIX: makes $tmp, a new directory /tmp/PREFIX.XXXXXX, and at exit kills the processes
# in $pids, then removes $tmp when the test passed or was skipped (77), or keeps it, with the end of
# each log in it and in its data/logs/, when it failed.
pids=()
scratch_dir() {
  tmp="$(mktemp -d "/tmp/$1.XXXXXX")"
  trap remove_scratch_dir EXIT
}
remove_scratch_dir() {
  local status=$? pid file
  trap - EXIT
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    for file in "$tmp"/*.log "$tmp"/data/logs/*.log; do
      [ -f "$file" ] && { echo "---- $file (end)"; tail -n 15 "$file"; }
    done
    echo "(kept $tmp)"
  else
    rm -rf "$tmp"
  fi
  exit "$status"
}
