# build_info.cmake - writes build_info.c (see build_info.h): run as
#   cmake -DSOURCE_DIR=... -DTEMPLATE=... -DOUTPUT=... -DVERSION=...
#         -DCOMPILER_NAME=... -DCOMPILER_VERSION=... -DCFLAGS=...
#         -DCONFIGURATION=... -P build_info.cmake
# at configure time and before every build.  configure_file rewrites OUTPUT
# only when its text changes, so a build whose git state did not change
# recompiles nothing.
#
# Git is only read, never written: --no-optional-locks keeps `git diff`
# from refreshing the index.  SOURCE_DIR counts as a checkout only when it
# is the top of one (not a tarball unpacked inside some other repository).
set(GIT_REVISION "unknown (not built from a git checkout)")
set(GIT_BRANCH "unknown")
set(GIT_DATE "unknown")

function(git_output var)
  execute_process(COMMAND git --no-optional-locks -C "${SOURCE_DIR}" ${ARGN}
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0)
    set(${var} "${out}" PARENT_SCOPE)
  else()
    set(${var} "" PARENT_SCOPE)
  endif()
endfunction()

find_program(GIT git)
if(GIT)
  git_output(top rev-parse --show-toplevel)
  get_filename_component(top "${top}" REALPATH)
  get_filename_component(source "${SOURCE_DIR}" REALPATH)
  if(top STREQUAL source)
    git_output(revision describe --tags --always --abbrev=12)
    if(revision)
      set(GIT_REVISION "${revision}")
    endif()
    execute_process(COMMAND git --no-optional-locks -C "${SOURCE_DIR}" diff --quiet HEAD --
                    RESULT_VARIABLE dirty ERROR_QUIET)
    if(dirty EQUAL 1)
      string(APPEND GIT_REVISION "-dirty")
    endif()
    git_output(branch rev-parse --abbrev-ref HEAD)
    git_output(date log -1 --format=%ci)
    if(branch)
      set(GIT_BRANCH "${branch}")
    endif()
    if(date)
      set(GIT_DATE "${date}")
    endif()
  endif()
endif()

# Everything lands in C string literals.
foreach(var VERSION GIT_REVISION GIT_BRANCH GIT_DATE COMPILER_NAME COMPILER_VERSION
            CFLAGS CONFIGURATION)
  string(REPLACE "\\" "\\\\" ${var} "${${var}}")
  string(REPLACE "\"" "\\\"" ${var} "${${var}}")
endforeach()
configure_file("${TEMPLATE}" "${OUTPUT}" @ONLY)
