#!/usr/bin/env bash
# benchmarks/run-mpi.sh - swiftsph on MPI ranks against threads of one
# process: the Sedov blast at 64^3 to its end time (t = 0.05; hydro) and
# the Plummer sphere of 64,000 particles to t = 1 (gravity), each as
#   1x2  one process, 2 threads
#   2x1  mpirun -np 2, 1 thread per rank
#   2x2  mpirun -np 2, 2 threads per rank (oversubscribed on 2 cores)
# interleaved (1x2, 2x1, 2x2, 1x2, ...) so that the machine's noise
# affects all alike.  Per run: the process wall time (hydro/timed_run.py),
# swiftsph's own, the steps; on several ranks the messages and megabytes
# the steps sent (swiftsph's summary line) and, from the task dumps of
# every DUMP-th step, each rank's busy thread time, the imbalance
# (max - min) / mean of the ranks' busy times and the share of thread time
# not in tasks (waiting for messages, dependencies or conflicts).
# Writes mpi.csv (scene,config,rep,metric,value), mpi-meta.txt (date, command,
# machine, load) and mpi.md (mpi/report.py: the tables) into --out, and
# prints mpi.md.
#
# Usage: benchmarks/run-mpi.sh [--quick] [--reps N] [--out DIR]
#                              [--swiftsph PROGRAM]
#   --quick          32^3, 1 repetition: for trying the script
#   --reps N         repetitions of each configuration (default 2)
#   --out DIR        default benchmarks/results; runs go to DIR/mpi-runs
#   --swiftsph PROG  use this swiftsph instead of building build/ with
#                    scripts/setup
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
die() { printf 'run-mpi: error: %s\n' "$*" >&2; exit 1; }
say() { printf 'run-mpi: %s\n' "$*" >&2; }

quick=0 reps=2 out="$ROOT/benchmarks/results" swiftsph=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; reps=1 ;;
    --reps) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--reps needs a positive integer"
            reps="$2"; shift ;;
    --out) [[ -n "${2:-}" ]] || die "--out needs a directory"; out="$2"; shift ;;
    --swiftsph) [[ -x "${2:-}" ]] || die "--swiftsph: '${2:-}' is not a program"
                swiftsph="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift ;;
    *) die "unknown option '$1' (see the comment at the top of $0)" ;;
  esac
  shift
done

if [[ -z "$swiftsph" ]]; then
  "$ROOT/scripts/setup" >&2
  swiftsph="$ROOT/build/swiftsph/swiftsph"
fi
PYTHON="$("$ROOT/swiftsph/tools/find_python")"
command -v mpirun >/dev/null || die "mpirun not found (Debian: openmpi-bin; scripts/setup installs it)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# scene, then its arguments (--quick: smaller)
SEDOV=(--scene sedov -P Scene:resolution:64)
PLUMMER=(--scene plummer -P TimeIntegration:time_end:1)
dump=50
if [[ $quick -eq 1 ]]; then
  SEDOV=(--scene sedov -P Scene:resolution:32)
  PLUMMER=(--scene plummer -P Scene:resolution:24 -P TimeIntegration:time_end:1)
  dump=20
fi
mkdir -p "$out"
out="$(cd "$out" && pwd)"
runs="$out/mpi-runs"
rm -rf "$runs"
mkdir -p "$runs"
csv="$out/mpi.csv"
echo "scene,config,rep,metric,value" >"$csv"

# the command of scene $1 in configuration $2 (ranks x threads)
command_of() {
  local ranks="${2%x*}" threads="${2#*x}" scene=()
  if [[ $1 == sedov ]]; then scene=("${SEDOV[@]}"); else scene=("${PLUMMER[@]}"); fi
  local args=("${scene[@]}" --threads "$threads" --task-dumps "$dump")
  if [[ $ranks -eq 1 ]]; then
    printf '%s\n' "$swiftsph" "${args[@]}"
  else
    # --bind-to none: the ranks' threads move freely, as one process's do
    printf '%s\n' mpirun -np "$ranks" --oversubscribe --bind-to none "$swiftsph" "${args[@]}"
  fi
}

for rep in $(seq 1 "$reps"); do
  for scene in sedov plummer; do
    for config in 1x2 2x1 2x2; do
      dir="$runs/$scene-$config-r$rep"
      mkdir -p "$dir"
      mapfile -t cmd < <(command_of "$scene" "$config")
      say "rep $rep, $scene $config: ${cmd[*]}"
      (cd "$dir" && "$PYTHON" "$HERE/hydro/timed_run.py" result.txt run.log "${cmd[@]}") ||
        die "the run in $dir failed (see its run.log)"
      "$PYTHON" "$HERE/mpi/run_metrics.py" "$dir" |
        while read -r metric value; do echo "$scene,$config,$rep,$metric,$value" >>"$csv"; done
    done
  done
done

{
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "command: benchmarks/run-mpi.sh $([[ $quick -eq 1 ]] && echo --quick) --reps $reps"
  echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
  echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "swiftsph: $("$swiftsph" --version)"
  echo "mpi: $(mpirun --version | head -1)"
  echo "scenes: ${SEDOV[*]}; ${PLUMMER[*]}; task dumps every $dump steps"
} >"$out/mpi-meta.txt"
"$PYTHON" "$HERE/mpi/report.py" "$csv" "$out/mpi-meta.txt" >"$out/mpi.md"
cat "$out/mpi.md"
