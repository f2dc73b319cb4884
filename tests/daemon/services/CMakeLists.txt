# Tests of the daemon services: logging, systemd notifier/watchdog, control socket, recording.
teleop_add_test(NAME services_log_test SOURCES log_test.cpp log_losses_test.cpp DEPS teleop_daemon
                LABELS unit
                ALLOC_COUNTER)
teleop_add_test(NAME services_systemd_notifier_test SOURCES systemd_notifier_test.cpp
                DEPS teleop_daemon LABELS unit)
teleop_add_test(NAME services_recorder_test SOURCES recorder_test.cpp recorder_lossless_test.cpp
                recorder_stall_test.cpp recorder_caps_test.cpp DEPS teleop_daemon
                LABELS unit ALLOC_COUNTER)
teleop_add_test(NAME services_control_protocol_test SOURCES control_protocol_test.cpp
                control_fixture_protocol_test.cpp fixture_spec_test.cpp DEPS teleop_daemon
                LABELS unit)
teleop_add_test(NAME services_control_server_test SOURCES control_server_test.cpp
                control_server_fixture_test.cpp DEPS teleop_daemon LABELS unit)
if(TARGET teleopctl)
  teleop_add_test(NAME services_teleopctl_test SOURCES teleopctl_test.cpp DEPS teleop_daemon
                  LABELS unit)
  target_compile_definitions(services_teleopctl_test PRIVATE
                             TELEOPCTL_PATH="$<TARGET_FILE:teleopctl>")
  add_dependencies(services_teleopctl_test teleopctl)
endif()
teleop_add_test(NAME services_service_steps_test SOURCES service_steps_test.cpp DEPS teleop_daemon
                LABELS unit)
target_compile_definitions(services_service_steps_test PRIVATE
                           TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
teleop_add_test(NAME services_control_server_stop_test SOURCES control_server_stop_test.cpp
                DEPS teleop_daemon LABELS unit)
teleop_add_test(NAME services_control_server_commands_test
                SOURCES control_server_commands_test.cpp control_server_roles_test.cpp
                DEPS teleop_daemon LABELS unit)
