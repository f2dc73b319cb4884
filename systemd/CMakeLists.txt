# Installs the systemd unit and the networkd examples.
file(GLOB units CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.service)
if(units)
  install(FILES ${units} DESTINATION lib/systemd/system)
endif()
file(GLOB netd CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/networkd/*)
if(netd)
  install(FILES ${netd} DESTINATION ${CMAKE_INSTALL_DATADIR}/teleopd/networkd)
endif()
