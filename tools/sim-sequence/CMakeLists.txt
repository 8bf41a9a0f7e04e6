# SPDX-License-Identifier: Apache-2.0
# followd-sim-sequence: renders a simulator scenario open loop (the camera
# stands at the robot's start pose) into an OTB-layout sequence, so
# followd-eval can score trackers on a target whose size changes a lot
# (a person walking away from a clipped close-up), frame by frame.
followd_executable(followd-sim-sequence SOURCES main.cpp LIBS followd::simworld CLI11::CLI11 fmt::fmt opencv_imgcodecs)
