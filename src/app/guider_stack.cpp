// SPDX-License-Identifier: Apache-2.0
#include "app/guider_stack.hpp"

namespace followd::app {

GuiderStack::GuiderStack(const Config& cfg, PipelineDevices devices)
    : parts_(make_guider_parts(cfg)),
      vision_(cfg.guider, cfg.camera, parts_.vision()),
      law_(servo_params(cfg), cfg.camera, cfg.robot),
      stage_(cfg.guider, law_),
      pipeline_(cfg.daemon, devices, vision_, stage_) {
  parts_.warm_up({cfg.camera.width_px, cfg.camera.height_px});
}

}  // namespace followd::app
