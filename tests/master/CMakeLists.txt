# Master HAL tests (issue 4) and the Omni kinematic model (issue 3, control/).
teleop_add_test(NAME test_omni_kinematics SOURCES test_omni_kinematics.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME test_master_seqlock SOURCES test_master_seqlock.cpp
                DEPS teleop_hal_master LABELS unit TIMEOUT 120)

teleop_add_test(NAME test_mock_master
                SOURCES test_mock_master.cpp test_mock_scenarios.cpp test_mock_faults.cpp
                DEPS teleop_hal_master LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME test_replay_master SOURCES test_replay_master.cpp
                DEPS teleop_hal_master LABELS unit)

# The OpenHaptics backend's own source, built against the project's HD API stand-in.
add_library(teleop_hal_openhaptics_standin STATIC ${TELEOP_OPENHAPTICS_SOURCES}
            hd_standin/hd_standin.cpp)
target_include_directories(teleop_hal_openhaptics_standin SYSTEM PUBLIC
                           ${CMAKE_CURRENT_SOURCE_DIR}/hd_standin)
target_link_libraries(teleop_hal_openhaptics_standin PUBLIC teleop_control teleop_hal_can
                      PRIVATE teleop_warnings)
target_include_directories(teleop_hal_openhaptics_standin PUBLIC ${CMAKE_SOURCE_DIR}/hal/include)
teleop_add_test(NAME test_openhaptics_master SOURCES test_openhaptics_master.cpp
                DEPS teleop_hal_openhaptics_standin LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME test_probe_stats SOURCES test_probe_stats.cpp DEPS teleop_hal_master
                LABELS unit)
target_include_directories(test_probe_stats PRIVATE ${CMAKE_SOURCE_DIR}/tools/master_probe)
