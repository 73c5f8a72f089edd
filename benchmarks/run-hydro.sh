#!/usr/bin/env bash
# benchmarks/run-hydro.sh - the hydro benchmark of swiftsph: the Sedov blast
# (--scene sedov) at 1 and 2 threads, interleaved (t1, t2, t1, t2, ...) so
# that the machine's noise affects both alike, each run in its own process.
#
# Fixed-steps mode (the default): 64^3 particles for --steps steps (100), no
# snapshots.  Per run it reports the wall time per step (the run's wall time
# as swiftsph prints it at the end, over the steps), particle updates per
# second per core (the sum of timesteps.txt's Updates column / that wall
# time / threads), the same over the steps on which every particle was
# active (timed by their Wall-clock column), and the share
# of each task type in the step --steps/2 (its task dump, through
# swiftsph/tools/plot_tasks.py).  --swift-config instead runs SWIFT's
# SedovBlast_3D configuration (64^3, to t_end = 0.05, snapshots and
# statistics as the scene sets them) and sets the wall time beside SWIFT's
# own on this machine.  Writes hydro.csv (one row per measurement:
# config,resolution,threads,rep,metric,value) and hydro.md (tables of the
# medians) into --out, and prints the tables.  benchmarks/README.md, section
# "Hydro", describes the measurements.
#
# Usage: benchmarks/run-hydro.sh [--quick] [--steps N] [--swift-config]
#                                [--reps N] [--out DIR] [--swiftsph PROGRAM]
#   --quick          32^3 and 20 steps (with --swift-config: 32^3 to t_end;
#                    no comparison with SWIFT then), 2 repetitions
#   --steps N        steps per run in fixed-steps mode (default 100)
#   --swift-config   the SedovBlast_3D comparison (default 1 repetition)
#   --reps N         repetitions of each thread count (default 3)
#   --out DIR        default benchmarks/results; the runs go to DIR/hydro-runs
#   --swiftsph PROG  use this swiftsph instead of building build/ with
#                    scripts/setup
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
die() { printf 'run-hydro: error: %s\n' "$*" >&2; exit 1; }
say() { printf 'run-hydro: %s\n' "$*" >&2; }

THREADS=(1 2)
# SWIFT's SedovBlast_3D, 64^3, on this project's machine (the issue's
# figures): wall seconds at 1 and 2 threads, and its number of steps.
SWIFT_SECONDS=([1]=110 [2]=51)
SWIFT_STEPS=556
SWIFT_CONFIG=(-P SPH:viscosity_switch:constant -P SPH:viscosity_alpha:0.8
              -P SPH:diffusion_alpha:0 -P SPH:kernel:cubic_spline
              -P SPH:resolution_eta:1.2348 -P SPH:CFL_condition:0.1
              -P TimeIntegration:limiter:1)

quick=0 swift=0 steps="" reps="" swiftsph=""
out="$ROOT/benchmarks/results"
number() { [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "$1 needs a positive integer, not '$2'"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --swift-config) swift=1; shift ;;
    --steps) [[ $# -ge 2 ]] || die "--steps needs a number"; number "$1" "$2"; steps="$2"; shift 2 ;;
    --reps) [[ $# -ge 2 ]] || die "--reps needs a number"; number "$1" "$2"; reps="$2"; shift 2 ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out="$2"; shift 2 ;;
    --swiftsph) [[ $# -ge 2 ]] || die "--swiftsph needs a program"; swiftsph="$2"; shift 2 ;;
    -h|--help) sed -n '2,31s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done
[[ $swift -eq 0 || -z "$steps" ]] || die "--steps and --swift-config exclude each other (that run goes to t_end)"

resolution=64 default_steps=100 default_reps=3 config=fixed-steps
if [[ $quick -eq 1 ]]; then resolution=32 default_steps=20 default_reps=2; fi
if [[ $swift -eq 1 ]]; then default_reps=1 config=swift-config; fi
steps="${steps:-$default_steps}"
reps="${reps:-$default_reps}"
dump_step=$((swift == 1 ? 100 : (steps / 2 > 0 ? steps / 2 : 1)))

mkdir -p "$out" || die "cannot create '$out'"
out="$(cd "$out" && pwd)"
swiftsph="$(bash "$ROOT/benchmarks/swiftsph-program" "$swiftsph")" || die "no swiftsph to run"
PYTHON="$(bash "$ROOT/swiftsph/tools/find_python")" || die "no Python for the task tables (see above)"
PLOT_TASKS="$ROOT/swiftsph/tools/plot_tasks.py"

# The arguments of one run of this configuration.
run_args() {
  local threads="$1"
  local args=(--scene sedov -P "Scene:resolution:$resolution" --threads "$threads"
              --task-dumps "$dump_step")
  if [[ $swift -eq 1 ]]; then
    args+=("${SWIFT_CONFIG[@]}")
  else
    # No snapshot: the measurement is the steps, not the HDF5 writer.
    args+=(--steps "$steps" -P Snapshots:time_first:1e30)
  fi
  printf '%s\n' "${args[@]}"
}

# csv_row THREADS REP METRIC VALUE
csv_row() { printf '%s,%s,%s,%s,%s,%s\n' "$config" "$resolution" "$1" "$2" "$3" "$4" >>"$tmp_csv"; }

# The rows computed from one run's timesteps.txt and log (see the header).
step_metrics() {
  local dir="$1" threads="$2" particles wall
  particles="$(sed -n 's/^\[swiftsph\] \([0-9]*\) gas particles.*/\1/p' "$dir/run.log")"
  wall="$(sed -n 's/^\[swiftsph\] [0-9]* steps, \([0-9.]*\) s wall-clock/\1/p' "$dir/run.log")"
  [[ -n "$particles" && -n "$wall" ]] || die "$dir/run.log lacks the particle count or the wall time"
  awk -v n="$particles" -v wall="$wall" -v t="$threads" '
    !/^#/ { steps++; upd += $8; ms += $11; if ($8 == n) { full++; fupd += $8; fms += $11 } }
    END {
      printf "wall_s %.6f\nsteps_wall_s %.6f\nsteps %d\n", wall, ms / 1e3, steps
      printf "wall_per_step_ms %.6f\nupdates %d\n", 1e3 * wall / steps, upd
      printf "updates_per_s_per_core %.1f\nfull_steps %d\n", upd / wall / t, full
      if (full > 0) printf "full_updates_per_s_per_core %.1f\n", fupd / (fms / 1e3) / t
    }' "$dir/timesteps.txt"
}

# The share of each task type in the dumped step (plot_tasks.py's table).
task_metrics() {
  local dir="$1" rep="$2" threads="$3" dump="$1/task_dump-step$dump_step.dat"
  [[ -f "$dump" ]] || { say "no task dump of step $dump_step in $dir"; return 0; }
  # The timeline of the first repetition goes beside the report.
  local plot=(--no-plot)
  if [[ $rep -eq 1 ]]; then plot=(--out "$out/hydro_tasks_${config}_t$threads.png"); fi
  "$PYTHON" "$PLOT_TASKS" "$dump" --csv "$dir/task_table.csv" "${plot[@]}" >"$dir/task_table.txt"
  awk -F, 'NR > 1 { printf "share_%s %s\n", $1, $4 }' "$dir/task_table.csv"
}

# measure REP THREADS: one run, its rows appended to the CSV.
measure() {
  local rep="$1" threads="$2" dir="$out/hydro-runs/$config-t$2-r$1"
  local args
  mapfile -t args < <(run_args "$threads")
  rm -rf "$dir"
  mkdir -p "$dir"
  say "rep $rep, $threads thread(s): swiftsph ${args[*]}"
  local start end
  start="$(date +%s.%N)"
  (cd "$dir" && "$swiftsph" "${args[@]}") >"$dir/run.log" ||
    die "swiftsph failed (exit status $?): see $dir/run.log"
  end="$(date +%s.%N)"
  rm -f "$dir"/*.hdf5 # 20 MB each at 64^3; the measurement is kept, not them
  csv_row "$threads" "$rep" process_s "$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')"
  { step_metrics "$dir" "$threads"; task_metrics "$dir" "$rep" "$threads"; } |
    while read -r metric value; do csv_row "$threads" "$rep" "$metric" "$value"; done
  tail -n 1 "$dir/run.log" >&2
}

csv="$out/hydro.csv"
tmp_csv="$csv.tmp"
echo "config,resolution,threads,rep,metric,value" >"$tmp_csv"
for ((rep = 1; rep <= reps; rep++)); do
  for threads in "${THREADS[@]}"; do measure "$rep" "$threads"; done
done
mv "$tmp_csv" "$csv"

# The report: medians (and ranges) over the repetitions, as markdown.
reference=""
if [[ $swift -eq 1 && $resolution -eq 64 ]]; then
  reference="1:${SWIFT_SECONDS[1]},2:${SWIFT_SECONDS[2]},steps:$SWIFT_STEPS"
fi
cpu="$(sed -n 's/^model name[[:space:]]*: //p;T;q' /proc/cpuinfo 2>/dev/null)"
machine="$(nproc) CPUs${cpu:+ ($cpu)}, $(uname -sr)"
command_line="benchmarks/run-hydro.sh"
if [[ $quick -eq 1 ]]; then command_line+=" --quick"; fi
if [[ $swift -eq 1 ]]; then command_line+=" --swift-config"; else command_line+=" --steps $steps"; fi
command_line+=" --reps $reps"
"$PYTHON" - "$csv" "$out/hydro.md" "$reference" "$machine" "$command_line" "$dump_step" <<'EOF'
"""Turns hydro.csv into the markdown tables of hydro.md (and stdout)."""
import csv
import datetime
import statistics
import sys

csv_path, md_path, reference, machine, command, dump_step = sys.argv[1:7]
rows = list(csv.DictReader(open(csv_path)))
threads = sorted({int(r["threads"]) for r in rows})
config, resolution = rows[0]["config"], rows[0]["resolution"]


def values(metric, t):
    return [float(r["value"]) for r in rows
            if r["metric"] == metric and int(r["threads"]) == t]


def cell(metric, t, fmt):
    v = values(metric, t)
    if not v:
        return "-"
    text = format(statistics.median(v), fmt)
    if len(v) > 1:
        text += f" ({format(min(v), fmt)} – {format(max(v), fmt)})"
    return text


def table(header, lines):
    out = ["| " + " | ".join(header) + " |",
           "|" + "---|" * len(header)]
    out += ["| " + " | ".join(line) + " |" for line in lines]
    return out


METRICS = [("wall time of the run [s]", "wall_s", ".2f"),
           ("… of which inside the steps [s]", "steps_wall_s", ".2f"),
           ("steps", "steps", ".0f"),
           ("wall time per step [ms]", "wall_per_step_ms", ".2f"),
           ("particle updates / s / core", "updates_per_s_per_core", ".3g"),
           ("steps with every particle active", "full_steps", ".0f"),
           ("… their particle updates / s / core",
            "full_updates_per_s_per_core", ".3g"),
           ("process time, set-up included [s]", "process_s", ".2f")]
head = [f"{t} thread{'s' if t > 1 else ''}" for t in threads]
md = [f"# swiftsph hydro benchmark: Sedov blast, {resolution}^3, {config}", "",
      f"Measured {datetime.date.today()} with `{command}` on {machine}.",
      "Medians over the repetitions, range in brackets.", ""]
md += table(["metric"] + head,
            [[name] + [cell(m, t, f) for t in threads] for name, m, f in METRICS])
# In plot_tasks.py's order: the step's task types, then "all" and "idle".
shares = list(dict.fromkeys(r["metric"][6:] for r in rows
                            if r["metric"].startswith("share_")))
if shares:
    md += ["", f"Share of the threads' time in step {dump_step}, per task type:", ""]
    md += table(["task type"] + head,
                [[n] + [cell("share_" + n, t, ".1%") for t in threads] for n in shares])
if reference:
    ref = dict(item.split(":") for item in reference.split(","))
    md += ["", f"Against SWIFT's SedovBlast_3D on this machine "
               f"({ref['steps']} steps):", ""]
    lines = []
    for t in threads:
        ours = statistics.median(values("wall_s", t))
        swift = float(ref[str(t)])
        lines.append([str(t), f"{ours:.1f}", f"{swift:.0f}", f"{ours / swift:.2f}",
                      cell("steps", t, ".0f")])
    md += table(["threads", "swiftsph [s]", "SWIFT [s]", "ratio", "swiftsph steps"],
                lines)
text = "\n".join(md) + "\n"
open(md_path, "w").write(text)
print(text, end="")
EOF
say "wrote $csv and $out/hydro.md; the runs are in $out/hydro-runs/"
