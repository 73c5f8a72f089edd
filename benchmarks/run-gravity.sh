#!/usr/bin/env bash
# benchmarks/run-gravity.sh - the gravity benchmark: swiftsph's FMM (and
# optionally SWIFT's, in the same run, on the same IC file) swept over
# Gravity:MAC (geometric at several theta_cr, adaptive at several
# epsilon_fmm), on the Plummer sphere (64,000 particles, open box) and the
# clustered box (periodic, PM mesh), every particle active on every step.
# Per setting: the wall time per step (timesteps.txt) against the force
# error of the checked particles (--gravity-force-checks, and SWIFT's
# force-check build), the Pareto front per scene and the direct-summation
# time beside it.  benchmarks/gravity/plan.py has the settings,
# benchmarks/gravity/sweep.py how each run is made and measured.
# Writes gravity.csv, gravity.md and gravity-SCENE.png into --out; the full
# sweep (unless --no-report) also docs/results/gravity.md,
# docs/results/gravity.csv and docs/results/gravity/*.png.  benchmarks/README.md,
# section "Gravity", describes the benchmark.
#
# Usage: benchmarks/run-gravity.sh [--quick] [--swift PATH [--swift-checks PATH]]
#                                  [--threads "1 2"] [--scenes A,B] [--reps N]
#                                  [--no-report] [--out DIR] [--swiftsph PROGRAM]
#   --quick            smaller scenes, two settings, steps 1-2, 1 repetition
#                      (a smoke test; never written to docs/results)
#   --swift PATH       also run this SWIFT binary (built without force
#                      checks: its times), interleaved with swiftsph
#   --swift-checks P   SWIFT built with --enable-gravity-force-checks=64
#                      (its force errors; one untimed run per setting)
#   --threads "1 2"    thread counts of the timed runs (default "1 2")
#   --scenes A,B       plummer,clustered-box (default both)
#   --reps N           repetitions of the timed runs (default 2, quick 1)
#   --no-report        do not write docs/results/
#   --out DIR          default benchmarks/results; runs go to DIR/gravity-runs
#   --swiftsph PROG    use this swiftsph instead of building build/ with
#                      scripts/setup
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
die() { printf 'run-gravity: error: %s\n' "$*" >&2; exit 1; }

sweep_args=() swiftsph="" swift="" swift_checks="" threads="1 2" report=1 quick=0
out="$ROOT/benchmarks/results"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; report=0; sweep_args+=(--quick); shift ;;
    --no-report) report=0; shift ;;
    --swift) [[ $# -ge 2 ]] || die "--swift needs a program"; swift="$2"; shift 2 ;;
    --swift-checks) [[ $# -ge 2 ]] || die "--swift-checks needs a program"; swift_checks="$2"; shift 2 ;;
    --threads) [[ $# -ge 2 ]] || die "--threads needs a list"; threads="$2"; shift 2 ;;
    --scenes|--reps) [[ $# -ge 2 ]] || die "$1 needs a value"; sweep_args+=("$1" "$2"); shift 2 ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out="$2"; shift 2 ;;
    --swiftsph) [[ $# -ge 2 ]] || die "--swiftsph needs a program"; swiftsph="$2"; shift 2 ;;
    -h|--help) sed -n '2,34s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done
[[ "$threads" =~ ^[[:space:]]*[1-9][0-9]*([[:space:]]+[1-9][0-9]*)*[[:space:]]*$ ]] ||
  die "--threads needs positive integers, e.g. \"1 2\", not '$threads'"
[[ -z "$swift_checks" || -n "$swift" ]] || die "--swift-checks needs --swift"
absolute() { # the absolute path of an executable, or die
  [[ -x "$1" && ! -d "$1" ]] || die "$1 is not an executable"
  printf '%s\n' "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
}
if [[ -n "$swift" ]]; then swift="$(absolute "$swift")"; sweep_args+=(--swift "$swift"); fi
if [[ -n "$swift_checks" ]]; then
  swift_checks="$(absolute "$swift_checks")"; sweep_args+=(--swift-checks "$swift_checks")
fi

mkdir -p "$out" || die "cannot create '$out'"
out="$(cd "$out" && pwd)"
swiftsph="$(bash "$ROOT/benchmarks/swiftsph-program" "$swiftsph")" || die "no swiftsph to run"
PYTHON="$(bash "$ROOT/swiftsph/tools/find_python")" || die "no Python with numpy, h5py and matplotlib (see above)"

"$PYTHON" "$ROOT/benchmarks/gravity/sweep.py" --swiftsph "$swiftsph" --out "$out" \
  --threads "$threads" ${sweep_args[@]+"${sweep_args[@]}"}

cpu="$(sed -n 's/^model name[[:space:]]*: //p;T;q' /proc/cpuinfo 2>/dev/null)"
machine="$(nproc) CPUs${cpu:+ ($cpu)}, $(uname -sr)"
command="benchmarks/run-gravity.sh"
[[ $quick -eq 0 ]] || command+=" --quick"
[[ -z "$swift" ]] || command+=" --swift SWIFT"
[[ -z "$swift_checks" ]] || command+=" --swift-checks SWIFT_CHECKS"
command+=" --threads \"$threads\""
for ((i = 0; i < ${#sweep_args[@]}; i++)); do
  case "${sweep_args[i]}" in --scenes|--reps) command+=" ${sweep_args[i]} ${sweep_args[i + 1]}" ;; esac
done
report() {
  "$PYTHON" "$ROOT/benchmarks/gravity/report.py" "$out/gravity.csv" --meta "$out/gravity-meta.json" \
    --command "$command" --machine "$machine" "$@"
}
report --md "$out/gravity.md" --png-dir "$out"

# The scaling model: each scene's step graph at the default settings (all
# particles active), with its tasks' measured costs, replayed on 1 ... 1024
# simulated cores by the scheduler suite's simulator, which names what bounds
# the speed-up (work, critical path or conflicts between tasks).
simulate="$ROOT/build/benchmarks/scheduler/simulate"
scaling="$out/gravity-scaling.md"
{
  printf '\n## Scaling model\n\nEach scene'"'"'s step 2 graph at the default settings, all particles\n'
  printf 'active, replayed on simulated cores by `build/benchmarks/scheduler/simulate`\n'
  printf '(the scheduler suite'"'"'s model, benchmarks/README.md):\n'
} > "$scaling"
for scene in plummer clustered-box; do
  dir="$out/gravity-runs/scaling-$scene"
  rm -rf "$dir" && mkdir -p "$dir"
  dt_max=1e-4; [[ $scene == plummer ]] || dt_max=1e-5
  resolution=40; [[ $scene == plummer ]] || resolution=32
  (cd "$dir" && "$swiftsph" --scene "$scene" -P "Scene:resolution:$resolution" \
     -P "TimeIntegration:dt_max:$dt_max" -t 2 -n 3 -y 2 > run.log 2>&1) ||
    die "the scaling-model run of $scene failed (see $dir/run.log)"
  "$simulate" --case "gravity_$scene" "$dir/task_graph-step2.txt" > "$dir/simulate.csv" 2> "$dir/simulate.txt" ||
    die "simulating $scene failed"
  { printf '\n### %s\n\n```text\n' "$scene"; grep '^#' "$dir/simulate.txt" | sed 's/^# \{0,1\}//'; printf '```\n'; } >> "$scaling"
done
cat "$scaling" >> "$out/gravity.md"
if [[ $report -eq 1 ]]; then
  report --md "$ROOT/docs/results/gravity.md" --png-dir "$ROOT/docs/results/gravity" >/dev/null
  cat "$scaling" "$ROOT/docs/results/gravity-scene-runs.md" >> "$ROOT/docs/results/gravity.md"
  cp "$out/gravity.csv" "$ROOT/docs/results/gravity.csv"
  printf 'run-gravity: wrote docs/results/gravity.md, docs/results/gravity.csv and docs/results/gravity/\n' >&2
fi
printf 'run-gravity: wrote %s/gravity.csv, gravity.md and gravity-*.png; the runs are in %s/gravity-runs/\n' "$out" "$out" >&2
