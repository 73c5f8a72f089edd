# Program-level tests of the swiftsph executable: bad input of every kind
# gets a one-line error and no snapshot, and a good IC file runs.  Needs
# /usr/bin/python3 with numpy and h5py (exit 77: skipped without them).
add_test(NAME test_bad_input
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_input.py
                 $<TARGET_FILE:swiftsph>)
set_tests_properties(test_bad_input PROPERTIES SKIP_RETURN_CODE 77 LABELS physics)

# statistics.txt, timesteps.txt and used/unused_parameters.yml of short
# runs with hydro (sedov), gravity (plummer) and both (evrard) in SWIFT's
# layout, read with swiftsimio.load_statistics and checked against the
# runs' snapshots.
# The Python is scripts/python-env's (its venv in the build directory has
# swiftsimio once PyPI could be reached); without swiftsimio the other
# checks still run and the test is skipped (77) if they pass.
get_filename_component(APP_TESTS_ROOT ${CMAKE_CURRENT_LIST_DIR}/../.. ABSOLUTE)
add_test(NAME test_text_outputs
         COMMAND bash -c "python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${APP_TESTS_ROOT}/scripts/python-env')\" &&
exec \"$python\" '${CMAKE_CURRENT_SOURCE_DIR}/test_text_outputs.py' '$<TARGET_FILE:swiftsph>'")
set_tests_properties(test_text_outputs PROPERTIES SKIP_RETURN_CODE 77 LABELS physics
                     TIMEOUT 1200
                     ENVIRONMENT MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/matplotlib)
