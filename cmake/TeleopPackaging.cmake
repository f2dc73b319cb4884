# CPack: `cpack -G DEB` in the build tree builds a Debian package of everything `cmake --install`
# installs. The package uses the configured install prefix, so the unit's ExecStart and --config
# paths match the files in the package. For a Debian-style layout (/usr/sbin, /etc/teleopd)
# configure with -DCMAKE_INSTALL_PREFIX=/usr (docs/deployment.md).
set(CPACK_PACKAGE_NAME teleopd)
set(CPACK_PACKAGE_VENDOR "teleopd")
set(CPACK_PACKAGE_CONTACT "teleopd maintainers <teleopd@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "teleopd reads a haptic master at 1 kHz, filters tremor, maps the motion onto a 6-DOF slave \
arm and drives its CiA 402 motor drives over SocketCAN. Runs as a systemd service (Type=notify, \
watchdog), controlled through teleopctl.")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils, systemd")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gnuplot-nox")

set(TELEOP_SYSUSERS_FILE ${CMAKE_INSTALL_PREFIX}/lib/sysusers.d/teleopd.conf)
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/postinst.in ${CMAKE_BINARY_DIR}/deb/postinst @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
set(extra ${CMAKE_BINARY_DIR}/deb/postinst)
# The configuration is a conffile (kept on upgrade) when it lives under /etc.
if(IS_ABSOLUTE "${CMAKE_INSTALL_SYSCONFDIR}" AND CMAKE_INSTALL_SYSCONFDIR MATCHES "^/etc")
  file(WRITE ${CMAKE_BINARY_DIR}/deb/conffiles "${CMAKE_INSTALL_SYSCONFDIR}/teleopd/teleopd.yaml\n")
  list(APPEND extra ${CMAKE_BINARY_DIR}/deb/conffiles)
endif()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${extra}")
include(CPack)
