#!/usr/bin/env bash
# benchmarks/run-scheduler.sh - the scheduler benchmark suite: libquicksched
# side by side with OpenMP tasks, oneTBB's flow graph and StarPU.
#
# Builds the tree (scripts/setup), then runs every case for every system in
# one run, interleaved (for each repetition, each case, each thread count:
# qsched, openmp, tbb, starpu in turn), so that the machine's noise affects
# all systems alike.  Each measurement is one process of that system's
# driver (benchmarks/scheduler/sched_bench_SYSTEM), so no system's threads
# disturb another's; each first verifies its graph in an untimed run
# (--check: every task once, in order, without conflicts), and a failure
# stops the suite.  Then it records task graphs with measured costs and
# replays them in the scaling simulator, and finally report.py turns the CSV
# into PNG plots, a table on stdout and docs/results/scheduler.md.
#
# Usage: benchmarks/run-scheduler.sh [--quick] [--out DIR] [--no-report]
#   --quick      fewer repetitions and smaller problems (under 2 minutes)
#   --out DIR    where scheduler.csv and the PNGs go (default benchmarks/results)
#   --no-report  do not rewrite docs/results/scheduler.md (smoke runs)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
die() { printf 'run-scheduler: error: %s\n' "$*" >&2; exit 1; }
say() { printf 'run-scheduler: %s\n' "$*" >&2; }

quick=0
report=1
out="$ROOT/benchmarks/results"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --no-report) report=0; shift ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out="$2"; shift 2 ;;
    -h|--help) sed -n '2,19s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done
mkdir -p "$out" || die "cannot create '$out'"
out="$(cd "$out" && pwd)"

bash "$ROOT/scripts/setup" >&2
BIN="$ROOT/build/benchmarks/scheduler"
EXAMPLES="$ROOT/build/libquicksched/examples"
# OpenBLAS's own threads would compete with every scheduler's inside the QR
# tasks (see libquicksched/examples/qr.c).
export OPENBLAS_NUM_THREADS=1 STARPU_SILENT=1

# A Python with numpy and matplotlib: Debian's, or the first python3 that has them.
find_python() {
  local p
  for p in /usr/bin/python3 python3; do
    if command -v "$p" >/dev/null && "$p" -c 'import numpy, matplotlib' 2>/dev/null; then
      command -v "$p"; return 0
    fi
  done
  return 1
}
PYTHON="$(find_python)" || die "no Python with numpy and matplotlib (apt-get install python3-numpy python3-matplotlib)"

systems=()
for s in qsched openmp tbb starpu; do
  if [[ -x "$BIN/sched_bench_$s" ]]; then
    systems+=("$s")
  else
    say "system $s: skipped (not built: its package was not found at configure time)"
  fi
done
[[ ${#systems[@]} -gt 0 ]] || die "no benchmark driver was built in $BIN"

if [[ $quick -eq 1 ]]; then
  reps=2; slow_reps=1; width=128; steps=80; qr_size=1024; bh_particles=100000
else
  reps=7; slow_reps=3; width=128; steps=800; qr_size=2048; bh_particles=1000000
fi
threads_list=(1 2)

csv="$out/scheduler.csv"
tmp_csv="$csv.tmp"
echo "system,case,threads,metric,value,rep,param" > "$tmp_csv"

# measure REP SYSTEM ARGS...: one driver run, verified; its rows get this
# repetition's number.
measure() {
  local rep="$1" system="$2"; shift 2
  "$BIN/sched_bench_$system" "$@" --reps 1 --check |
    awk -F, -v OFS=, -v rep="$rep" '{ $6 = rep; print }' >> "$tmp_csv" ||
    die "sched_bench_$system $* failed"
}

# example_time REP PROGRAM CASE RUNTIME THREADS ARGS...: the time= of one run
# of a QuickSched-paper example, as a row "RUNTIME,CASE,THREADS,seconds,...".
example_time() {
  local rep="$1" program="$2" case_name="$3" runtime="$4" threads="$5"; shift 5
  local line seconds
  line="$("$EXAMPLES/$program" --runtime "$runtime" --threads "$threads" "$@")" ||
    die "$program --runtime $runtime failed"
  seconds="$(printf '%s\n' "$line" | sed -n 's/.*time[= ]\([0-9.e+-]*\) *s.*/\1/p' | head -n 1)"
  [[ -n "$seconds" ]] || die "no time in the output of $program: $line"
  echo "$runtime,$case_name,$threads,seconds,$seconds,$rep," >> "$tmp_csv"
}

start=$SECONDS
overhead_cases=(trivial chain stencil_1d tree fft random_nearest)
for ((rep = 1; rep <= reps; rep++)); do
  say "repetition $rep of $reps ($((SECONDS - start)) s so far)"
  for case_name in "${overhead_cases[@]}"; do
    for threads in "${threads_list[@]}"; do
      for metric in build_run_ns_per_task rerun_ns_per_task; do
        for s in "${systems[@]}"; do
          measure "$rep" "$s" --case "$case_name" --threads "$threads" --metric "$metric" \
            --width "$width" --steps "$steps"
        done
      done
    done
  done
  for case_name in conflict_pairs conflict_tree; do
    for threads in "${threads_list[@]}"; do
      for s in "${systems[@]}"; do
        measure "$rep" "$s" --case "$case_name" --threads "$threads" --metric conflicts \
          --width "$width" --steps $((steps / 10))
      done
    done
  done
  # METG and the paper's cases take longer: fewer repetitions of them,
  # except for the paper's cases on the most threads, where their targets
  # are, which run every repetition, the two runtimes in turns that swap
  # places from one repetition to the next (a drift within a repetition
  # then favours neither).
  if [[ $rep -le $slow_reps ]]; then
    for s in "${systems[@]}"; do
      measure "$rep" "$s" --case stencil_1d --threads 2 --metric metg50_us
    done
  fi
  runtimes=(qsched openmp)
  if ((rep % 2 == 0)); then runtimes=(openmp qsched); fi
  for threads in "${threads_list[@]}"; do
    if ((rep > slow_reps && threads != threads_list[-1])); then continue; fi
    for runtime in "${runtimes[@]}"; do
      example_time "$rep" qr qr "$runtime" "$threads" --size "$qr_size" --tile 64
      example_time "$rep" barnes_hut barnes_hut "$runtime" "$threads" --particles "$bh_particles"
    done
  done
done

# The scaling model: graphs with measured task costs, replayed on 1..1024
# simulated cores.  The per-task overhead charged is the measured re-run
# cost of empty stencil_1d tasks on 2 threads.
graphs="$out/graphs"
mkdir -p "$graphs"
overhead_ns="$(awk -F, '$1=="qsched" && $2=="stencil_1d" && $3==2 && $4=="rerun_ns_per_task" {print $5}' "$tmp_csv" |
  sort -g | awk '{ v[NR] = $1 } END { printf "%d\n", (NR ? v[int((NR + 1) / 2)] : 100) + 0.5 }')"
# A wide stencil (1024 x 50 tasks of the compute kernel) so that the model
# has parallelism to spread over many cores.
"$BIN/sched_bench_qsched" --case stencil_1d --threads 2 --metric rerun_ns_per_task --reps 1 \
  --width 1024 --steps 50 --iterations 10000 --write-graph "$graphs/stencil_1d.txt" >/dev/null
"$BIN/sched_bench_qsched" --case conflict_tree --threads 2 --metric conflicts --reps 1 \
  --width "$width" --steps $((steps / 10)) --write-graph "$graphs/conflict_tree.txt" >/dev/null
"$EXAMPLES/qr" --threads 2 --size "$qr_size" --tile 64 --graph "$graphs/qr.txt" >/dev/null
for case_name in stencil_1d conflict_tree qr; do
  "$BIN/simulate" --case "$case_name" --overhead-ns "$overhead_ns" "$graphs/$case_name.txt" >> "$tmp_csv" ||
    die "simulating $case_name failed"
done
mv "$tmp_csv" "$csv"
say "measurements done in $((SECONDS - start)) s: $csv"

# (sed quits at its line: `| head -n 1` would let pipefail end the script
# when the writer gets SIGPIPE; likewise no `[[ ]] && ...` whose false
# status would end it under set -e)
machine="$(lscpu | sed -n 's/^Model name: *//p;T;q'), $(nproc) cores, $(. /etc/os-release && echo "$PRETTY_NAME"), $(gcc --version | sed -n 1p)"
command="benchmarks/run-scheduler.sh"
if [[ $quick -eq 1 ]]; then command+=" --quick"; fi
report_args=(--command "$command" --machine "$machine" --date "$(date -u +%Y-%m-%d)")
if [[ $report -eq 1 ]]; then
  "$PYTHON" "$ROOT/benchmarks/scheduler/report.py" "$csv" --markdown "$ROOT/docs/results/scheduler.md" \
    --assets-dir "$ROOT/docs/results/scheduler" --plots-dir "$out" "${report_args[@]}"
else
  "$PYTHON" "$ROOT/benchmarks/scheduler/report.py" "$csv" --plots-dir "$out" "${report_args[@]}"
fi
say "done in $((SECONDS - start)) s; CSV and plots in $out"
