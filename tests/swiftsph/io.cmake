# Tests of the io module (swiftsph/src/io): the snapshot writer (its
# metadata, its cell order, the XDMF series), the IC reader, and whether
# swiftsimio, yt, pynbody and ParaView read the snapshots.
sph_add_test(test_snapshot test_snapshot.c io_test_support.c)
sph_add_test(test_snapshot_cells test_snapshot_cells.c io_test_support.c)
sph_add_test(test_xdmf test_xdmf.c io_test_support.c)

# test_ic_read reads the IC files that io_make_ics.py writes (with numpy and
# h5py: Debian's python3-h5py) in the fixture io_make_ics.
set(SWIFTSPH_IO_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python with numpy and h5py that writes test_ic_read's IC files")
set(IO_IC_DIR ${CMAKE_CURRENT_BINARY_DIR}/io_ics)
sph_add_test(test_ic_read test_ic_read.c io_test_support.c)
target_compile_definitions(test_ic_read PRIVATE IC_DIR="${IO_IC_DIR}")
add_test(NAME io_make_ics
         COMMAND ${SWIFTSPH_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io_make_ics.py ${IO_IC_DIR})
set_tests_properties(io_make_ics PROPERTIES FIXTURES_SETUP io_ics)
set_tests_properties(test_ic_read PROPERTIES FIXTURES_REQUIRED io_ics)

# Opens test_snapshot's demonstration snapshots and those of short swiftsph
# runs with swiftsimio, yt and pynbody, whole and by region (installed by
# scripts/python-env into the build directory's pyenv/ on the first run,
# which needs PyPI).  Skipped when none of them can be installed; a reader
# that is installed and fails fails the test.
add_test(NAME test_snapshot_readers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io_readers_test.sh
                 $<TARGET_FILE:test_snapshot> $<TARGET_FILE:swiftsph> ${CMAKE_BINARY_DIR})
set_tests_properties(test_snapshot_readers PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200)

# Short swiftsph runs whose snapshots and XDMF series must hold what
# swiftsimio, yt, pynbody and SWIFT's scripts read (snapshot_contract.py)
# and open in ParaView when it is installed (xdmf_paraview.py).
add_test(NAME test_snapshot_contract
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io_contract_test.sh
                 $<TARGET_FILE:swiftsph> ${SWIFTSPH_IO_PYTHON})
set_tests_properties(test_snapshot_contract PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
