# Tests of tools/: the plotting script (tools/plot) on a Recorder file, and the master probe's
# statistics (tools/master_probe). The drive emulator's executable (tools/drivesim) is the peer of
# the HIL tests (tests/hal/canopen, tests/hil).
teleop_add_test(NAME tools_plot_test SOURCES plot_test.cpp DEPS teleop_daemon LABELS unit)
target_compile_definitions(tools_plot_test PRIVATE
                           TELEOP_PLOT_PATH="${CMAKE_SOURCE_DIR}/tools/plot/teleop-plot")

teleop_add_test(NAME tools_probe_stats_test SOURCES probe_stats_test.cpp DEPS teleop_hal_master
                LABELS unit)
target_include_directories(tools_probe_stats_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/master_probe)

# scripts/bench end to end (it runs cyclictest and real-time teleopd runs: serial, ~40 s).
if(TELEOP_BUILD_BENCHMARKS)
  add_test(NAME tools_bench_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(tools_bench_smoke PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
endif()
