# Host unit tests of the CAN layer (label unit).
teleop_add_test(NAME can_bit_timing_test SOURCES can_bit_timing_test.cpp
                DEPS teleop_hal_can LABELS unit)
teleop_add_test(NAME can_codec_test SOURCES can_codec_test.cpp
                DEPS teleop_hal_can LABELS unit)
teleop_add_test(NAME in_memory_bus_test
                SOURCES in_memory_bus_test.cpp in_memory_bus_timing_test.cpp
                        in_memory_bus_thread_test.cpp
                DEPS teleop_hal_can LABELS unit ALLOC_COUNTER TIMEOUT 300)
teleop_add_test(NAME can_error_frame_test SOURCES can_error_frame_test.cpp
                DEPS teleop_hal_can LABELS unit)
# Runs on the host (label unit: "no CAN support" here, missing-interface error on a CAN kernel) and
# again inside UML (tests/hil: socketcan_open_error_hil).
teleop_add_test(NAME socketcan_open_error_test SOURCES socketcan_open_error_test.cpp
                DEPS teleop_hal_can LABELS unit)
teleop_add_test(NAME receive_stamp_converter_test SOURCES receive_stamp_converter_test.cpp
                DEPS teleop_hal_can LABELS unit)
