# Master HAL tests and the Omni kinematic model (hal/master).
teleop_add_test(NAME omni_kinematics_test SOURCES omni_kinematics_test.cpp
                DEPS teleop_hal_master LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME master_seqlock_test SOURCES master_seqlock_test.cpp
                DEPS teleop_hal_master LABELS unit TIMEOUT 120)

teleop_add_test(NAME mock_master_test
                SOURCES mock_master_test.cpp mock_scenarios_test.cpp mock_faults_test.cpp
                DEPS teleop_hal_master LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME replay_master_test SOURCES replay_master_test.cpp
                DEPS teleop_hal_master LABELS unit)

teleop_add_test(NAME force_shaper_test SOURCES force_shaper_test.cpp
                DEPS teleop_hal_master LABELS unit)

# The OpenHaptics backend's own source, built against the project's HD API stand-in.
add_library(teleop_hal_openhaptics_standin STATIC ${TELEOP_OPENHAPTICS_SOURCES}
            hd_standin/hd_standin.cpp)
target_include_directories(teleop_hal_openhaptics_standin SYSTEM PUBLIC
                           ${CMAKE_CURRENT_SOURCE_DIR}/hd_standin)
target_link_libraries(teleop_hal_openhaptics_standin PUBLIC teleop_control teleop_hal_core
                      PRIVATE teleop_warnings)
target_include_directories(teleop_hal_openhaptics_standin PUBLIC ${CMAKE_SOURCE_DIR}/hal/include)
teleop_add_test(NAME openhaptics_master_test SOURCES openhaptics_master_test.cpp
                DEPS teleop_hal_openhaptics_standin LABELS unit ALLOC_COUNTER)

# Force recording of the generated backends (mock, replay): clamped, stamped, preallocated,
# non-finite commands counted.
teleop_add_test(NAME force_record_test SOURCES force_record_test.cpp
                DEPS teleop_hal_master LABELS unit ALLOC_COUNTER)
