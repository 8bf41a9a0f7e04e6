# SPDX-License-Identifier: Apache-2.0
# followd-drive-sim: simulated CiA 402 drives as a separate process on a real
# SocketCAN interface (vcan0 in the qemu kernel tests).
followd_executable(followd-drive-sim SOURCES main.cpp LIBS followd::hal_sim followd::hal_linux CLI11::CLI11)
