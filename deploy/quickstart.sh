#!/usr/bin/env bash
# Sets up pipeflow on a fresh Debian 12 machine and runs the main job: installs the dependencies,
# builds, and runs one short example scene on this machine, printing its summary.
#
#   deploy/quickstart.sh [SCENE] [pipeflow-worker options...]
#
# SCENE defaults to the short Df = 4 example. BUILD_DIR (default ./build) is the build directory.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
scene="${1:-$root/examples/df4_short.scene}"
[ $# -gt 0 ] && shift

"$root/deploy/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target pipeflow-worker

echo "== pipeflow-worker run $scene $*" >&2
exec "$build/worker/src/pipeflow-worker" run "$scene" "$@"
