# tests/fuzz: libFuzzer targets (docs/testing.md, "Fuzzing"). Each target is one
# LLVMFuzzerTestOneInput in fuzz_<name>.cpp with seeds in corpus/<name>/ and found crashes in
# regression/<name>/.
# - Normal build: each target is linked with fuzz_main.cpp (a plain driver) and ctest runs every
#   seed and regression input as fuzz_<name>_regression (label unit), so a crash once found stays
#   fixed in every build.
# - TELEOP_BUILD_FUZZERS (the `fuzz` preset, clang): linked with libFuzzer (-fsanitize=fuzzer);
#   scripts/fuzz runs them.
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})

# teleop_add_fuzz_target(NAME <name> DEPS ...): target fuzz_<name> from fuzz_<name>.cpp.
function(teleop_add_fuzz_target)
  cmake_parse_arguments(ARG "" "NAME" "DEPS" ${ARGN})
  set(target fuzz_${ARG_NAME})
  if(TELEOP_BUILD_FUZZERS)
    add_executable(${target} fuzz_${ARG_NAME}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${ARG_NAME}.cpp fuzz_main.cpp)
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} teleop_warnings)
  target_include_directories(${target} PRIVATE ${fuzz_dir})
  set(inputs ${fuzz_dir}/corpus/${ARG_NAME})
  if(EXISTS ${fuzz_dir}/regression/${ARG_NAME})
    list(APPEND inputs ${fuzz_dir}/regression/${ARG_NAME})
  endif()
  if(TELEOP_BUILD_FUZZERS)
    # libFuzzer runs the given files once each with -runs=0.
    add_test(NAME ${target}_regression COMMAND ${target} -runs=0 ${inputs})
  else()
    add_test(NAME ${target}_regression COMMAND ${target} ${inputs})
  endif()
  set_tests_properties(${target}_regression PROPERTIES LABELS "unit;fuzz" TIMEOUT 300)
endfunction()

teleop_add_fuzz_target(NAME config DEPS teleop_daemon)
target_compile_definitions(fuzz_config PRIVATE
                           TELEOP_FUZZ_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
teleop_add_fuzz_target(NAME replay_csv DEPS teleop_hal_master)
teleop_add_fuzz_target(NAME control_request DEPS teleop_daemon)
teleop_add_fuzz_target(NAME can_decoders DEPS teleop_hal_canopen teleop_hal_can)
teleop_add_fuzz_target(NAME drive_system DEPS teleop_hal_canopen teleop_hal_sim teleop_hal_can)
teleop_add_fuzz_target(NAME control_server DEPS teleop_daemon Threads::Threads)
# The tests' fake loop end (tests/daemon/services/fake_loop.hpp).
target_include_directories(fuzz_control_server PRIVATE ${CMAKE_SOURCE_DIR}/tests/daemon/services)
