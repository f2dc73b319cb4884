# daemon/: the 1 kHz loop, state machine, config, logging, systemd, control socket, recording.
# One library; its sources (src/lib, globbed recursively) are grouped by concern:
#   src/lib/app/      - TeleopApp: start-up, the cycle, published status, controller and bus set-up,
#                       state machine, event and status names
#   src/lib/config/   - the YAML configuration: key table, reader, sections, validation, errors
#   src/lib/loop/     - the real-time loop: periodic loop, thread set-up, timing histogram, signals
#   src/lib/services/ - non-real-time services: control socket and protocol, logging, recording,
#                       systemd notifier and watchdog, service steps and their supervision
# Public headers stay in include/teleop/daemon/.
teleop_add_library(NAME teleop_daemon DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/lib
                   PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
                   DEPS teleop_control teleop_hal yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json
                        PkgConfig::SYSTEMD Threads::Threads)
add_library(teleop::daemon ALIAS teleop_daemon)
# Where the loader looks for the installed config and robot models, and the source tree fallback.
target_compile_definitions(teleop_daemon PRIVATE
  TELEOP_SYSCONF_DIR="${CMAKE_INSTALL_FULL_SYSCONFDIR}"
  TELEOP_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/teleopd"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_VERSION="${PROJECT_VERSION}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(teleopd src/main.cpp)
  target_link_libraries(teleopd PRIVATE teleop_daemon CLI11::CLI11 teleop_warnings)
  target_compile_definitions(teleopd PRIVATE TELEOP_VERSION="${PROJECT_VERSION}")
  # CLI11's inlined string code trips GCC 12's -Wnull-dereference (a false positive in the header).
  set_source_files_properties(src/main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
  install(TARGETS teleopd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/teleopctl.cpp)
  add_executable(teleopctl src/teleopctl.cpp src/teleopctl_fixture.cpp src/teleopctl_losses.cpp)
  target_link_libraries(teleopctl PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json teleop_core
                                          teleop_warnings)
  # Only the header-only wire vocabulary (teleop/daemon/exchange/control_wire.hpp), not the daemon library.
  target_include_directories(teleopctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  install(TARGETS teleopctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
