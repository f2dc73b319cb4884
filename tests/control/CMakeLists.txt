# Control-core tests: unit tests (fast) and closed-loop runs in simulated time (integration).
# OROCOS KDL is the independent oracle for kinematics.
find_package(orocos_kdl REQUIRED)

teleop_add_test(NAME control_servo_plant_test SOURCES servo_plant_test.cpp
                DEPS teleop_control LABELS unit)

teleop_add_test(NAME control_kinematics_test SOURCES kinematics_test.cpp so3_test.cpp
                DEPS teleop_control orocos-kdl LABELS unit)
# so3_test.cpp checks the private SO(3) logarithm (control/src/so3.hpp).
target_include_directories(control_kinematics_test PRIVATE ${CMAKE_SOURCE_DIR}/control/src)

teleop_add_test(NAME control_filters_test SOURCES filters_test.cpp
                DEPS teleop_control LABELS unit)

teleop_add_test(NAME control_closed_loop_test SOURCES closed_loop_test.cpp
                DEPS teleop_control LABELS integration)

teleop_add_test(NAME control_clutch_test SOURCES clutch_test.cpp
                DEPS teleop_control LABELS integration)

teleop_add_test(NAME control_singularity_test SOURCES singularity_test.cpp
                DEPS teleop_control LABELS integration)

teleop_add_test(NAME control_controller_test SOURCES controller_test.cpp
                DEPS teleop_control LABELS unit)

teleop_add_test(NAME control_allocation_test SOURCES allocation_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME control_robot_models_test SOURCES robot_models_test.cpp
                DEPS teleop_control yaml-cpp LABELS unit)
target_compile_definitions(control_robot_models_test PRIVATE
                           TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

teleop_add_test(NAME control_guard_test SOURCES guard_test.cpp
                DEPS teleop_control LABELS unit)

# The master's angular speed over a window and the rotation between two samples (closed forms).
teleop_add_test(NAME control_angular_speed_test SOURCES angular_speed_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

# Tremor attenuation vs voluntary lag of every shipped master filter on generated hands (the table
# of docs/control.md), checked against the closed forms of the linear filters.
teleop_add_test(NAME control_filter_tradeoff_test SOURCES filter_tradeoff_test.cpp
                DEPS teleop_control LABELS unit)

# The adaptive tremor canceller (EKF) on generated hands: attenuation, lag, error, overshoot,
# convergence, and its Jacobian against finite differences.
teleop_add_test(NAME control_tremor_canceller_test SOURCES tremor_canceller_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

# Servo latency compensation: motion tracker, reference predictor bounds, and the closed loop
# through the servo plant against the hand (paper scenarios, both feedback sources).
teleop_add_test(NAME control_latency_compensation_test SOURCES latency_compensation_test.cpp
                DEPS teleop_control LABELS integration)

# Every shipped master filter x latency compensation on/off against the generated hand: the table
# of docs/performance.md and the targets the shipped default is held to.
teleop_add_test(NAME control_hand_figures_test SOURCES hand_figures_test.cpp
                DEPS teleop_control LABELS integration TIMEOUT 600)

# Online servo-latency identification against JointServoPlant's closed-form latency.
teleop_add_test(NAME control_latency_estimator_test SOURCES latency_estimator_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

# Tip-first task-priority IK with the joint limits inside the solver: limit cases of both robots,
# random demands against the primary-only solution.
teleop_add_test(NAME control_priority_ik_test SOURCES priority_ik_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

teleop_add_test(NAME control_fixtures_test SOURCES fixtures_test.cpp
                DEPS teleop_control LABELS unit)

teleop_add_test(NAME control_fixture_loop_test SOURCES fixture_loop_test.cpp
                DEPS teleop_control LABELS integration)

# Haptic force rendering: the settings' rules, spring / deadband / clamp / ramp / rise
# limit, zero on inactive or invalid input, the passivity observer / controller on a delayed spring.
teleop_add_test(NAME control_haptic_renderer_test SOURCES haptic_renderer_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)

# The renderer against a mass-spring-damper hand holding the stylus (tests/control/hand_arm_model.hpp),
# 10 kHz, force held at 1 kHz, encoder-quantised reads: no sustained oscillation, passive, at rest.
teleop_add_test(NAME control_haptic_stability_test SOURCES haptic_stability_test.cpp
                DEPS teleop_control LABELS integration)

# The stages of TeleopController::step() (control/src/teleop_controller_*.hpp): translation
# reference and PD law, fixtures shortcuts and capture offset, orientation, IK with limits, slave
# filter, master filter / anchor / outputs through the public interface; closed forms and finite
# differences, allocation-free.
teleop_add_test(NAME control_step_stages_test
                SOURCES step_translation_test.cpp step_fixtures_test.cpp step_orientation_test.cpp
                        step_ik_test.cpp step_slave_filter_test.cpp step_master_anchor_test.cpp
                DEPS teleop_control LABELS unit ALLOC_COUNTER)
target_include_directories(control_step_stages_test PRIVATE ${CMAKE_SOURCE_DIR}/control/src)
