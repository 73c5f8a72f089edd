#!/usr/bin/env bash
# benchmarks/run-accuracy.sh - swiftsph's speed-against-error sweep: every
# scene of the accuracy suite at several resolutions with several schemes
# (kernels, neighbour numbers, viscosity and conduction settings; see
# benchmarks/accuracy/plan.py), each run timed and measured against its
# reference solution by swiftsph/analysis/.  Writes accuracy.csv, one Pareto
# plot per scene (accuracy-SCENE.png: wall time against error) and
# accuracy.md (Pareto fronts, convergence orders, targets, stability) into
# --out, and (the full sweep, unless --no-report) docs/results/accuracy.md
# with its plots in docs/results/accuracy/.  The runs go to
# DIR/accuracy-runs/ and are reused by a later sweep with the same options
# (--fresh runs them again).  benchmarks/README.md,
# section "Accuracy", describes the sweep.
#
# Usage: benchmarks/run-accuracy.sh [--quick] [--scenes A,B] [--schemes A,B]
#                                   [--threads N] [--fresh] [--no-report]
#                                   [--out DIR] [--swiftsph PROGRAM]
#   --quick          one small, short run per scene (under a minute)
#   --scenes A,B     run only these scenes (the CSV keeps the others' results)
#   --schemes A,B    run only these schemes
#   --threads N      threads per run (default 2)
#   --fresh          rerun runs that already have results
#   --no-report      do not rewrite docs/results/accuracy.md
#   --out DIR        default benchmarks/results
#   --swiftsph PROG  use this swiftsph instead of building build/ with
#                    scripts/setup
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
die() { printf 'run-accuracy: error: %s\n' "$*" >&2; exit 1; }

sweep_args=() swiftsph="" out="$ROOT/benchmarks/results" report=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) sweep_args+=("$1"); report=0; shift ;;
    --fresh) sweep_args+=("$1"); shift ;;
    --no-report) report=0; shift ;;
    --scenes|--schemes|--threads)
      [[ $# -ge 2 ]] || die "$1 needs a value"; sweep_args+=("$1" "$2"); shift 2 ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out="$2"; shift 2 ;;
    --swiftsph) [[ $# -ge 2 ]] || die "--swiftsph needs a program"; swiftsph="$2"; shift 2 ;;
    -h|--help) sed -n '2,27s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done

mkdir -p "$out" || die "cannot create '$out'"
out="$(cd "$out" && pwd)"
swiftsph="$(bash "$ROOT/benchmarks/swiftsph-program" "$swiftsph")" || die "no swiftsph to run"
PYTHON="$(bash "$ROOT/swiftsph/tools/find_python")" || die "no Python with numpy and h5py (see above)"

"$PYTHON" "$ROOT/benchmarks/accuracy/sweep.py" --swiftsph "$swiftsph" --out "$out" \
  ${sweep_args[@]+"${sweep_args[@]}"}
machine="$(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(date -u +%Y-%m-%d)"
command="benchmarks/run-accuracy.sh${sweep_args[*]:+ ${sweep_args[*]}}"
"$PYTHON" "$ROOT/benchmarks/accuracy/report.py" "$out/accuracy.csv" --md "$out/accuracy.md" \
  --command "$command" --machine "$machine"
if [[ $report -eq 1 ]]; then
  "$PYTHON" "$ROOT/benchmarks/accuracy/report.py" "$out/accuracy.csv" \
    --md "$ROOT/docs/results/accuracy.md" --png-dir "$ROOT/docs/results/accuracy" \
    --command "$command" --machine "$machine"
  cp "$out/accuracy.csv" "$ROOT/docs/results/accuracy/accuracy.csv"
fi
