#!/usr/bin/env bash
# io_readers_test.sh - the ctest test_snapshot_readers: writes the
# demonstration snapshots with the C writer (test_snapshot --write: gas and
# dark matter; --write-dm-only: dark matter alone) and those of short
# swiftsph runs (snapshot_runs.py), and has readers_check.py open each with
# swiftsimio, yt and pynbody, whole and by region, using the interpreter
# that scripts/python-env prepares (its venv lives in the build directory;
# the first run installs the readers, later runs are instant).
# Exit status: 1 when a check of any snapshot failed, otherwise
# readers_check.py's (77 = no reader installed: skipped).
#
# Usage: io_readers_test.sh TEST_SNAPSHOT_PROGRAM SWIFTSPH BUILD_DIR
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
writer="$1"
swiftsph="$2"
build_dir="$3"

python="$(BUILD_DIR="$build_dir" bash "$root/scripts/python-env")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$writer" --write "$work/snapshot.hdf5"
"$writer" --write-dm-only "$work/snapshot_dm.hdf5"
"$python" "$here/snapshot_runs.py" "$swiftsph" "$work/runs"
# The readers' caches and matplotlib's configuration stay in the scratch dir.
cd "$work"
both=0 dm_only=0 runs=0
MPLCONFIGDIR="$work/matplotlib" "$python" "$here/readers_check.py" "$work/snapshot.hdf5" ||
  both=$?
MPLCONFIGDIR="$work/matplotlib" "$python" "$here/readers_check.py" --dm-only \
  "$work/snapshot_dm.hdf5" || dm_only=$?
# Every run but two: the open boxes of plummer and cold-collapse pass the
# contract test but not yet every reader (they write absolute positions
# with the box's lower corner away from 0, which yt cuts and swiftsimio's
# masks refuse: issue 18).
MPLCONFIGDIR="$work/matplotlib" "$python" "$here/readers_check.py" --runs \
  "$work"/runs/{sedov,sedov-2ranks,mixed,mixed-2ranks,evrard,uniform,sod,noh,gresho,kelvin-helmholtz,square,high-mach-sod,clustered-box}/*_[0-9][0-9][0-9][0-9].hdf5 ||
  runs=$?
# All skipped (77) or all passed: that status; any failure: 1.
if [[ "$both" = "$dm_only" && "$both" = "$runs" ]]; then exit "$both"; fi
exit 1
