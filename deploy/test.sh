#!/usr/bin/env bash
# Builds pipeflow and runs its test suite: every tier but `long` and `soak`, the flow-level tier `flow`
# (short pipes against stored references, about a minute of CPU) included.
#
#   deploy/test.sh                 build in ./build and run ctest
#   BUILD_DIR=dir deploy/test.sh   use another build directory
#   deploy/test.sh -L long         extra arguments go to ctest (here: only the long validation runs;
#                                  -LE "long|soak" is then not added); -L flow: only the flow tier
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
jobs="$(nproc)"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPIPEFLOW_BUILD_TESTS=ON
cmake --build "$build" -j"$jobs"

ctest_args=(--output-on-failure -j"$jobs" --no-tests=error --timeout 900)
if [ $# -eq 0 ]; then
  ctest_args+=(-LE "long|soak")
fi
cd "$build"
exec ctest "${ctest_args[@]}" "$@"
