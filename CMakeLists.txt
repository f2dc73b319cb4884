cmake_minimum_required(VERSION 3.25)
project(teleopd VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "Real-time master-slave teleoperation control daemon")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TELEOP_BUILD_TESTS "Build the test suite" ON)
option(TELEOP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
# tests/fuzz: link the fuzz targets with libFuzzer (clang only, the `fuzz` preset). When OFF they
# are built with a plain driver that runs their committed inputs as ctest tests.
option(TELEOP_BUILD_FUZZERS "Link the tests/fuzz targets with libFuzzer (clang only)" OFF)
if(TELEOP_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TELEOP_BUILD_FUZZERS needs clang (libFuzzer): use the fuzz preset")
endif()
set(TELEOP_WITH_OPENHAPTICS AUTO CACHE STRING "Build the OpenHaptics master backend (AUTO|ON|OFF)")
set_property(CACHE TELEOP_WITH_OPENHAPTICS PROPERTY STRINGS AUTO ON OFF)

# ccache, when installed, shortens rebuilds (and builds of a second tree of the same sources).
find_program(TELEOP_CCACHE ccache)
if(TELEOP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TELEOP_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${TELEOP_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(TeleopModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_subdirectory(control)
add_subdirectory(hal)
add_subdirectory(daemon)
add_subdirectory(tools)

# The tests' packages (scripts/setup-deps, the full set) are needed only with TELEOP_BUILD_TESTS:
# the demo preset configures without them and builds teleopd and teleopctl only.
if(TELEOP_BUILD_TESTS)
  enable_testing()
  find_package(GTest)
  find_package(rapidcheck)  # Debian librapidcheck-dev: the stateful property tests
  if(NOT GTest_FOUND OR NOT rapidcheck_FOUND)
    message(FATAL_ERROR "TELEOP_BUILD_TESTS=ON needs GoogleTest and RapidCheck (libgtest-dev, "
                        "libgmock-dev, librapidcheck-dev): run scripts/setup-deps, or configure "
                        "without the tests (-DTELEOP_BUILD_TESTS=OFF, the demo preset)")
  endif()
  include(TeleopHil OPTIONAL)
  add_subdirectory(tests)
endif()

add_subdirectory(config)
add_subdirectory(systemd)
include(TeleopPackaging)
