# Daemon tests: configuration, state machine, loop timing, and the whole daemon in simulated time.
set(daemon_test_defs TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

teleop_add_test(NAME daemon_config_test
                SOURCES config_test.cpp bad_config_test.cpp config_file_test.cpp component_rules_test.cpp
                        config_keys_test.cpp config_defaults_test.cpp component_fields_test.cpp
                DEPS teleop_daemon LABELS unit)
target_compile_definitions(daemon_config_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_state_machine_test
                SOURCES state_machine_test.cpp timing_test.cpp names_test.cpp cycle_parts_test.cpp
                        press_latch_test.cpp
                DEPS teleop_daemon LABELS unit)

# The master monitor's orientation checks in closed form (step limit, gap allowance, angular speed).
teleop_add_test(NAME daemon_master_monitor_test SOURCES master_monitor_orientation_test.cpp
                DEPS teleop_daemon LABELS unit)

# Orientation plausibility in the whole daemon on replays, and a recorded hand (data/).
teleop_add_test(NAME daemon_orientation_test SOURCES daemon_orientation_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 300)
target_compile_definitions(daemon_orientation_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_tracking_test SOURCES daemon_tracking_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_tracking_test PRIVATE ${daemon_test_defs})

# The servo latency identified in the daemon against a delay fitted from the recording, and
# compensated against the hand.
teleop_add_test(NAME daemon_latency_test SOURCES daemon_latency_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_latency_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_fault_test SOURCES daemon_fault_test.cpp daemon_clutch_test.cpp
                daemon_service_fault_test.cpp daemon_stall_test.cpp daemon_operator_test.cpp
                daemon_scale_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_fault_test PRIVATE ${daemon_test_defs})

# DaemonRunner (main's wiring) in simulated time; the recorded filtered master column.
teleop_add_test(NAME daemon_runner_test SOURCES daemon_runner_test.cpp daemon_record_filter_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 300)
target_compile_definitions(daemon_runner_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_guard_test SOURCES daemon_guard_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 600)
target_compile_definitions(daemon_guard_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_alloc_test SOURCES daemon_alloc_test.cpp
                DEPS teleop_daemon LABELS integration ALLOC_COUNTER TIMEOUT 600)
target_compile_definitions(daemon_alloc_test PRIVATE ${daemon_test_defs})

# `teleopd --check-config` refuses each bad input file (device, FIFO, directory, oversize, duplicate
# key, second document, tab, unclosed quote, deep nesting, bad robot file) with exit 1, never hangs.
if(TARGET teleopd)
  add_test(NAME teleopd_check_config_bad_inputs
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_config_bad_inputs.sh $<TARGET_FILE:teleopd>
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(teleopd_check_config_bad_inputs PROPERTIES LABELS unit TIMEOUT 120)
endif()

# The built teleopd on the real clock, sent each signal while it follows (docs/operation.md).
if(TARGET teleopd)
  teleop_add_test(NAME daemon_signal_test SOURCES daemon_signal_test.cpp
                  DEPS teleop_daemon LABELS integration TIMEOUT 300)
  target_compile_definitions(daemon_signal_test PRIVATE TELEOPD_PATH="$<TARGET_FILE:teleopd>")
  add_dependencies(daemon_signal_test teleopd)
endif()

# HIL (1): teleopd + one drivesim process per bus on vcan0/vcan1 inside user-mode Linux, with its
# own config tests/daemon/hil-uml.yaml (250 Hz, stepped mock master; why: comments there and in
# hil_teleopd.sh). Never skipped: without the harness or a target it is a failing test.
if(COMMAND teleop_add_hil_test AND TARGET drivesim AND TARGET teleopctl AND TARGET teleopd)
  teleop_add_hil_test(NAME hil_teleopd
                      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil_teleopd.sh $<TARGET_FILE:teleopd>
                              $<TARGET_FILE:drivesim> $<TARGET_FILE:teleopctl>
                              ${CMAKE_CURRENT_SOURCE_DIR}/hil-uml.yaml
                      TIMEOUT 300)
else()
  add_test(NAME hil_teleopd_harness_missing
           COMMAND sh -c "echo 'hil_teleopd cannot run: the UML harness (cmake/TeleopHil.cmake) or one of the targets teleopd, drivesim, teleopctl is missing' >&2; exit 1")
  set_tests_properties(hil_teleopd_harness_missing PROPERTIES LABELS hil)
endif()

# `teleopd --check-config` refuses a control socket that others may use (the shipped config with
# mode 0666), naming the key, the line and what is allowed.
if(TARGET teleopd)
  set(wide_socket_config ${CMAKE_CURRENT_BINARY_DIR}/wide-socket.yaml)
  add_test(NAME daemon_check_config_socket_mode
           COMMAND sh -c "sed -e 's/mode: 0660/mode: 0666/' -e 's|robot_file: robots/|robot_file: ${CMAKE_SOURCE_DIR}/config/robots/|' ${CMAKE_SOURCE_DIR}/config/teleopd.yaml > ${wide_socket_config} && ! $<TARGET_FILE:teleopd> --check-config --config ${wide_socket_config}")
  set_tests_properties(daemon_check_config_socket_mode PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "wide-socket.yaml:[0-9]+:[0-9]+: control_socket.mode: '0666' grants more than read/write to the owner and group; allowed: a mode within 0660")
endif()

# parse_config accepts exactly what start-up (TeleopApp on a SimClock, start()) accepts, over a
# generated set of configurations with a fixed seed.
teleop_add_test(NAME daemon_startup_equivalence_test SOURCES startup_equivalence_test.cpp
                startup_fixture_equivalence_test.cpp DEPS teleop_daemon LABELS integration
                TIMEOUT 300)
target_compile_definitions(daemon_startup_equivalence_test PRIVATE ${daemon_test_defs})

# `teleopd --check-config` refuses what start-up would refuse (a component's own rule), at the key
# and line: the shipped config with an unstable Kp/Kd pole, and with a mock circle out of reach.
function(teleop_check_config_rule name edit expected)
  set(rule_config ${CMAKE_CURRENT_BINARY_DIR}/rule-${name}.yaml)
  add_test(NAME daemon_check_config_rule_${name}
           COMMAND sh -c "sed -e '${edit}' -e 's|robot_file: robots/|robot_file: ${CMAKE_SOURCE_DIR}/config/robots/|' ${CMAKE_SOURCE_DIR}/config/teleopd.yaml > ${rule_config} && ! $<TARGET_FILE:teleopd> --check-config --config ${rule_config}")
  set_tests_properties(daemon_check_config_rule_${name} PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "rule-${name}.yaml:[0-9]+:[0-9]+: ${expected}")
endfunction()
if(TARGET teleopd)
  teleop_check_config_rule(kp "s/kp: 0.3 /kp: 50 /"
                           "mapping.kp: kp/kd [*] nominal_period_s = 50 must be < 2")
  teleop_check_config_rule(radius "s/radius_m: 0.03 /radius_m: 0.19 /"
                           "master.mock.radius_m: scenario 'conical_pendulum' reaches [(]0.188375, 0.000130885, 0.0248[)] m")
endif()

# Every exception type derives from teleop::Error; typical throw sites are caught as one.
teleop_add_test(NAME error_base_test SOURCES error_base_test.cpp DEPS teleop_daemon LABELS unit)

# The daemon's non-real-time services (daemon/src/lib/services/).
add_subdirectory(services)

# What kept the tip / the orientation from its demand: status, counts, the journal's rate limit.
teleop_add_test(NAME daemon_ik_limit_report_test SOURCES ik_limit_report_test.cpp
                DEPS teleop_daemon LABELS unit)

# The tip-first IK in the daemon: a stylus turn into the wrist limit leaves the tip, is reported.
teleop_add_test(NAME daemon_tip_priority_test SOURCES daemon_tip_priority_test.cpp
                DEPS teleop_daemon LABELS integration TIMEOUT 300)
target_compile_definitions(daemon_tip_priority_test PRIVATE ${daemon_test_defs})

teleop_add_test(NAME daemon_fixture_test SOURCES daemon_fixture_test.cpp
                DEPS teleop_daemon LABELS integration)
target_compile_definitions(daemon_fixture_test PRIVATE ${daemon_test_defs})

# Random sequences of buttons, socket commands, faults and waits against the daemon in simulated
# time (RapidCheck); the seed and the case count are fixed here so the verdict is reproducible.
teleop_add_test(NAME daemon_operator_property_test SOURCES daemon_operator_property_test.cpp
                DEPS teleop_daemon rapidcheck rapidcheck_gtest LABELS integration TIMEOUT 900)
target_compile_definitions(daemon_operator_property_test PRIVATE ${daemon_test_defs})
set_tests_properties(daemon_operator_property_test PROPERTIES
                     ENVIRONMENT "RC_PARAMS=seed=20261225 max_success=200 max_size=80")
