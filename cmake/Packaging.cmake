# SPDX-License-Identifier: Apache-2.0
# Installation (FHS) and the Debian package.
#
#   cmake --install build --prefix /usr        # /usr/bin, /lib/systemd/system, /etc/followd
#   cmake --install build                      # /usr/local/... (config in /usr/local/etc/followd)
#   cd build && cpack -G DEB                   # followd_<version>_<arch>.deb
#
# The unit and the config directory depend on the prefix the install runs
# with (not the one configured), so one build tree serves both, and the .deb
# (CPack installs it with DESTDIR and prefix /usr) gets /usr/bin and /etc.
# An existing /etc/followd/followd.toml is never overwritten: `cmake --install`
# keeps it (and writes followd.toml.dist next to it); the .deb declares it a
# conffile, so dpkg asks instead of replacing an edited copy.

install(FILES ${PROJECT_SOURCE_DIR}/config/followd-sim.toml ${PROJECT_SOURCE_DIR}/config/followd.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/followd)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/cmake/debian/followd.sysusers
        DESTINATION lib/sysusers.d RENAME followd.conf)

set(FOLLOWD_UNIT_TEMPLATE ${PROJECT_SOURCE_DIR}/systemd/followd.service.in)
set(FOLLOWD_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/config/followd.toml)
set(_followd_install_code [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(FOLLOWD_CONFDIR "/etc/followd")
    set(followd_unitdir "/lib/systemd/system")
  else()
    set(FOLLOWD_CONFDIR "${CMAKE_INSTALL_PREFIX}/etc/followd")
    set(followd_unitdir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
  endif()
  set(FOLLOWD_BINDIR "${CMAKE_INSTALL_PREFIX}/bin")
  set(followd_stage "@PROJECT_BINARY_DIR@/followd-install")
  file(READ "@FOLLOWD_UNIT_TEMPLATE@" followd_unit)
  string(CONFIGURE "${followd_unit}" followd_unit @ONLY)
  file(WRITE "${followd_stage}/followd.service" "${followd_unit}")
  file(INSTALL "${followd_stage}/followd.service" DESTINATION "${followd_unitdir}")
  if(EXISTS "$ENV{DESTDIR}${FOLLOWD_CONFDIR}/followd.toml")
    message(STATUS "Keeping existing $ENV{DESTDIR}${FOLLOWD_CONFDIR}/followd.toml (new defaults: followd.toml.dist)")
    file(INSTALL "@FOLLOWD_DEFAULT_CONFIG@" DESTINATION "${FOLLOWD_CONFDIR}" RENAME followd.toml.dist)
  else()
    file(INSTALL "@FOLLOWD_DEFAULT_CONFIG@" DESTINATION "${FOLLOWD_CONFDIR}")
  endif()
]])
# Fill in the two source paths now; the ${...} are evaluated at install time.
string(CONFIGURE "${_followd_install_code}" _followd_install_code @ONLY)
install(CODE "${_followd_install_code}")

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "followd")
set(CPACK_PACKAGE_VENDOR "followd")
set(CPACK_PACKAGE_CONTACT "followd maintainers <dev@followd.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_INSTALL_PREFIX "/usr")  # with CPACK_SET_DESTDIR the install step uses this prefix
set(CPACK_SET_DESTDIR ON)  # so install(CODE) sees prefix /usr and puts config in /etc
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "misc")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # OpenCV, libgpiod, libmodbus, libsystemd... from the binaries
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd, init-system-helpers")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/cmake/debian/conffiles
    ${PROJECT_SOURCE_DIR}/cmake/debian/postinst
    ${PROJECT_SOURCE_DIR}/cmake/debian/prerm
    ${PROJECT_SOURCE_DIR}/cmake/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
