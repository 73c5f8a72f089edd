# Benchmarks.  overhead: libquicksched's per-task cost on empty tasks; the
# smoke test only checks that it runs and that every task ran once.
add_executable(overhead overhead.c)
target_compile_definitions(overhead PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(overhead PRIVATE quicksched::quicksched)
add_test(NAME benchmark_overhead_smoke COMMAND overhead --tasks 2000 --reps 2 --threads 1,2,4)

add_subdirectory(scheduler)

# The accuracy sweep's chain (run-accuracy.sh --quick): one small, short
# run of every scene with its shipped scheme (about a minute on one core),
# the analyses, accuracy.csv and the report.  Checks that sod's L1_rho is
# finite, that every scene's snapshots passed the smoke check and that the
# report has every scene's section; skipped (exit 77) without a Python
# that has numpy and h5py.
add_test(NAME benchmark_accuracy_smoke
         COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${CMAKE_SOURCE_DIR}/swiftsph/tools/find_python' 2>/dev/null)\" || { echo 'no Python with numpy and h5py: skipped'; exit 77; }
out='${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke'
rm -rf \"$out\"
BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${CMAKE_SOURCE_DIR}/benchmarks/run-accuracy.sh' --quick --threads 1 --out \"$out\" --swiftsph '$<TARGET_FILE:swiftsph>'
grep -E '^sod,[^,]+,.*,L1_rho,[0-9.e-]+,' \"$out/accuracy.csv\"
for scene in sod sedov noh gresho kelvin-helmholtz square high-mach-sod; do
  grep -qE \"^$scene,[^,]+,.*,snapshots_ok,1,\" \"$out/accuracy.csv\" || { echo \"$scene: no run with good snapshots\"; exit 1; }
  grep -q \"^## $scene\" \"$out/accuracy.md\" || { echo \"$scene: no section in the report\"; exit 1; }
done")
set_tests_properties(benchmark_accuracy_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke-mpl)
