#!/usr/bin/env bash
# benchmarks/run-hydro.sh - the hydro benchmark of swiftsph: the Sedov blast
# at 1 and 2 threads, each run a process of its own, the thread counts (and,
# with --swift, the two codes) interleaved so that the machine's noise
# affects all alike.
#
# Fixed-steps mode (the default): swiftsph alone, --scene sedov at 64^3 for
# --steps steps (100), no snapshots, repetitions t1, t2, t1, t2, ...
#
# --swift-config: SWIFT's SedovBlast_3D set-up, measured from files.  The
# script writes ONE IC file, ics.hdf5 (swiftsph --scene sedov --write-ics
# with Scene:arrangement lattice: 64^3 on a lattice perturbed by +-2.5% of
# its spacing, rho 1, P 1e-6, E = 1 on the 15 particles nearest the
# centre), and ONE parameter file, sedov.yml (SWIFT's example's time span,
# outputs and SPH values: SHARED below), and runs swiftsph --hydro on them
# in SWIFT's scheme (SWIFT_CONFIG below) to t_end = 0.05.  --swift PATH
# (implies --swift-config) also runs that SWIFT binary, `--hydro --limiter`,
# on the same two files: for each thread count swiftsph then SWIFT on odd
# repetitions, SWIFT then swiftsph on even ones (A B B A with the default 2
# repetitions).  Each run's last snapshot (t_end) goes through
# swiftsph/analysis/sedov.py: the peak of the binned density and its
# radius, the same analysis for both codes.
#
# Per run (benchmarks/README.md, "Hydro", defines each metric): the process
# wall time and peak memory (hydro/timed_run.py), steps, updates/s/core from
# timesteps.txt (the same columns in both codes), swiftsph's own wall time
# and task shares of one step.  Writes hydro.csv (one row per measurement:
# config,code,resolution,threads,rep,metric,value), hydro-meta.txt (date,
# command, machine, load, programs) and hydro.md (hydro/report.py: the
# tables) into --out, and prints hydro.md.
#
# Usage: benchmarks/run-hydro.sh [--quick] [--steps N] [--swift-config]
#                                [--swift PATH] [--reps N] [--out DIR]
#                                [--swiftsph PROGRAM]
#   --quick          32^3 (fixed steps: 20 of them), 2 repetitions; for
#                    trying the script, not for results
#   --steps N        steps per run in fixed-steps mode (default 100)
#   --swift-config   SWIFT's SedovBlast_3D set-up from one IC file, to t_end
#                    (default 2 repetitions)
#   --swift PATH     also run this SWIFT (built --with-hydro=minimal) on it
#   --reps N         repetitions of each thread count (default 3, 2 above)
#   --out DIR        default benchmarks/results; the runs go to DIR/hydro-runs
#   --swiftsph PROG  use this swiftsph instead of building build/ with
#                    scripts/setup
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
die() { printf 'run-hydro: error: %s\n' "$*" >&2; exit 1; }
say() { printf 'run-hydro: %s\n' "$*" >&2; }

THREADS=(1 2)
ETA=1.2348 CFL=0.1 ALPHA=0.8 T_END=0.05
# SWIFT's examples/HydroTests/SedovBlast_3D/sedov.yml, as Section:key:value:
# the keys both codes read alike, written into the one sedov.yml.  Not
# taken from it: snapshot compression (off in both codes) and
# smoothing_length_scaling (3.33 there for its glass's h; the IC file here
# holds h = eta times the spacing).  Restarts:enable 0 keeps SWIFT from
# writing restart files; swiftsph ignores that section.
SHARED=(InternalUnitSystem:UnitMass_in_cgs:1 InternalUnitSystem:UnitLength_in_cgs:1
        InternalUnitSystem:UnitVelocity_in_cgs:1 InternalUnitSystem:UnitCurrent_in_cgs:1
        InternalUnitSystem:UnitTemp_in_cgs:1
        TimeIntegration:time_begin:0 TimeIntegration:time_end:$T_END
        TimeIntegration:dt_min:1e-9 TimeIntegration:dt_max:1e-2
        Snapshots:basename:sedov Snapshots:time_first:0 Snapshots:delta_time:1e-2
        Statistics:delta_time:1e-3
        SPH:resolution_eta:$ETA SPH:CFL_condition:$CFL SPH:viscosity_alpha:$ALPHA
        Restarts:enable:0 InitialConditions:periodic:1)
# SWIFT's scheme as swiftsph's parameters: what its minimal SPH fixes at
# build time (constant alpha with the Balsara switch, no conduction, the
# cubic spline, no velocity reconstruction in the viscosity, the limiter)
# and the example's values (also in sedov.yml, the same variables).
SWIFT_CONFIG=(-P SPH:viscosity_switch:constant -P SPH:viscosity_alpha:$ALPHA
              -P SPH:diffusion_alpha:0 -P SPH:kernel:cubic_spline
              -P SPH:viscosity_reconstruction:0 -P SPH:resolution_eta:$ETA
              -P SPH:CFL_condition:$CFL -P TimeIntegration:limiter:1)

quick=0 swift_config=0 steps="" reps="" swiftsph="" swift=""
out="$ROOT/benchmarks/results"
number() { [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "$1 needs a positive integer, not '$2'"; }
command_line="benchmarks/run-hydro.sh $*"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --swift-config) swift_config=1; shift ;;
    --swift) [[ $# -ge 2 ]] || die "--swift needs a SWIFT program"; swift="$2"; swift_config=1; shift 2 ;;
    --steps) [[ $# -ge 2 ]] || die "--steps needs a number"; number "$1" "$2"; steps="$2"; shift 2 ;;
    --reps) [[ $# -ge 2 ]] || die "--reps needs a number"; number "$1" "$2"; reps="$2"; shift 2 ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out="$2"; shift 2 ;;
    --swiftsph) [[ $# -ge 2 ]] || die "--swiftsph needs a program"; swiftsph="$2"; shift 2 ;;
    -h|--help) sed -n '2,45s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done
[[ $swift_config -eq 0 || -z "$steps" ]] || die "--steps and --swift-config/--swift exclude each other (those runs go to t_end)"
if [[ -n "$swift" ]]; then
  [[ -x "$swift" && ! -d "$swift" ]] || die "--swift: '$swift' is not an executable"
  swift="$(cd "$(dirname "$swift")" && pwd)/$(basename "$swift")"
fi

resolution=64 default_steps=100 default_reps=3 config=fixed-steps
if [[ $quick -eq 1 ]]; then resolution=32 default_steps=20 default_reps=2; fi
if [[ $swift_config -eq 1 ]]; then default_reps=2 config=swift-config; fi
steps="${steps:-$default_steps}"
reps="${reps:-$default_reps}"
dump_step=$((swift_config == 1 ? 100 : (steps / 2 > 0 ? steps / 2 : 1)))
particles=$((resolution * resolution * resolution))

mkdir -p "$out/hydro-runs" || die "cannot create '$out/hydro-runs'"
out="$(cd "$out" && pwd)"
runs="$out/hydro-runs"
swiftsph="$(bash "$ROOT/benchmarks/swiftsph-program" "$swiftsph")" || die "no swiftsph to run"
PYTHON="$(bash "$ROOT/swiftsph/tools/find_python")" || die "no Python for the analysis (see above)"

# sedov.yml from SHARED, one section after another, the IC file's path added
# to the last section (InitialConditions).
write_parameters() {
  local entry section key last="" ics="$1"
  for entry in "${SHARED[@]}" "InitialConditions:file_name:$ics"; do
    section="${entry%%:*}" key="${entry#*:}"
    if [[ "$section" != "$last" ]]; then printf '%s:\n' "$section"; last="$section"; fi
    printf '  %s: %s\n' "${key%%:*}" "${key#*:}"
  done
}

# The command of one run: run_command CODE THREADS, one word a line.
run_command() {
  local code="$1" threads="$2"
  if [[ $code == swift ]]; then
    printf '%s\n' "$swift" --hydro --limiter "--threads=$threads" "$runs/sedov.yml"
  elif [[ $swift_config -eq 1 ]]; then
    printf '%s\n' "$swiftsph" --hydro "$runs/sedov.yml" "${SWIFT_CONFIG[@]}" \
      --threads "$threads" --task-dumps "$dump_step"
  else
    # No snapshot: the measurement is the steps, not the HDF5 writer.
    printf '%s\n' "$swiftsph" --scene sedov -P "Scene:resolution:$resolution" \
      --threads "$threads" --task-dumps "$dump_step" --steps "$steps" \
      -P Snapshots:time_first:1e30
  fi
}

# csv_row CODE THREADS REP: appends the "metric value" lines of stdin.
csv_row() {
  local metric value
  while read -r metric value; do
    printf '%s,%s,%s,%s,%s,%s,%s\n' "$config" "$1" "$resolution" "$2" "$3" "$metric" "$value" >>"$tmp_csv"
  done
}

# The steps of one run, from timesteps.txt ($8 Updates, $13 Wall-clock
# time [ms]: the same columns in SWIFT and swiftsph, docs/swiftsph/usage.md).
step_metrics() {
  local dir="$1" threads="$2"
  awk -v n="$particles" -v t="$threads" '
    !/^#/ && NF { steps++; upd += $8; ms += $13; if ($8 == n) { full++; fupd += $8; fms += $13 } }
    END {
      printf "steps_wall_s %.6f\nsteps %d\nupdates %d\n", ms / 1e3, steps, upd
      printf "updates_per_s_per_core %.1f\nfull_steps %d\n", upd / (ms / 1e3) / t, full
      if (full > 0) printf "full_updates_per_s_per_core %.1f\n", fupd / (fms / 1e3) / t
    }' "$dir/timesteps.txt"
}

# swiftsph's own wall time (its last line) and the share of each task type
# in the dumped step (plot_tasks.py's table).
swiftsph_metrics() {
  local dir="$1" rep="$2" threads="$3" wall dump="$1/task_dump-step$dump_step.dat"
  wall="$(sed -n 's/^\[swiftsph\] [0-9]* steps, \([0-9.]*\) s wall-clock/\1/p' "$dir/run.log")"
  [[ -n "$wall" ]] || die "$dir/run.log lacks swiftsph's wall time"
  printf 'wall_s %s\n' "$wall"
  [[ -f "$dump" ]] || { say "no task dump of step $dump_step in $dir"; return 0; }
  # The timeline of the first repetition goes beside the report.
  local plot=(--no-plot)
  if [[ $rep -eq 1 ]]; then plot=(--out "$out/hydro_tasks_${config}_t$threads.png"); fi
  "$PYTHON" "$ROOT/swiftsph/tools/plot_tasks.py" "$dump" --csv "$dir/task_table.csv" \
    "${plot[@]}" >"$dir/task_table.txt"
  awk -F, 'NR > 1 { printf "share_%s %s\n", $1, $4 }' "$dir/task_table.csv"
}

# The Sedov analysis of the run's last snapshot, which must be at t_end.
sedov_metrics() {
  local dir="$1" last
  last="$(find "$dir" -maxdepth 1 -name 'sedov_[0-9]*.hdf5' | sort | tail -n 1)"
  [[ -n "$last" ]] || die "no snapshot in $dir"
  "$PYTHON" "$ROOT/swiftsph/analysis/sedov.py" "$last" --stats "$dir/statistics.txt" \
    --out "$dir/sedov.png" >"$dir/sedov.txt" || die "sedov.py failed on $last"
  awk -F= -v t_end="$T_END" '
    $1 == "time" && ($2 - t_end > 1e-9 || t_end - $2 > 1e-9) {
      printf "the last snapshot is at t = %s, not t_end\n", $2 > "/dev/stderr"; exit 1 }
    $1 ~ /^(peak_radius|peak_radius_rel_error|peak_density|L1_rho_binned|energy_error)$/ {
      print $1, $2 }' "$dir/sedov.txt" || die "$last: see $dir/sedov.txt"
}

# measure CODE REP THREADS: one run, its rows appended to the CSV.
measure() {
  local code="$1" rep="$2" threads="$3" dir="$runs/$config-$1-t$3-r$2" cmd
  mapfile -t cmd < <(run_command "$code" "$threads")
  rm -rf "$dir"
  mkdir -p "$dir"
  say "$code, rep $rep, $threads thread(s): ${cmd[*]}"
  (cd "$dir" && "$PYTHON" "$HERE/hydro/timed_run.py" process.txt run.log "${cmd[@]}") ||
    die "$code failed (exit status $?): see $dir/run.log"
  {
    cat "$dir/process.txt"
    step_metrics "$dir" "$threads"
    if [[ $code == swiftsph ]]; then swiftsph_metrics "$dir" "$rep" "$threads"; fi
    if [[ $swift_config -eq 1 ]]; then sedov_metrics "$dir"; fi
  } | csv_row "$code" "$threads" "$rep"
  rm -f "$dir"/*.hdf5 # 20 MB each at 64^3; the measurement is kept, not them
  say "  $(tr '\n' ' ' <"$dir/process.txt")"
}

cpu_flag() { grep -qw "$1" /proc/cpuinfo && echo "$1 yes" || echo "$1 no"; }
meta="$out/hydro-meta.txt"
{
  echo "date $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "command $command_line"
  echo "cpu $(lscpu | sed -n 's/^Model name: *//p')"
  echo "cores $(nproc)"
  echo "flags $(cpu_flag avx2), $(cpu_flag avx512f)"
  echo "system $(. /etc/os-release && echo "$PRETTY_NAME"), $(uname -r)"
  echo "uptime_before $(uptime)"
  echo "swiftsph $swiftsph ($("$swiftsph" --version | head -n 1))"
  echo "swiftsph_config ${SWIFT_CONFIG[*]}"
  if [[ -n "$swift" ]]; then
    echo "swift $swift"
    "$swift" --help | sed -n 's/^ *\(Version\|Revision\|Config. options\|CFLAGS\) *: /swift_\1 /p' |
      sed 's/^swift_Config. options/swift_configure/'
  fi
} >"$meta"

if [[ $swift_config -eq 1 ]]; then
  say "writing the IC file $runs/ics.hdf5 and $runs/sedov.yml"
  "$swiftsph" --scene sedov -P "Scene:resolution:$resolution" -P Scene:arrangement:lattice \
    -P Scene:perturbation:0.025 "${SWIFT_CONFIG[@]}" --write-ics "$runs/ics.hdf5" >/dev/null ||
    die "swiftsph --write-ics failed"
  write_parameters "$runs/ics.hdf5" >"$runs/sedov.yml"
fi

csv="$out/hydro.csv"
tmp_csv="$csv.tmp"
echo "config,code,resolution,threads,rep,metric,value" >"$tmp_csv"
for ((rep = 1; rep <= reps; rep++)); do
  for threads in "${THREADS[@]}"; do
    if [[ -z "$swift" ]]; then
      measure swiftsph "$rep" "$threads"
    elif ((rep % 2 == 1)); then
      measure swiftsph "$rep" "$threads"; measure swift "$rep" "$threads"
    else
      measure swift "$rep" "$threads"; measure swiftsph "$rep" "$threads"
    fi
  done
done
mv "$tmp_csv" "$csv"
if [[ -n "$swift" ]]; then
  # The scheme SWIFT says it ran (its log of the first run).
  scheme="$(sed -n 's/.*hydro_props_print: Hydrodynamic scheme: //p;T;q' "$runs/$config-swift-t1-r1/run.log")"
  [[ "$scheme" == Minimal* ]] || say "warning: SWIFT ran '$scheme', not minimal SPH (configure --with-hydro=minimal)"
  echo "swift_scheme $scheme" >>"$meta"
fi
echo "uptime_after $(uptime)" >>"$meta"

"$PYTHON" "$HERE/hydro/report.py" "$csv" "$meta" "$out/hydro.md" "$dump_step"
say "wrote $csv, $meta and $out/hydro.md; the runs are in $runs/"
