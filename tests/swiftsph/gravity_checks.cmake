# Tests of the exact forces of the gravity force checks: the Ewald
# correction table against an independent Ewald sum, lattices and
# symmetric pairs (test_ewald), and force_checks_run's direct sums,
# summary, file and selection (test_force_checks, which writes its files
# into its own working directory).  Then force_errors.py on those files,
# where a Python with numpy and matplotlib exists (skipped otherwise).
sph_add_test(test_ewald test_ewald.c)
sph_add_test(test_force_checks test_force_checks.c)
set(GRAVITY_CHECKS_WORK ${CMAKE_CURRENT_BINARY_DIR}/test_force_checks.work)
file(MAKE_DIRECTORY ${GRAVITY_CHECKS_WORK})
set_tests_properties(test_force_checks PROPERTIES
                     WORKING_DIRECTORY ${GRAVITY_CHECKS_WORK}
                     FIXTURES_SETUP gravity_check_files)

get_filename_component(GRAVITY_CHECKS_ROOT ${CMAKE_CURRENT_LIST_DIR}/../.. ABSOLUTE)
add_test(NAME test_force_errors_script
         COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${GRAVITY_CHECKS_ROOT}/swiftsph/tools/find_python' 2>/dev/null || true)\"
[[ -n \"$python\" ]] || { echo 'no Python with numpy and matplotlib: skipped'; exit 77; }
rm -f force_errors.png
\"$python\" '${GRAVITY_CHECKS_ROOT}/swiftsph/analysis/force_errors.py' gravity_checks_open.txt gravity_checks_every7.txt --out force_errors.png | tee force_errors.txt
test -s force_errors.png
grep -Eq '^gravity_checks_open.txt: checked=2000 a_median=0.1000[0-9]* ' force_errors.txt
grep -Eq '^gravity_checks_every7.txt: checked=285 ' force_errors.txt")
set_tests_properties(test_force_errors_script PROPERTIES
                     WORKING_DIRECTORY ${GRAVITY_CHECKS_WORK}
                     FIXTURES_REQUIRED gravity_check_files
                     SKIP_RETURN_CODE 77
                     ENVIRONMENT MPLCONFIGDIR=${GRAVITY_CHECKS_WORK}/matplotlib)
