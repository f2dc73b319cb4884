# tests/hal/sim: the in-process CiA 402 drive emulator (hal/src/sim): its object dictionary and the
# emulated bus that the drive layer runs on in the demo and the daemon's simulated-time tests.
set(sim_deps teleop_hal_sim teleop_hal_canopen teleop_hal_can teleop_control)

teleop_add_test(NAME sim_object_dictionary_test SOURCES object_dictionary_test.cpp
                DEPS ${sim_deps} LABELS unit)
teleop_add_test(NAME sim_emulated_bus_test SOURCES emulated_bus_test.cpp
                DEPS ${sim_deps} LABELS unit ALLOC_COUNTER)
