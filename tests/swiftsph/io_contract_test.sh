#!/usr/bin/env bash
# io_contract_test.sh - the ctest test_snapshot_contract: short swiftsph runs
# (snapshot_runs.py: gas, gas and dark matter, an open box, and every
# built-in scene) whose snapshots and XDMF series must hold what SWIFT's
# readers read (snapshot_contract.py, numpy and h5py only), and whose series
# ParaView's XDMF reader must open as their snapshots (xdmf_paraview.py,
# with pvpython from Debian's paraview and python3-paraview, which
# scripts/setup installs: without them the test fails).
# Exit status: 0 when all holds, 1 when something does not, 77 without
# h5py.
#
# Usage: io_contract_test.sh SWIFTSPH PYTHON
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
swiftsph="$1"
python="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$python" "$here/snapshot_runs.py" "$swiftsph" "$work" || exit $?
status=0
"$python" "$here/snapshot_contract.py" "$work"/*/ || status=1
# pvpython's own start-up (a missing module, no OpenGL) is not the XMF's
# fault: only a working ParaView can fail the test.
if command -v pvpython >/dev/null &&
   pvpython -c "import paraview.simple" >/dev/null 2>&1; then
  pvpython "$here/xdmf_paraview.py" "$work"/*/*.xmf || status=1
else
  echo "FAIL ParaView: pvpython cannot run here (install Debian's paraview and python3-paraview: scripts/setup does)"
  status=1
fi
exit "$status"
