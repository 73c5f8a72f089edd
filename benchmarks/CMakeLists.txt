# Benchmarks.  overhead: libquicksched's per-task cost on empty tasks; the
# smoke test only checks that it runs and that every task ran once.
add_executable(overhead overhead.c)
target_compile_definitions(overhead PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(overhead PRIVATE quicksched::quicksched)
add_test(NAME benchmark_overhead_smoke COMMAND overhead --tasks 2000 --reps 2 --threads 1,2,4)

add_subdirectory(scheduler)

# The accuracy sweep's chain (run-accuracy.sh --quick on the sod scene):
# one small run, its analysis, accuracy.csv and the report.  Checks that
# the CSV has a finite L1_rho row and the report its sod section; skipped
# (exit 77) without a Python that has numpy and h5py.
add_test(NAME benchmark_accuracy_smoke
         COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${CMAKE_SOURCE_DIR}/swiftsph/tools/find_python' 2>/dev/null)\" || { echo 'no Python with numpy and h5py: skipped'; exit 77; }
out='${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke'
rm -rf \"$out\"
BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${CMAKE_SOURCE_DIR}/benchmarks/run-accuracy.sh' --quick --scenes sod --threads 1 --out \"$out\" --swiftsph '$<TARGET_FILE:swiftsph>'
grep -E '^sod,[^,]+,.*,L1_rho,[0-9.e-]+,' \"$out/accuracy.csv\"
grep -q '^## sod' \"$out/accuracy.md\"")
set_tests_properties(benchmark_accuracy_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke-mpl)
