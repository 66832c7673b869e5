#!/usr/bin/env bash
# Builds pipeflow and runs its test suite: every tier but `long` and `soak`, the flow-level tier `flow`
# (short pipes against stored references, about a minute of CPU) included.
#
#   deploy/test.sh                 build in ./build and run ctest
#   BUILD_DIR=dir deploy/test.sh   use another build directory
#   deploy/test.sh -L long         extra arguments go to ctest (here: only the long validation runs;
#                                  -LE "long|soak" is then not added); -L flow: only the flow tier
#   deploy/test.sh --sanitize      the same suite built with ASan and UBSan in ./build-asan (slow)
# Without ctest arguments the fuzzers (tests/fuzz/) also run, 20 s each, built by clang in ./build-fuzz.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
jobs="$(nproc)"
configure=(-DCMAKE_BUILD_TYPE=Release -DPIPEFLOW_BUILD_TESTS=ON)
run_fuzzers=$(( $# == 0 ))
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build="${BUILD_DIR:-$root/build-asan}"
  configure+=(-DPIPEFLOW_SANITIZE=ON)
  # Leaks at exit (gRPC's and protobuf's globals) are not failures; any other report is.
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0}" UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
fi

cmake -S "$root" -B "$build" "${configure[@]}"
cmake --build "$build" -j"$jobs"

# The fuzzers: only the parser libraries, sanitized, each run on its corpus for 20 s.
if [ "$run_fuzzers" -eq 1 ]; then
  fuzz_build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
  CC=clang CXX=clang++ cmake -S "$root" -B "$fuzz_build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPIPEFLOW_FUZZ=ON \
    -DPIPEFLOW_BUILD_TESTS=OFF -DPIPEFLOW_BUILD_BENCH=OFF
  cmake --build "$fuzz_build" -j"$jobs" --target pipeflow_fuzzers
  for corpus in "$root"/tests/fuzz/corpus/*/; do
    name="$(basename "$corpus")"
    found="$fuzz_build/fuzz/found-$name"  # new inputs go here, not into the repository's corpus
    log="$fuzz_build/fuzz/$name.log"
    mkdir -p "$found"
    if ! "$fuzz_build/fuzz/fuzz_$name" -max_total_time=20 -rss_limit_mb=2048 -timeout=10 \
      -dict="$root/tests/fuzz/$name.dict" -artifact_prefix="$fuzz_build/fuzz/$name-" "$found" "$corpus" \
      > "$log" 2>&1; then
      tail -n 40 "$log"
      echo "test.sh: fuzz_$name failed; its input is in $fuzz_build/fuzz/ (log: $log)" >&2
      exit 1
    fi
    echo "fuzz_$name: $(tail -n 1 "$log")"
  done
fi

ctest_args=(--output-on-failure -j"$jobs" --no-tests=error --timeout 900)
if [ $# -eq 0 ]; then
  ctest_args+=(-LE "long|soak")
fi
cd "$build"
exec ctest "${ctest_args[@]}" "$@"
