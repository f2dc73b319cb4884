# Daemon tests: configuration, state machine, loop timing, and the whole daemon in simulated time.
set(daemon_test_defs TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

teleop_add_test(NAME daemon_config_test
                SOURCES config_test.cpp bad_config_test.cpp
                DEPS teleop_daemon LABELS unit)
target_compile_definitions(daemon_config_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_state_machine_test
                SOURCES state_machine_test.cpp timing_test.cpp
                DEPS teleop_daemon LABELS unit)

teleop_add_test(NAME daemon_tracking_test SOURCES daemon_tracking_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_tracking_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_fault_test SOURCES daemon_fault_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_fault_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_alloc_test SOURCES daemon_alloc_test.cpp
                DEPS teleop_daemon LABELS integration ALLOC_COUNTER TIMEOUT 600)
target_compile_definitions(daemon_alloc_test PRIVATE ${daemon_test_defs})

# HIL (1): teleopd + one drivesim process per bus on vcan0/vcan1 inside user-mode Linux, with its
# own config tests/daemon/hil-uml.yaml (100 Hz; why: comments there and in hil_teleopd.sh). Still
# not passing on the shared build machine, so opt-in until it does: -DTELEOP_HIL_TELEOPD=ON.
# State (2026-12-13): start-up now completes in < 1 s (drivesim SCHED_FIFO above the loop); the
# loop then overruns continuously even at 100 Hz (every system call ~42 us in the guest, host
# loaded) -> "loop overruns" fault in ready, or a "master jump" from the starved mock thread.
option(TELEOP_HIL_TELEOPD "Register the teleopd + drivesim HIL test (tests/daemon/hil_teleopd.sh)" OFF)
if(TELEOP_HIL_TELEOPD AND COMMAND teleop_add_hil_test AND TARGET drivesim AND TARGET teleopctl
   AND TARGET teleopd)
  teleop_add_hil_test(NAME hil_teleopd
                      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil_teleopd.sh $<TARGET_FILE:teleopd>
                              $<TARGET_FILE:drivesim> $<TARGET_FILE:teleopctl>
                              ${CMAKE_CURRENT_SOURCE_DIR}/hil-uml.yaml
                      TIMEOUT 300)
endif()
