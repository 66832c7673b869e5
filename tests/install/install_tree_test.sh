#!/usr/bin/env bash
# install_tree_test.sh CMAKE BUILD PREFIX SERVICE MAN_PAGES: installs BUILD into a fresh PREFIX and checks
# that the parts README "Install" names are there (SERVICE, MAN_PAGES: ON when they were built).
set -euo pipefail
cmake="$1" build="$2" prefix="$3" service="$4" man_pages="$5"
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"

rm -rf "$prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$prefix.log" || { cat "$prefix.log"; fail "cmake --install failed"; }

expected=(
  lib/libpipeflow_dem.a
  include/pipeflow/dem/simulation.h include/pipeflow/dem/scene_spec.h include/pipeflow/dem/saved_state.h
  lib/cmake/pipeflow/pipeflowConfig.cmake lib/cmake/pipeflow/pipeflowConfigVersion.cmake
  lib/cmake/pipeflow/pipeflowTargets.cmake
)
if [ "$service" = ON ]; then
  expected+=(
    bin/pipeflow bin/pipeflow-server bin/pipeflow-worker
    share/pipeflow/proto/pipeflow/v1/service.proto share/pipeflow/proto/pipeflow/v1/scene.proto
    share/pipeflow/proto/google/rpc/status.proto
  )
fi
if [ "$man_pages" = ON ]; then
  expected+=(share/man/man1/pipeflow.1.gz share/man/man1/pipeflow-server.1.gz share/man/man1/pipeflow-worker.1.gz)
fi
for file in "${expected[@]}"; do
  [ -f "$prefix/$file" ] || fail "$file is not installed"
done
# The core's internal headers stay out: the public ones must not need them.
[ ! -e "$prefix/include/pipeflow/dem/simulation_state.h" ] || fail "an internal header is installed"
log "installed $(find "$prefix" -type f | wc -l) files into $prefix"
