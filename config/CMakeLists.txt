# Installs the default configuration and the robot models.
install(FILES teleopd.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/teleopd OPTIONAL)
install(DIRECTORY robots examples DESTINATION ${CMAKE_INSTALL_DATADIR}/teleopd OPTIONAL)
