# tests/: one subdirectory per area; each registers its executables with teleop_add_test and a label:
#   unit (fast, host), integration (several modules, simulated time, host), hil (inside user-mode Linux).
add_library(teleop_alloc_counter STATIC support/alloc_counter.cpp)
target_include_directories(teleop_alloc_counter PUBLIC support)
target_link_libraries(teleop_alloc_counter PRIVATE teleop_warnings)
teleop_add_subdirectories()
