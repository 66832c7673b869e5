#!/usr/bin/env bash
# Sets up pipeflow on a fresh Debian 12 machine and runs the main job: installs the dependencies,
# builds, and runs one short example scene on this machine, printing its summary.
#
#   deploy/quickstart.sh [SCENE [pipeflow-worker run options...]]
#
# SCENE defaults to examples/df3.5-helix25-short.scene (Df = 3.5 with a 25 mm helix, 0.1 m of pipe,
# about a minute). The run file goes to BUILD_DIR (default ./build) unless --out is given.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
scene="${1:-$root/examples/df3.5-helix25-short.scene}"
[ $# -gt 0 ] && shift

"$root/deploy/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target pipeflow-worker

args=("$@")
if [[ " $* " != *" --out "* && " $* " != *" --out="* ]]; then
  name="$(basename "$scene")"
  args+=(--out "$build/${name%.*}.h5")
fi
echo "== pipeflow-worker run $scene ${args[*]}" >&2
exec "$build/worker/src/pipeflow-worker" run "$scene" "${args[@]}"
