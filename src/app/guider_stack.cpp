// SPDX-License-Identifier: Apache-2.0
#include "app/guider_stack.hpp"

#include <spdlog/spdlog.h>

#include "servo/framing.hpp"

namespace followd::app {

GuiderStack::GuiderStack(const Config& cfg, PipelineDevices devices)
    : parts_(make_guider_parts(cfg)),
      vision_(cfg.guider, cfg.camera, parts_.vision()),
      law_(servo_params(cfg), cfg.camera, cfg.robot),
      stage_(cfg.guider, law_),
      pipeline_(cfg.daemon, devices, vision_, stage_, law_.controller().period()) {
  // A warning, not a refusal: a set point the camera cannot frame still
  // follows (worse), and refusing would strand robots whose config worked.
  if (const std::string problem = servo::framing_problem(law_.controller(), cfg.camera); !problem.empty())
    spdlog::warn("config: {}", problem);
  parts_.warm_up({cfg.camera.width_px, cfg.camera.height_px});
}

}  // namespace followd::app
