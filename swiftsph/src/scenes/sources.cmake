target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/scenes.c
  ${CMAKE_CURRENT_LIST_DIR}/placement.c
  ${CMAKE_CURRENT_LIST_DIR}/glass.c
  ${CMAKE_CURRENT_LIST_DIR}/hard_scenes.c
  ${CMAKE_CURRENT_LIST_DIR}/gravity_scenes.c)
