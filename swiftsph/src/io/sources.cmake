# The io module: unit systems, the HDF5 snapshot writer, the XDMF series
# description and the IC reader.
target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/units.c
  ${CMAKE_CURRENT_LIST_DIR}/hdf5_util.c
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.c
  ${CMAKE_CURRENT_LIST_DIR}/snapshot.c
  ${CMAKE_CURRENT_LIST_DIR}/snapshot_cells.c
  ${CMAKE_CURRENT_LIST_DIR}/snapshot_metadata.c
  ${CMAKE_CURRENT_LIST_DIR}/xdmf.c
  ${CMAKE_CURRENT_LIST_DIR}/ic_read.c)

# build_info.c (build_info.h): generated now, so that it exists for every
# target that compiles swiftsph's sources, and again before every build by
# the target swiftsph_build_info, so that it names the sources' git state
# at build time.  Such targets depend on swiftsph_build_info.
get_target_property(build_options swiftsph_core COMPILE_OPTIONS)
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
string(JOIN " " build_cflags ${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${build_type}}
       ${build_options} -std=c${CMAKE_C_STANDARD})
string(STRIP "${build_cflags}" build_cflags)
set(SWIFTSPH_BUILD_INFO_ARGS
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DTEMPLATE=${CMAKE_CURRENT_LIST_DIR}/build_info.c.in
    -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.c
    -DVERSION=${SWIFTSPH_VERSION}
    -DCOMPILER_NAME=${CMAKE_C_COMPILER_ID}
    -DCOMPILER_VERSION=${CMAKE_C_COMPILER_VERSION}
    "-DCFLAGS=${build_cflags}"
    "-DCONFIGURATION=CMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE} SANITIZE=${SANITIZE} SWIFTSPH_NATIVE=${SWIFTSPH_NATIVE} QSCHED_WITH_MPI=${QSCHED_WITH_MPI}"
    -P ${CMAKE_CURRENT_LIST_DIR}/build_info.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${SWIFTSPH_BUILD_INFO_ARGS})
add_custom_target(swiftsph_build_info
                  COMMAND ${CMAKE_COMMAND} ${SWIFTSPH_BUILD_INFO_ARGS}
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.c
                  COMMENT "Recording the git state in build_info.c" VERBATIM)
target_sources(swiftsph_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/build_info.c)
add_dependencies(swiftsph_core swiftsph_build_info)
