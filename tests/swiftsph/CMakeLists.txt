# The tests of swiftsph.  Each test links swiftsph_core, the same code the
# program runs.  Tests are listed per module in <module>.cmake files.
function(sph_add_test name source)
  add_executable(${name} ${source} ${ARGN})
  target_link_libraries(${name} PRIVATE swiftsph_core)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

foreach(module kernel hydro gravity_math gravity_mesh gravity_checks params io space domain timeline engine scenes scenes_gravity app tools sanitized)
  include(${module}.cmake OPTIONAL)
endforeach()
