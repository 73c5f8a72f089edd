target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/parameter_table.c
  ${CMAKE_CURRENT_LIST_DIR}/physics_params.c
  ${CMAKE_CURRENT_LIST_DIR}/run.c
  ${CMAKE_CURRENT_LIST_DIR}/snapshot_fields.c)
add_executable(swiftsph ${CMAKE_CURRENT_LIST_DIR}/main.c)
target_link_libraries(swiftsph PRIVATE swiftsph_core)
