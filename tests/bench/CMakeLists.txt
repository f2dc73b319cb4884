# Google Benchmark binaries (not timed tests): built when TELEOP_BUILD_BENCHMARKS is ON.
if(NOT TELEOP_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench PRIVATE teleop_control orocos-kdl benchmark::benchmark
                                            teleop_warnings)
target_include_directories(control_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../control)
