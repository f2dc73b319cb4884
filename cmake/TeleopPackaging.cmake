# CPack: `cpack -G DEB` in the build tree builds a Debian package.
set(CPACK_PACKAGE_NAME teleopd)
set(CPACK_PACKAGE_CONTACT "teleopd maintainers <teleopd@localhost>")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
include(CPack)
