# The SPH smoothing kernels: tables built once, evaluated inline (kernel.h),
# and their measured density bias (density_bias.c).
target_sources(swiftsph_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/kernel.c
                                     ${CMAKE_CURRENT_LIST_DIR}/density_bias.c)
