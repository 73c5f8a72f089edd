# libquicksched: builds and installs on its own (cmake -S libquicksched) or as
# part of the whole tree.  Installs the header, the shared library (with a
# soname), a CMake package (find_package(quicksched 1.0)) and quicksched.pc.
cmake_minimum_required(VERSION 3.18)
project(quicksched VERSION 1.0.0 LANGUAGES C
        DESCRIPTION "Task scheduling with dependencies, hierarchical locks and work stealing")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_C_STANDARD 11)
  set(CMAKE_C_STANDARD_REQUIRED ON)
  set(CMAKE_C_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  add_compile_options(-Wall -Wextra)
endif()

# MPI send/recv tasks: ON when an MPI implementation is found, unless turned off.
option(QSCHED_WITH_MPI "Build MPI send/recv tasks into libquicksched" ON)
set(QSCHED_HAVE_MPI 0)
if(QSCHED_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(QSCHED_HAVE_MPI 1)
  else()
    message(STATUS "libquicksched: MPI not found, building without send/recv tasks")
  endif()
endif()
find_package(Threads REQUIRED)

set(QSCHED_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(include/quicksched.h.in ${QSCHED_GENERATED_INCLUDE}/quicksched.h @ONLY)

# The sources, also compiled into the sanitizer test builds (tests/).
set(QSCHED_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/errors.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/storage.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sched.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/graph.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/prepare.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/edges.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/resource.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/queue.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/runner.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/pool.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/timing.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/comm.c
  CACHE INTERNAL "libquicksched sources")
set(QSCHED_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL "")
set(QSCHED_GENERATED_INCLUDE ${QSCHED_GENERATED_INCLUDE} CACHE INTERNAL "")
if(NOT PROJECT_IS_TOP_LEVEL)
  set(QSCHED_HAVE_MPI ${QSCHED_HAVE_MPI} PARENT_SCOPE)
endif()

add_library(quicksched SHARED ${QSCHED_SOURCES})
add_library(quicksched::quicksched ALIAS quicksched)
set_target_properties(quicksched PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  C_VISIBILITY_PRESET hidden
  PUBLIC_HEADER ${QSCHED_GENERATED_INCLUDE}/quicksched.h)
# Link-time optimisation lets the per-task paths inline across the library's
# files (one file per concept: queues, runner, resources, graph).
include(CheckIPOSupported)
check_ipo_supported(RESULT QSCHED_IPO LANGUAGES C)
if(QSCHED_IPO)
  set_property(TARGET quicksched PROPERTY INTERPROCEDURAL_OPTIMIZATION TRUE)
endif()
target_compile_definitions(quicksched PRIVATE QSCHED_BUILDING)
target_include_directories(quicksched
  PUBLIC $<BUILD_INTERFACE:${QSCHED_GENERATED_INCLUDE}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(quicksched PRIVATE Threads::Threads)
# pkg-config: the MPI implementation's own .pc file when it has one (Open MPI:
# ompi-c, MPICH: mpich), else its flags spelled out.
set(QSCHED_PC_REQUIRES "")
set(QSCHED_PC_MPI_CFLAGS "")
set(QSCHED_PC_MPI_LIBS "")
if(QSCHED_HAVE_MPI)
  target_link_libraries(quicksched PUBLIC MPI::MPI_C)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_search_module(QSCHED_MPI_PC QUIET ompi-c mpich)
  endif()
  if(QSCHED_MPI_PC_FOUND)
    set(QSCHED_PC_REQUIRES ${QSCHED_MPI_PC_MODULE_NAME})
  else()
    list(JOIN MPI_C_INCLUDE_DIRS " -I" inc)
    set(QSCHED_PC_MPI_CFLAGS "-I${inc}")
    list(JOIN MPI_C_LIBRARIES " " QSCHED_PC_MPI_LIBS)
  endif()
endif()
# The .pc file finds the prefix from its own place, so that
# cmake --install --prefix DIR gives a correct file too.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(QSCHED_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH rel "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
  string(REGEX REPLACE "/$" "" rel "${rel}")
  set(QSCHED_PC_PREFIX "\${pcfiledir}/${rel}")
endif()

install(TARGETS quicksched EXPORT quickschedTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT quickschedTargets NAMESPACE quicksched::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quicksched)
configure_package_config_file(cmake/quickschedConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/quickschedConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quicksched)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/quickschedConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/quickschedConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/quickschedConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quicksched)
configure_file(quicksched.pc.in ${CMAKE_CURRENT_BINARY_DIR}/quicksched.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/quicksched.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
