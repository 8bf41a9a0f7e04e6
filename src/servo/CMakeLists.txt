# SPDX-License-Identifier: Apache-2.0
# Pure maths: Eigen only, no OpenCV, no threads (fmt for the start-up framing message).
followd_library(servo
  SOURCES params.cpp camera.cpp interaction.cpp diff_drive.cpp limiter.cpp controller.cpp obstacle_avoid.cpp trail.cpp framing.cpp
  PUBLIC_LIBS followd::core Eigen3::Eigen
  PRIVATE_LIBS fmt::fmt)
