# Tests of swiftsph's plot scripts (swiftsph/tools): a tiny Sedov run (12^3
# particles to t = 0.002, 3 steps, a task dump every 2 steps, snapshots at
# t = 0, 0.001, 0.002) is the fixture; test_plot_tasks draws the timeline of
# its step 2 and must print the per-type table, test_plot_slice draws the
# density slice of its last snapshot.  Each PNG must exist and not be empty.
# The same run on 2 MPI ranks (one thread each) is the fixture of
# test_plot_tasks_mpi_table and test_plot_tasks_mpi: plot_tasks.py on both
# ranks' dumps of step 2 must print each rank's table and their total, in
# agreement with the dumps (plot_tasks_mpi_check.py), and draw both ranks.
# The Python is the one swiftsph/tools/find_python chooses (scripts/python-env
# with its venv in this build tree when that script exists, else Debian's).
get_filename_component(TOOLS_SOURCE_DIR ${CMAKE_CURRENT_LIST_DIR}/../../swiftsph/tools
                       ABSOLUTE)
set(TOOLS_RUN_DIR ${CMAKE_CURRENT_BINARY_DIR}/tools_run)

add_test(NAME tools_sedov_run
         COMMAND bash -c "set -euo pipefail
rm -rf '${TOOLS_RUN_DIR}' && mkdir -p '${TOOLS_RUN_DIR}' && cd '${TOOLS_RUN_DIR}'
'$<TARGET_FILE:swiftsph>' --scene sedov -P Scene:resolution:12 -P TimeIntegration:time_end:0.002 -P Snapshots:delta_time:0.001 --threads 2 --task-dumps 2 >run.log")
set_tests_properties(tools_sedov_run PROPERTIES FIXTURES_SETUP tools_run)

# sph_add_tool_test NAME SCRIPT_COMMAND CHECK: runs the plot script
# (SCRIPT_COMMAND, after the interpreter, in the run's directory) with its
# output in NAME.txt, then the shell test CHECK.
function(sph_add_tool_test name script_command check)
  add_test(NAME ${name}
           COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${TOOLS_SOURCE_DIR}/find_python')\"
cd '${TOOLS_RUN_DIR}' && rm -f ${name}.png
\"$python\" ${script_command} | tee ${name}.txt
test -s ${name}.png
${check}")
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED tools_run
                       ENVIRONMENT MPLCONFIGDIR=${TOOLS_RUN_DIR}/matplotlib
                       TIMEOUT 600)
endfunction()

sph_add_tool_test(test_plot_tasks
  "'${TOOLS_SOURCE_DIR}/plot_tasks.py' task_dump-step2.dat --out test_plot_tasks.png"
  "grep -Eq '^type +count +total ms +share +mean us$' test_plot_tasks.txt && grep -Eq '^density_pair +[0-9]+ +[0-9.]+ +[0-9.]+% +[0-9.]+$' test_plot_tasks.txt && grep -Eq '^idle ' test_plot_tasks.txt")
sph_add_tool_test(test_plot_slice
  "'${TOOLS_SOURCE_DIR}/plot_slice.py' sedov_0002.hdf5 --pixels 64 --out test_plot_slice.png"
  "grep -q '^wrote test_plot_slice.png: Densities at z = 0.5, t = 0.002' test_plot_slice.txt")

# The MPI run and its tests.  mpiexec as in add_mpi_test (CMakeLists.txt):
# oversubscribed, root allowed.
set(TOOLS_MPI_RUN_DIR ${CMAKE_CURRENT_BINARY_DIR}/tools_mpi_run)
set(TOOLS_MPI_DUMPS "task_dump_MPI-step2.rank0.dat task_dump_MPI-step2.rank1.dat")
add_test(NAME tools_sedov_mpi_run
         COMMAND bash -c "set -euo pipefail
rm -rf '${TOOLS_MPI_RUN_DIR}' && mkdir -p '${TOOLS_MPI_RUN_DIR}' && cd '${TOOLS_MPI_RUN_DIR}'
'${MPIEXEC_EXECUTABLE}' ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe '$<TARGET_FILE:swiftsph>' --scene sedov -P Scene:resolution:12 -P TimeIntegration:time_end:0.002 -P Snapshots:delta_time:0.001 -t 1 -y 2 >run.log
for dump in ${TOOLS_MPI_DUMPS}; do test -s $dump; done")
set_tests_properties(tools_sedov_mpi_run PROPERTIES FIXTURES_SETUP tools_mpi_run
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
                     TIMEOUT 300)

add_test(NAME test_plot_tasks_mpi_table
         COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${TOOLS_SOURCE_DIR}/find_python')\"
cd '${TOOLS_MPI_RUN_DIR}'
\"$python\" '${TOOLS_SOURCE_DIR}/plot_tasks.py' ${TOOLS_MPI_DUMPS} --no-plot --csv test_plot_tasks_mpi_table.csv | tee test_plot_tasks_mpi_table.txt
\"$python\" '${CMAKE_CURRENT_SOURCE_DIR}/plot_tasks_mpi_check.py' test_plot_tasks_mpi_table.txt test_plot_tasks_mpi_table.csv ${TOOLS_MPI_DUMPS}")
set_tests_properties(test_plot_tasks_mpi_table PROPERTIES FIXTURES_REQUIRED tools_mpi_run
                     TIMEOUT 600)

add_test(NAME test_plot_tasks_mpi
         COMMAND bash -c "set -euo pipefail
python=\"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${TOOLS_SOURCE_DIR}/find_python')\"
cd '${TOOLS_MPI_RUN_DIR}' && rm -f test_plot_tasks_mpi.png
\"$python\" '${TOOLS_SOURCE_DIR}/plot_tasks.py' ${TOOLS_MPI_DUMPS} --out test_plot_tasks_mpi.png | tee test_plot_tasks_mpi.txt
test -s test_plot_tasks_mpi.png
grep -q '^rank 0: task_dump_MPI-step2.rank0.dat: ' test_plot_tasks_mpi.txt
grep -q '^rank 1: task_dump_MPI-step2.rank1.dat: ' test_plot_tasks_mpi.txt
grep -q '^wrote test_plot_tasks_mpi.png$' test_plot_tasks_mpi.txt")
set_tests_properties(test_plot_tasks_mpi PROPERTIES FIXTURES_REQUIRED tools_mpi_run
                     ENVIRONMENT MPLCONFIGDIR=${TOOLS_MPI_RUN_DIR}/matplotlib
                     TIMEOUT 600)
