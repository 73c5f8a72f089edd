# Tests of the engine's seam between the physics modules: a run builds the
# tasks, particles and memory of the physics its scene needs, and no other.
sph_add_physics_test(test_physics_modules)

# Self-gravity through the program: a two-body orbit from an IC file, a
# periodic lattice that feels no force, and the force checks of each
# gravity scene's first step at a low resolution.  Needs /usr/bin/python3
# with numpy and h5py (exit 77: skipped without them).
add_test(NAME test_gravity_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_gravity_runs.py
                 $<TARGET_FILE:swiftsph>)
set_tests_properties(test_gravity_runs PROPERTIES SKIP_RETURN_CODE 77 LABELS physics)
