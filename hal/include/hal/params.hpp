// SPDX-License-Identifier: Apache-2.0
#pragma once
// Backend selection and settings for camera, drive and range sensors.
#include <string>

#include "core/fields.hpp"

namespace followd::hal {

struct CameraSourceParams {
  std::string backend = "v4l2";          ///< v4l2 | replay | sim
  std::string device = "/dev/video0";    ///< V4L2 device node
  std::string pixel_format = "MJPG";     ///< YUYV | MJPG
  std::string replay_path;               ///< video file or OTB folder (backend = replay)
};

struct DriveParams {
  std::string backend = "canopen";       ///< canopen | modbus | sim
};

struct RangeParams {
  std::string backend = "gpio";          ///< gpio | sim | none
};

void describe(core::FieldVisitor& f, CameraSourceParams& p);
void describe(core::FieldVisitor& f, DriveParams& p);
void describe(core::FieldVisitor& f, RangeParams& p);

}  // namespace followd::hal
