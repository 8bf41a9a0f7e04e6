// SPDX-License-Identifier: Apache-2.0
#pragma once
// The guider's two stages on fakes (a scripted tracker, a recording law), as
// the pipeline tests hand them to app::Pipeline.
#include "../guider/fakes.hpp"
#include "app/daemon_params.hpp"
#include "guider/servo_stage.hpp"
#include "guider/vision_worker.hpp"

namespace followd::app::testing {

struct FakeGuider {
  guider::testing::FakeTracker tracker;
  guider::testing::FakeLaw law;
  guider::GuiderParams gp;
  core::CameraParams cam;
  guider::VisionWorker vision{gp, cam, guider::VisionParts{tracker}};
  guider::ServoStage stage{gp, law};
  DaemonParams dp;
};

}  // namespace followd::app::testing
