# Tests of tools/: the plotting script (tools/plot) on a Recorder file, and the master probe's
# statistics (tools/master_probe), drivesim's motor options. The drive emulator's executable
# (tools/drivesim) is the peer of the HIL tests (tests/hal/canopen, tests/hil).
teleop_add_test(NAME tools_plot_test SOURCES plot_test.cpp DEPS teleop_daemon LABELS unit)
target_compile_definitions(tools_plot_test PRIVATE
                           TELEOP_PLOT_PATH="${CMAKE_SOURCE_DIR}/tools/plot/teleop-plot")

teleop_add_test(NAME tools_probe_stats_test SOURCES probe_stats_test.cpp DEPS teleop_hal_master
                LABELS unit)
target_include_directories(tools_probe_stats_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/master_probe)

# drivesim's motor options against teleopd's in-process emulation: one servo model
# (control::ServoPlantParams), one set of defaults.
teleop_add_test(NAME tools_drivesim_options_test SOURCES drivesim_options_test.cpp
                DEPS teleop_daemon teleop_hal_sim CLI11::CLI11 LABELS unit)
target_include_directories(tools_drivesim_options_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/drivesim)
target_compile_definitions(tools_drivesim_options_test PRIVATE
                           TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# CLI11's inlined string code trips GCC 12's -Wnull-dereference (a false positive in the header).
set_source_files_properties(drivesim_options_test.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-null-dereference)

# drivesim's own timing: heartbeat gaps and loop gaps (tools/drivesim/run_stats.hpp).
teleop_add_test(NAME tools_drivesim_stats_test SOURCES drivesim_stats_test.cpp DEPS teleop_hal_can
                LABELS unit)
target_include_directories(tools_drivesim_stats_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/drivesim)

# scripts/bench end to end (it runs cyclictest and real-time teleopd runs: serial, ~40 s).
if(TELEOP_BUILD_BENCHMARKS)
  add_test(NAME tools_bench_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(tools_bench_smoke PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
endif()
