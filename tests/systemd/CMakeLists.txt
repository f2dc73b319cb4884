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

# teleopd.service under a real systemd booted inside user-mode Linux. Fails (never
# skips) when UML cannot run. The unit is the configured one with ExecStart pointing into the
# build tree and --config at /etc/teleopd/teleopd.yaml in the guest, where uml-systemd-run installs
# teleopd-uml.yaml: the default 1 kHz config overruns every cycle in UML (~42 us per syscall,
# clock_gettime included; see the comment in teleopd-uml.yaml).
if(TARGET teleopd AND TARGET drivesim)
  set(hil_unit ${CMAKE_CURRENT_BINARY_DIR}/hil/teleopd.service)
  # A build tree under /tmp is invisible behind the unit's PrivateTmp=yes: only then the test's copy
  # of the unit runs without it (every other hardening setting stays as shipped).
  # The binary goes into the guest at its install path (--root-file), so the unit's ExecStart stays.
  string(REGEX REPLACE "^/" "" hil_sbin "${CMAKE_INSTALL_FULL_SBINDIR}")
  # drivesim too: the systemd guest does not see every directory of a build tree under /tmp.
  string(REGEX REPLACE "^/" "" hil_bin "${CMAKE_INSTALL_FULL_BINDIR}")
  set(hil_private_tmp "")
  if(CMAKE_BINARY_DIR MATCHES "^/tmp/")
    set(hil_private_tmp "s|^PrivateTmp=yes|PrivateTmp=no|\n")
  endif()
  file(GENERATE OUTPUT ${hil_unit}.sed CONTENT
       "s|${CMAKE_INSTALL_FULL_SYSCONFDIR}/teleopd/teleopd.yaml|/etc/teleopd/teleopd.yaml|g\n${hil_private_tmp}")
  # The guest sees the build tree (bound read-write) but, when the source tree sits under /tmp, not
  # the source tree (the systemd guest's /tmp is its own), so the test script runs from a copy.
  configure_file(systemd_hil_test.sh ${CMAKE_CURRENT_BINARY_DIR}/systemd_hil_test.sh COPYONLY)
  add_test(NAME systemd_uml_hil_test
           COMMAND sh -c "mkdir -p ${CMAKE_CURRENT_BINARY_DIR}/hil && sed -f ${hil_unit}.sed ${CMAKE_BINARY_DIR}/systemd/teleopd.service > ${hil_unit} && exec ${CMAKE_CURRENT_SOURCE_DIR}/uml-systemd-run --unit ${hil_unit} --etc-file ${CMAKE_CURRENT_SOURCE_DIR}/teleopd-uml.yaml teleopd/teleopd.yaml --etc-file ${CMAKE_CURRENT_SOURCE_DIR}/teleopd-uml-vcan.yaml teleopd/teleopd-vcan.yaml --etc-file ${CMAKE_SOURCE_DIR}/config/robots/puma560_like.yaml teleopd/robots/puma560_like.yaml --etc-file ${CMAKE_SOURCE_DIR}/config/robots/puncture_arm.yaml teleopd/robots/puncture_arm.yaml --root-file $<TARGET_FILE:teleopd> ${hil_sbin}/teleopd --root-file $<TARGET_FILE:drivesim> ${hil_bin}/drivesim --timeout 400 -- ${CMAKE_CURRENT_BINARY_DIR}/systemd_hil_test.sh /${hil_bin}/drivesim")
  set_tests_properties(systemd_uml_hil_test PROPERTIES LABELS hil TIMEOUT 460)
endif()
