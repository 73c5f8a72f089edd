# The gravity module: the fast multipole method on the cell octree
# (multipole.c, gravity_tasks.c), the periodic box's particle-mesh solve
# (pm_mesh.c), and the exact forces of the force checks (ewald.c,
# force_checks.c).
target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/multipole.c
  ${CMAKE_CURRENT_LIST_DIR}/gravity_tasks.c
  ${CMAKE_CURRENT_LIST_DIR}/grav_p2p.c)
target_sources(swiftsph_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/pm_mesh.c)
target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ewald.c
  ${CMAKE_CURRENT_LIST_DIR}/force_checks.c)
