# systemd integration checks: unit verify + security exposure, networkd examples, .deb contents.
# The systemd-in-UML HIL test lives here too (uml_systemd_test.sh, label hil).
if(TARGET teleopd)
  add_test(NAME systemd_unit_check
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unit_check.sh ${CMAKE_BINARY_DIR}/systemd/teleopd.service
                   $<TARGET_FILE:teleopd> ${CMAKE_INSTALL_FULL_SBINDIR})
  set_tests_properties(systemd_unit_check PROPERTIES LABELS unit TIMEOUT 60)
endif()
add_test(NAME systemd_networkd_check
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/networkd_check.sh ${CMAKE_SOURCE_DIR}/systemd/networkd)
set_tests_properties(systemd_networkd_check PROPERTIES LABELS unit TIMEOUT 30)
if(TARGET teleopd AND TARGET teleopctl)
  add_test(NAME systemd_package_check
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_check.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(systemd_package_check PROPERTIES LABELS integration TIMEOUT 300)
endif()
