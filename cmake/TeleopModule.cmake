# Helpers shared by every module of teleopd.

# Warnings for our own code (third-party headers come in as SYSTEM includes).
add_library(teleop_warnings INTERFACE)
target_compile_options(teleop_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Werror -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>)

# teleop_add_library(NAME <target> DIR <src dir> [PUBLIC_INCLUDE <dir>] [DEPS ...] [PRIVATE_DEPS ...])
# Builds a static library from every *.cpp under DIR (globbed, so parallel work on a module does not
# fight over one CMakeLists). Public headers live under <module>/include/teleop/<module>/.
function(teleop_add_library)
  cmake_parse_arguments(ARG "" "NAME;DIR;PUBLIC_INCLUDE" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${ARG_DIR}/*.cpp)
  add_library(${ARG_NAME} STATIC ${srcs})
  if(ARG_PUBLIC_INCLUDE)
    target_include_directories(${ARG_NAME} PUBLIC
      $<BUILD_INTERFACE:${ARG_PUBLIC_INCLUDE}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endif()
  target_include_directories(${ARG_NAME} PRIVATE ${ARG_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE teleop_warnings ${ARG_PRIVATE_DEPS})
endfunction()

# teleop_add_test(NAME <name> SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s] [ALLOC_COUNTER])
# One GoogleTest executable registered with ctest under the given labels (unit, integration, hil).
function(teleop_add_test)
  cmake_parse_arguments(ARG "ALLOC_COUNTER" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main
                                            teleop_warnings)
  target_include_directories(${ARG_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  if(ARG_ALLOC_COUNTER)
    target_link_libraries(${ARG_NAME} PRIVATE teleop_alloc_counter)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()

# Adds every immediate subdirectory of the current source dir that has a CMakeLists.txt.
function(teleop_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
