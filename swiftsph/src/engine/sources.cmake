# The engine: the step loop (engine.c), the step's task graph from the
# physics modules (step_graph.c; module_integrator.c, module_hydro.c,
# module_gravity.c), the task table (task_table.c) and the tasks' measured
# costs (task_costs.c), the scheduler callback (runner.c) and the text
# outputs (outputs.c; statistics.txt's totals and columns in statistics.c).
target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/engine.c
  ${CMAKE_CURRENT_LIST_DIR}/step_graph.c
  ${CMAKE_CURRENT_LIST_DIR}/module_integrator.c
  ${CMAKE_CURRENT_LIST_DIR}/module_hydro.c
  ${CMAKE_CURRENT_LIST_DIR}/module_gravity.c
  ${CMAKE_CURRENT_LIST_DIR}/task_table.c
  ${CMAKE_CURRENT_LIST_DIR}/task_costs.c
  ${CMAKE_CURRENT_LIST_DIR}/runner.c
  ${CMAKE_CURRENT_LIST_DIR}/outputs.c
  ${CMAKE_CURRENT_LIST_DIR}/statistics.c)
