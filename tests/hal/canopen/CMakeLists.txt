# tests/hal/canopen: CiA 301/402 master, bus budget (unit on the in-memory bus), the
# per-cycle benchmark, and the HIL tests on vcan inside user-mode Linux.
set(canopen_deps teleop_hal_canopen teleop_hal_sim teleop_hal_can teleop_control)

teleop_add_test(NAME canopen_codec_test SOURCES codec_test.cpp cia402_test.cpp names_test.cpp
                DEPS ${canopen_deps} LABELS unit)
teleop_add_test(NAME canopen_budget_test SOURCES bus_budget_test.cpp
                DEPS ${canopen_deps} LABELS unit)
teleop_add_test(NAME canopen_sdo_test SOURCES sdo_test.cpp
                DEPS ${canopen_deps} LABELS unit)
teleop_add_test(NAME canopen_drive_system_test
                SOURCES drive_system_test.cpp drive_faults_test.cpp drive_fd_test.cpp
                        drive_lifecycle_test.cpp drive_restart_test.cpp
                DEPS ${canopen_deps} LABELS unit ALLOC_COUNTER)
teleop_add_test(NAME canopen_hil_judge_test SOURCES hil_track_judge_test.cpp hil_track_judge.cpp
                DEPS ${canopen_deps} LABELS unit)
teleop_add_test(NAME canopen_pdo_mapping_test SOURCES pdo_mapping_test.cpp
                DEPS ${canopen_deps} LABELS unit ALLOC_COUNTER)

if(TELEOP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(canopen_cycle_bench bench_drive_cycle.cpp)
  target_include_directories(canopen_cycle_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(canopen_cycle_bench PRIVATE ${canopen_deps} benchmark::benchmark
                        teleop_warnings)
endif()

# HIL: the master side (this test driver) and drivesim as separate processes on vcan0/vcan1.
add_executable(canopen_hil_master hil_master.cpp hil_track_judge.cpp)
target_link_libraries(canopen_hil_master PRIVATE ${canopen_deps} CLI11::CLI11 teleop_warnings)
set_source_files_properties(hil_master.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# Periods of the HIL runs. Inside UML every system call costs ~42-60 us (no vDSO: clock_gettime
# included) and a wake-up ~200 us of the guest's one CPU, and both grow several-fold when the host
# is busy. At 1 kHz master and drivesim together need 0.3-1 ms of the guest's CPU per 1 ms cycle
# (canopen_hil_master prints it), so the emulator, below the master's priority, falls behind: the
# CSP scenarios run at 2 ms. canbusload reads frame by frame, two system calls a frame, at normal
# priority in the guest, and misses whole seconds at 2 ms on a busy host, so the bus-load
# comparison runs at 4 ms (budget computed for 4 ms). No UML test runs at 1 kHz; the 1 kHz cycle
# against these drives runs on the host (emulated bus, real and simulated time: tests/daemon,
# tests/hal/canopen).
# UML timing is functional evidence only (docs/testing.md, "HIL timing and host load").
set(TELEOP_HIL_CANOPEN_PERIOD_US 2000 CACHE STRING "control period of the CANopen HIL tests [us]")
set(TELEOP_HIL_BUSLOAD_PERIOD_US 4000 CACHE STRING "control period of the canbusload HIL test [us]")
set(hil_args --drivesim $<TARGET_FILE:drivesim> --period-us ${TELEOP_HIL_CANOPEN_PERIOD_US})
if(COMMAND teleop_add_hil_test)
  teleop_add_hil_test(NAME canopen_hil_track
                      COMMAND canopen_hil_master --scenario track --no-canbusload ${hil_args}
                      TIMEOUT 240)
  # The same with CAN FD on vcan0: one shared FD RPDO per cycle, drivesim on an FD socket.
  teleop_add_hil_test(NAME canopen_hil_track_fd
                      COMMAND canopen_hil_master --scenario track --fd --no-canbusload ${hil_args}
                      TIMEOUT 240)
  # Bus load measured with canbusload against the computed budget (vcan0 FD, vcan1 classical).
  teleop_add_hil_test(NAME canopen_hil_busload
                      COMMAND canopen_hil_master --scenario track --fd --drivesim
                              $<TARGET_FILE:drivesim> --period-us ${TELEOP_HIL_BUSLOAD_PERIOD_US}
                      TIMEOUT 240)
  teleop_add_hil_test(NAME canopen_hil_heartbeat_loss
                      COMMAND canopen_hil_master --scenario heartbeat ${hil_args} TIMEOUT 240)
  teleop_add_hil_test(NAME canopen_hil_emcy COMMAND canopen_hil_master --scenario emcy ${hil_args}
                      TIMEOUT 240)
  teleop_add_hil_test(NAME canopen_hil_following_error
                      COMMAND canopen_hil_master --scenario following ${hil_args} TIMEOUT 240)
else()
  add_test(NAME canopen_hil_harness_missing
           COMMAND sh -c "echo 'HIL harness missing: cmake/TeleopHil.cmake (teleop_add_hil_test) not found, the canopen HIL tests cannot run' >&2; exit 1")
  set_tests_properties(canopen_hil_harness_missing PROPERTIES LABELS hil)
endif()
