#!/usr/bin/env bash
# Runs the reduced studies of the paper's figures on this machine (about an hour on 2 cores) and writes
# each study's table, fits and figures:
#
#   examples/studies/run-reduced.sh [OUT]
#
# OUT defaults to BUILD_DIR/studies (BUILD_DIR: ./build, built by deploy/quickstart.sh or
# deploy/test.sh). A server with one local worker per core keeps its data in OUT/data; run again, every
# stored run is reused, so an interrupted run continues where it stopped. OUT/NAME.txt holds the study
# and its fits, OUT/figures/NAME-*.png, .svg and .pdf the figures and NAME-*.csv their points.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
out="${1:-$build/studies}"
cmake --build "$build" -j"$(nproc)" --target pipeflow-server pipeflow-worker pipeflow
mkdir -p "$out/figures"

source "$root/deploy/local-server.sh"
bin="$build/bin"
start_local_server "$bin" "$out/data" "$out/server.log" "$(nproc)"

# Each study with the fits it is for; the figure of each fit but the texture table.
studies=(
  "fig2-beverloo beverloo lognormal"
  "fig3-jamming jamming"
  "fig10-helix-wavelength helix"
  "fig11-helix-diameter helix-beverloo"
  "fig13-textures textures"
)
declare -A sweep_of
for study in "${studies[@]}"; do
  name="${study%% *}"
  sweep_of[$name]="$("$bin/pipeflow" sweep "$root/examples/studies/$name-reduced.sweep")"
done
for study in "${studies[@]}"; do
  read -r name fits <<<"$study"
  id="${sweep_of[$name]}"
  echo "== $name: pipeflow watch $id" >&2
  "$bin/pipeflow" watch "$id" >/dev/null || echo "   (not every run succeeded; the study uses those that did)" >&2
  {
    echo "# $name ($id): pipeflow study $id"
    "$bin/pipeflow" study "$id"
    for fit in $fits; do
      echo
      echo "# pipeflow study $id --fit $fit"
      "$bin/pipeflow" study "$id" --fit "$fit" || true
      [ "$fit" = textures ] || "$bin/pipeflow" plot "$id" --fit "$fit" -o "$out/figures/$name" >&2 || true
    done
  } | tee "$out/$name.txt"
done
