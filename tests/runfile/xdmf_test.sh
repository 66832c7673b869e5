#!/usr/bin/env bash
# The XDMF beside a run file, read by ParaView's XDMF reader: xdmf_test.py, run by the first Python
# that has it (python3, the system's python3 where another comes first on PATH, ParaView's pvpython).
#
#   tests/runfile/xdmf_test.sh PIPEFLOW_WORKER
#
# Exit 77 (skipped) where none has them: deploy/install-deps.sh installs python3-paraview.
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: $0 PIPEFLOW_WORKER" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
for python in python3 /usr/bin/python3 pvpython; do
  if command -v "$python" >/dev/null && "$python" -c 'import vtkmodules.vtkIOXdmf2' 2>/dev/null; then
    exec "$python" "$here/xdmf_test.py" "$1"
  fi
done
echo "SKIP: no Python with VTK's XDMF reader (deploy/install-deps.sh installs python3-paraview)"
exit 77
