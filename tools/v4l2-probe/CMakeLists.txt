# SPDX-License-Identifier: Apache-2.0
# followd-v4l2-probe: capture N frames from a V4L2 device with the followd
# backend and report what happened (used by the kernel tests against vivid).
followd_executable(followd-v4l2-probe SOURCES main.cpp
  LIBS followd::hal_linux CLI11::CLI11 nlohmann_json::nlohmann_json)
