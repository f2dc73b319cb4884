# HIL tests: run inside user-mode Linux through tests/hil/uml-run (cmake/TeleopHil.cmake).
if(NOT COMMAND teleop_add_hil_test)
  message(FATAL_ERROR "cmake/TeleopHil.cmake was not included: teleop_add_hil_test is missing")
endif()

# The harness really runs in the UML kernel, with vcan0/vcan1 (mtu 72) and the CAN modules.
teleop_add_hil_test(NAME hil_uml_environment
                    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-uml-env TIMEOUT 300)

# SocketCAN on vcan: round trips (classical, FD), filters, timestamps, error frames, open errors.
add_executable(socketcan_roundtrip_test socketcan_roundtrip_test.cpp)
target_link_libraries(socketcan_roundtrip_test PRIVATE teleop_hal_can teleop_alloc_counter
                                                       GTest::gtest GTest::gmock GTest::gtest_main
                                                       teleop_warnings)
teleop_add_hil_test(NAME hil_socketcan_roundtrip COMMAND socketcan_roundtrip_test TIMEOUT 300)

# The host unit test of open errors, inside UML: there the kernel has CAN, so it checks the
# missing-interface error.
if(TARGET socketcan_open_error_test)
  teleop_add_hil_test(NAME hil_socketcan_open_error COMMAND socketcan_open_error_test TIMEOUT 300)
endif()

# The harness itself, from the host: failures without a boot (unit) and with one (hil).
add_test(NAME uml_harness_selftest_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness-selftest quick)
set_tests_properties(uml_harness_selftest_quick PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME uml_harness_selftest_boot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness-selftest boot)
set_tests_properties(uml_harness_selftest_boot PROPERTIES LABELS hil TIMEOUT 900
                     RESOURCE_LOCK teleop_uml_cpu)

# The in-memory bus and SocketCAN give identical results for one scenario (filters, FD, RTR, ...).
add_executable(can_conformance_test can_conformance_test.cpp)
target_link_libraries(can_conformance_test PRIVATE teleop_hal_can GTest::gtest GTest::gtest_main
                                                   teleop_warnings)
teleop_add_hil_test(NAME hil_can_conformance COMMAND can_conformance_test TIMEOUT 300)
