# The physics tests again, with swiftsph's and libquicksched's sources built
# under AddressSanitizer+UBSan (memory errors, undefined behaviour) and
# ThreadSanitizer (data races between tasks: the cells' locks and the
# dependencies must order every access), so a plain build's ctest runs both.
get_target_property(sph_sources swiftsph_core SOURCES)
get_target_property(sph_dir swiftsph_core SOURCE_DIR)
set(sph_sanitized_sources)
foreach(src IN LISTS sph_sources)
  if(NOT IS_ABSOLUTE ${src})
    set(src ${sph_dir}/${src})
  endif()
  list(APPEND sph_sanitized_sources ${src})
endforeach()

# sph_add_sanitized_test(NAME FLAGS): test NAME (NAME.c + physics_support.c)
# built with -fsanitize=FLAGS as NAME_<flags>.
function(sph_add_sanitized_test name flags)
  string(REPLACE "," "_" suffix ${flags})
  set(exe ${name}_${suffix})
  add_executable(${exe} ${name}.c physics_support.c ${sph_sanitized_sources}
                        ${QSCHED_SOURCES})
  add_dependencies(${exe} swiftsph_build_info) # its generated build_info.c
  target_include_directories(${exe} PRIVATE ${sph_dir}/src ${QSCHED_GENERATED_INCLUDE}
                             ${QSCHED_SOURCE_DIR} ${SWIFTSPH_DEP_INCLUDES})
  target_compile_definitions(${exe} PRIVATE ${SWIFTSPH_DEP_DEFINITIONS})
  target_compile_options(${exe} PRIVATE -fsanitize=${flags} -fno-omit-frame-pointer
                         -fno-sanitize-recover=all -fno-math-errno -O1 -g)
  target_link_options(${exe} PRIVATE -fsanitize=${flags})
  target_link_libraries(${exe} PRIVATE ${SWIFTSPH_DEP_LIBRARIES} Threads::Threads m)
  if(QSCHED_HAVE_MPI)
    target_link_libraries(${exe} PRIVATE MPI::MPI_C)
  endif()
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${exe}.work)
  file(MAKE_DIRECTORY ${dir})
  add_test(NAME ${exe} COMMAND ${exe})
  set_tests_properties(${exe} PROPERTIES WORKING_DIRECTORY ${dir} LABELS physics
    ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1;ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
endfunction()

sph_add_sanitized_test(test_interactions address,undefined)
sph_add_sanitized_test(test_threads address,undefined)
sph_add_sanitized_test(test_threads thread)
# Gravity's and hydro's tasks together (evrard), and each module alone.
sph_add_sanitized_test(test_physics_modules address,undefined)
sph_add_sanitized_test(test_physics_modules thread)
