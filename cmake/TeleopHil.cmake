# Hardware-in-the-loop tests inside user-mode Linux (see docs/testing.md and tests/hil/uml-run).
#
# teleop_add_hil_test(NAME <name> COMMAND <cmd> [args...] [TIMEOUT <s>] [MEM <size>]
#                     [MODULES <kernel module>...] [ENV <VAR=VALUE>...] [LABELS <extra label>...])
#
# Registers a ctest test labelled `hil` that boots user-mode Linux (host file system as read-only
# root, CAN modules loaded, vcan0 and vcan1 up with mtu 72) and runs <cmd> [args...] in it, in the
# build tree (CMAKE_BINARY_DIR). The test passes or fails with the command's exit status; when UML
# cannot run at all the harness exits 125 with a message saying why (never a silent skip).
# <cmd> may be a CMake target name (replaced by its file; the target must already be defined, as
# every library, tool and daemon target is when tests/ is processed). TIMEOUT (default 300 s) bounds boot +
# command + halt; ctest's own timeout is set 60 s higher so the harness reports the timeout itself.
# Inside the guest TELEOP_IN_UML=1 and TELEOP_UML_OUT names a host directory writable from the guest.
set(TELEOP_UML_RUN ${CMAKE_CURRENT_LIST_DIR}/../tests/hil/uml-run CACHE INTERNAL "UML harness")

function(teleop_add_hil_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT;MEM" "COMMAND;MODULES;ENV;LABELS" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_COMMAND)
    message(FATAL_ERROR "teleop_add_hil_test: NAME and COMMAND are required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "teleop_add_hil_test(${ARG_NAME}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  list(POP_FRONT ARG_COMMAND cmd)
  if(TARGET ${cmd})
    set(cmd $<TARGET_FILE:${cmd}>)
  endif()
  set(opts --timeout ${ARG_TIMEOUT} --chdir ${CMAKE_BINARY_DIR})
  if(ARG_MEM)
    list(APPEND opts --mem ${ARG_MEM})
  endif()
  foreach(m ${ARG_MODULES})
    list(APPEND opts --module ${m})
  endforeach()
  foreach(e ${ARG_ENV})
    list(APPEND opts --env ${e})
  endforeach()
  math(EXPR ctest_timeout "${ARG_TIMEOUT} + 60")
  add_test(NAME ${ARG_NAME} COMMAND ${TELEOP_UML_RUN} ${opts} -- ${cmd} ${ARG_COMMAND}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS "hil;${ARG_LABELS}" TIMEOUT ${ctest_timeout}
                       RESOURCE_LOCK teleop_uml_cpu)
endfunction()
