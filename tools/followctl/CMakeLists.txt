# SPDX-License-Identifier: Apache-2.0
# followctl: command-line client of the daemon's control socket.
followd_executable(followctl SOURCES followctl.cpp LIBS followd::app)
install(TARGETS followctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
