# swiftsph: the SPH application built on libquicksched.  Its code is one
# static library (swiftsph_core, so the tests link exactly what the program
# runs) and the swiftsph program.  Each folder of src/ lists its own sources
# in sources.cmake.
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET GLOBAL yaml-0.1)
find_package(HDF5 REQUIRED COMPONENTS C)
# FFTW 3 in double precision and its threads library, for the periodic
# box's PM mesh (src/gravity/pm_mesh.c).  fftw3.pc does not list the threads
# library, so it is found next to libfftw3.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET GLOBAL fftw3)
find_library(FFTW3_THREADS_LIBRARY fftw3_threads REQUIRED
             HINTS ${FFTW3_LIBRARY_DIRS})
# For the sanitizer builds of the tests, which compile swiftsph's sources
# themselves (tests/swiftsph/sanitized.cmake).
set(SWIFTSPH_DEP_INCLUDES ${HDF5_C_INCLUDE_DIRS} CACHE INTERNAL "")
set(SWIFTSPH_DEP_LIBRARIES PkgConfig::YAML ${HDF5_C_LIBRARIES} CACHE INTERNAL "")
set(SWIFTSPH_DEP_DEFINITIONS ${HDF5_C_DEFINITIONS} CACHE INTERNAL "")
set(SWIFTSPH_DEP_INCLUDES ${SWIFTSPH_DEP_INCLUDES} ${FFTW3_INCLUDE_DIRS} CACHE INTERNAL "")
set(SWIFTSPH_DEP_LIBRARIES ${SWIFTSPH_DEP_LIBRARIES} ${FFTW3_THREADS_LIBRARY}
    PkgConfig::FFTW3 CACHE INTERNAL "")

# MPI: swiftsph is one program for one process and for many ranks
# (domain/domain.h); it needs libquicksched's send/recv tasks.
if(NOT MPI_C_FOUND OR NOT QSCHED_HAVE_MPI)
  message(FATAL_ERROR "swiftsph needs MPI (Debian: libopenmpi-dev, which "
                      "scripts/setup installs) and libquicksched built with it")
endif()

add_library(swiftsph_core STATIC src/error.c)
target_include_directories(swiftsph_core PUBLIC src)
target_link_libraries(swiftsph_core PUBLIC quicksched::quicksched PkgConfig::YAML
                      ${HDF5_C_LIBRARIES} MPI::MPI_C Threads::Threads m)
target_include_directories(swiftsph_core PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(swiftsph_core PUBLIC ${FFTW3_THREADS_LIBRARY} PkgConfig::FFTW3)
target_compile_definitions(swiftsph_core PUBLIC ${HDF5_C_DEFINITIONS})
# No errno from sqrtf & co.: lets the compiler inline them in the
# interaction loops (swiftsph never reads errno after maths).
target_compile_options(swiftsph_core PUBLIC -fno-math-errno)
# -DSWIFTSPH_NATIVE=ON: code for the build machine's vector units (as HPC
# codes are built on the cluster they run on).  Off by default: the binary
# stays portable and valgrind (no AVX-512) can run it.
option(SWIFTSPH_NATIVE "Build swiftsph for the build machine's CPU" OFF)
if(SWIFTSPH_NATIVE)
  target_compile_options(swiftsph_core PUBLIC -march=native)
endif()

# swiftsph's own version: `swiftsph --version` and the snapshots' Code group
# (src/io/build_info.h).
set(SWIFTSPH_VERSION 0.1.0)

foreach(module kernel hydro gravity params io space domain timeline engine scenes app)
  include(src/${module}/sources.cmake OPTIONAL)
endforeach()
