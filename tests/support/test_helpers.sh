# Helpers of the bash tests (tests/slurm/slurm_test.sh, tests/service/kill_loop.sh), sourced.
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
