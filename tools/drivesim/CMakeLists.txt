# tools/drivesim: CiA 402 drive emulator. Library teleop_drivesim (used in-process by the daemon's
# simulation and by tests) and the `drivesim` executable (SocketCAN, for HIL and bench use).
file(GLOB drivesim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(teleop_drivesim STATIC ${drivesim_srcs})
target_include_directories(teleop_drivesim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(teleop_drivesim PUBLIC teleop_hal_canopen teleop_hal_can teleop_control
                      Threads::Threads PRIVATE teleop_warnings)
add_library(teleop::drivesim ALIAS teleop_drivesim)

add_executable(drivesim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(drivesim PRIVATE teleop_drivesim CLI11::CLI11 teleop_warnings)
install(TARGETS drivesim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# CLI11's inlined string code trips GCC 12's -Wnull-dereference (a false positive in the header).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/main.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-null-dereference)
