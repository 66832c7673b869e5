#!/usr/bin/env bash
# consumer_test.sh CMAKE PREFIX WORK CXX VERSION [LINK_FLAGS]: configures tests/install/consumer/ against
# the tree installed in PREFIX (find_package(pipeflow VERSION)), builds it in WORK with CXX and runs it.
set -euo pipefail
cmake="$1" prefix="$2" work="$3" cxx="$4" version="$5" link_flags="${6:-}"
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"

rm -rf "$work"
"$cmake" -S "$(dirname "${BASH_SOURCE[0]}")/consumer" -B "$work" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_EXE_LINKER_FLAGS="$link_flags" \
  -DPIPEFLOW_VERSION_WANTED="$version" > "$work.log" 2>&1 || { cat "$work.log"; fail "configuring the consumer failed"; }
# The package found is the installed one, not this build tree's.
grep -q "pipeflow_DIR:PATH=$prefix/" "$work/CMakeCache.txt" || fail "find_package(pipeflow) did not find $prefix"
"$cmake" --build "$work" >> "$work.log" 2>&1 || { cat "$work.log"; fail "building the consumer failed"; }
"$work/pipeflow_consumer" || fail "the consumer's checks failed"
