# Physics tests of the SPH scheme (hydro, space and engine together): the
# cell loops against a brute-force sum, lattice densities with the ghost's
# h, glasses, the velocity gradient and the viscosity its reconstruction
# removes, conservation over many steps, and 1 against 2 threads.  Each
# runs in its own working directory, since scene runs write their text
# outputs into the current one.
function(sph_add_physics_test name)
  sph_add_test(${name} ${name}.c physics_support.c)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name}.work)
  file(MAKE_DIRECTORY ${dir})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${dir} LABELS physics)
endfunction()

sph_add_physics_test(test_interactions)
sph_add_physics_test(test_lattice_density)
sph_add_physics_test(test_glass)
sph_add_physics_test(test_velocity_reconstruction)
sph_add_physics_test(test_conservation)
sph_add_physics_test(test_threads)
