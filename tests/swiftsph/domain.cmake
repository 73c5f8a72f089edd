# Tests of the domain decomposition (swiftsph/src/domain/partition.c): the
# block grid's shapes and counts, METIS's balance, cut and reproducibility
# on uniform and clustered weights, every rank owning a cell, the cell
# graph handed to METIS, and bad input.  Fast (under a second): label unit.
sph_add_test(test_partition test_partition.c)
set_tests_properties(test_partition PROPERTIES LABELS "unit;domain")

# swiftsph under mpiexec: sod and sedov on 1-4 ranks against one process
# (snapshots particle by particle, timesteps.txt, statistics.txt),
# repartitioning runs against each other, per-rank task dumps, bad
# DomainDecomposition values and a broken IC file ending every rank
# (tests/swiftsph/test_mpi_runs.py explains the bounds).  Debian's Python
# has numpy and h5py (scripts/debian-packages).
add_test(NAME test_mpi_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_runs.py
                 $<TARGET_FILE:swiftsph> ${MPIEXEC_EXECUTABLE})
set_tests_properties(test_mpi_runs PROPERTIES LABELS "physics;domain" TIMEOUT 1200)
