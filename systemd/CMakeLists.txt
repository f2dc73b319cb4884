# Installs the systemd unit (configured with the install paths), the sysusers.d snippet and the
# systemd-networkd examples.
set(TELEOP_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR})
set(TELEOP_CONFIG_FILE ${CMAKE_INSTALL_FULL_SYSCONFDIR}/teleopd/teleopd.yaml)
set(TELEOP_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
set(TELEOP_NETWORKD_DIR ${CMAKE_INSTALL_FULL_DATADIR}/teleopd/networkd)
configure_file(teleopd.service.in ${CMAKE_CURRENT_BINARY_DIR}/teleopd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/teleopd.service DESTINATION lib/systemd/system)
install(FILES teleopd.sysusers DESTINATION lib/sysusers.d RENAME teleopd.conf)
file(GLOB netd CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/networkd/*)
if(netd)
  install(FILES ${netd} DESTINATION ${CMAKE_INSTALL_DATADIR}/teleopd/networkd)
endif()
install(FILES ${CMAKE_SOURCE_DIR}/docs/deployment.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)
