# hal/: hardware abstraction. Six libraries, one per concern; public headers of each in
# include/teleop/hal/<folder>/ (core, io, can, master, canopen, sim):
#   teleop_hal_core    - what the others share: clock, seqlock, SPSC ring               (src/core)
#   teleop_hal_io      - bounded reading of input files (config, robot, replay)        (src/io)
#   teleop_hal_can     - CAN channel interface, SocketCAN and in-memory buses, the bus
#                        backends and the SocketCAN factory                            (src/can)
#   teleop_hal_master  - master (haptic) device interface and backends                  (src/master)
#   teleop_hal_canopen - CiA 301 services, CiA 402 drive logic, joint mapping, budget   (src/canopen)
#   teleop_hal_sim     - emulated CiA 402 drives and the emulated CAN backend (`memory`) (src/sim)
set(hal_include ${CMAKE_CURRENT_SOURCE_DIR}/include)

teleop_add_library(NAME teleop_hal_core DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/core
                   PUBLIC_INCLUDE ${hal_include})
add_library(teleop::hal_core ALIAS teleop_hal_core)

teleop_add_library(NAME teleop_hal_io DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/io
                   PUBLIC_INCLUDE ${hal_include} DEPS teleop_core)
add_library(teleop::hal_io ALIAS teleop_hal_io)

teleop_add_library(NAME teleop_hal_can DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/can
                   PUBLIC_INCLUDE ${hal_include} DEPS teleop_hal_core teleop_core Threads::Threads)
add_library(teleop::hal_can ALIAS teleop_hal_can)

teleop_add_library(NAME teleop_hal_master DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/master
                   PUBLIC_INCLUDE ${hal_include}
                   DEPS teleop_core teleop_hal_core teleop_hal_io Threads::Threads
                   PRIVATE_DEPS yaml-cpp)
add_library(teleop::hal_master ALIAS teleop_hal_master)

teleop_add_library(NAME teleop_hal_canopen DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen
                   PUBLIC_INCLUDE ${hal_include}
                   DEPS teleop_hal_can teleop_core Threads::Threads)
add_library(teleop::hal_canopen ALIAS teleop_hal_canopen)

teleop_add_library(NAME teleop_hal_sim DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/sim
                   PUBLIC_INCLUDE ${hal_include}
                   DEPS teleop_hal_canopen teleop_hal_can teleop_control Threads::Threads)
add_library(teleop::hal_sim ALIAS teleop_hal_sim)

# The OpenHaptics backend (see docs/master-hal.md). Its source lives in src/openhaptics/ and is
# compiled only when the SDK is found, or against the test stand-in in tests/.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/openhaptics/CMakeLists.txt)
  add_subdirectory(src/openhaptics)
endif()

add_library(teleop_hal INTERFACE)
target_link_libraries(teleop_hal INTERFACE teleop_hal_core teleop_hal_io teleop_hal_can teleop_hal_master
                                            teleop_hal_canopen teleop_hal_sim)
add_library(teleop::hal ALIAS teleop_hal)
