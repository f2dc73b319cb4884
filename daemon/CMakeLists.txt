# daemon/: the 1 kHz loop, state machine, config, logging, systemd, control socket, recording.
# One library in five layers, each a source folder src/lib/<layer>/ (globbed recursively) and a
# header folder include/teleop/daemon/<layer>/; a layer includes only itself and the layers above
# it in this list (tests/lint/check_layers.py, docs/architecture.md "Layers"):
#   config   - the YAML configuration: keys, loader, reader, sections, validation, controller setup
#   loop     - the real-time loop: RtLoop, thread set-up, stop signals, timing histogram, loop stats
#   exchange - what the loop and the service threads hand each other: status snapshot, events,
#              commands and the command channel, fault reasons, fixture changes, telemetry record
#   services - non-real-time services: control socket and protocol, logging, recording, systemd
#              notifier and watchdog, service steps and their supervision
#   app      - TeleopApp and the parts of its cycle, bus setup, state machine, DaemonRunner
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
  add_executable(teleopctl src/teleopctl.cpp src/teleopctl_fixture.cpp src/teleopctl_losses.cpp
                           src/teleopctl_status.cpp)
  target_link_libraries(teleopctl PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json teleop_core
                                          teleop_warnings)
  # Only the header-only wire vocabulary (teleop/daemon/exchange/control_wire.hpp), not the daemon library.
  target_include_directories(teleopctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  install(TARGETS teleopctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
