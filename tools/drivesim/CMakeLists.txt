# tools/drivesim: the `drivesim` executable (SocketCAN host of emulated CiA 402 drives, for HIL and
# bench use). The drives themselves are the teleop_hal_sim library (hal/src/sim), which the daemon
# also uses for its emulated buses.
add_executable(drivesim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(drivesim PRIVATE teleop_hal_sim CLI11::CLI11 teleop_warnings)
install(TARGETS drivesim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# CLI11's inlined string code trips GCC 12's -Wnull-dereference (a false positive in the header).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/main.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-null-dereference)
