# The domain decomposition: which MPI rank owns each top-level cell, as a
# block grid or a METIS graph partition of the cells weighted by their
# costs (partition.c), and the balance of either.  Pure functions, no MPI.
# METIS 5 (libmetis, metis.h) is found here and also handed to the
# sanitizer builds of the tests (tests/swiftsph/sanitized.cmake).
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
target_sources(swiftsph_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/partition.c)
target_link_libraries(swiftsph_core PUBLIC ${METIS_LIBRARY})
target_include_directories(swiftsph_core PUBLIC ${METIS_INCLUDE_DIR})
set(SWIFTSPH_DEP_INCLUDES ${SWIFTSPH_DEP_INCLUDES} ${METIS_INCLUDE_DIR} CACHE INTERNAL "")
set(SWIFTSPH_DEP_LIBRARIES ${SWIFTSPH_DEP_LIBRARIES} ${METIS_LIBRARY} CACHE INTERNAL "")
# The ranks themselves (MPI): set-up and reductions (domain.c), the
# rebuild's particle moves and proxy copies (exchange.c), a step's messages
# as send/receive tasks (proxy.c), and the repartition trigger
# (repartition.c).
target_sources(swiftsph_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/domain.c
  ${CMAKE_CURRENT_LIST_DIR}/exchange.c
  ${CMAKE_CURRENT_LIST_DIR}/proxy.c
  ${CMAKE_CURRENT_LIST_DIR}/proxy_gravity.c
  ${CMAKE_CURRENT_LIST_DIR}/repartition.c)
