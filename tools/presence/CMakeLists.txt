# SPDX-License-Identifier: Apache-2.0
# The presence check's hit rate on ground-truth boxes (people) and on
# background boxes beside them, and the false losses a period/miss count gives.
followd_executable(followd-presence-eval SOURCES main.cpp
  LIBS followd::redetect followd::eval followd::simworld opencv_imgcodecs CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
