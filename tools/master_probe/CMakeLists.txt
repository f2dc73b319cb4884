# tools/master_probe: `teleop-master-probe`, the first thing to run when "the device is not found":
# opens a master backend, prints samples and rate statistics (mean rate, jitter, stale count).
add_executable(teleop-master-probe ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_include_directories(teleop-master-probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop-master-probe PRIVATE teleop_hal_master CLI11::CLI11 teleop_warnings)
install(TARGETS teleop-master-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# CLI11's inlined string code trips GCC 12's -Wnull-dereference (a false positive in its header).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/main.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-null-dereference)
