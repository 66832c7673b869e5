#!/usr/bin/env bash
# Sets up pipeflow on a fresh Debian 12 machine and runs the main job: installs the dependencies,
# builds, starts a server with two local workers, submits a small sweep, watches it and prints its
# parameter study. The server stops at the end; its data stays for `pipeflow` queries later.
#
#   deploy/quickstart.sh [SWEEP]
#
# SWEEP defaults to examples/sweeps/quickstart.sweep (Df = 3.5, 4, 4.5 over 3 seeds, 9 short jobs,
# two or three minutes). The data directory is BUILD_DIR/quickstart-data (BUILD_DIR defaults to ./build).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
sweep="${1:-$root/examples/sweeps/quickstart.sweep}"
data="$build/quickstart-data"

"$root/deploy/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)" --target pipeflow-server pipeflow-worker pipeflow

source "$root/deploy/local-server.sh"
bin="$build/bin"
start_local_server "$bin" "$data" "$build/quickstart-server.log" 2
id="$("$bin/pipeflow" sweep "$sweep")"
echo "== pipeflow watch $id" >&2
"$bin/pipeflow" watch "$id" >/dev/null
echo "== pipeflow study $id" >&2
"$bin/pipeflow" study "$id"
