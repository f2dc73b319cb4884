# Tests of the daemon services: logging, systemd notifier/watchdog, control socket, recording.
teleop_add_test(NAME services_log_test SOURCES log_test.cpp DEPS teleop_daemon LABELS unit
                ALLOC_COUNTER)
teleop_add_test(NAME services_systemd_notifier_test SOURCES systemd_notifier_test.cpp
                DEPS teleop_daemon LABELS unit)
teleop_add_test(NAME services_recorder_test SOURCES recorder_test.cpp DEPS teleop_daemon
                LABELS unit ALLOC_COUNTER)
teleop_add_test(NAME services_control_server_test SOURCES control_server_test.cpp
                DEPS teleop_daemon LABELS unit)
