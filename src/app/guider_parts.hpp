// SPDX-License-Identifier: Apache-2.0
#pragma once
// Builds the vision algorithms the guider's ports need (tracker, person
// detector, loss judge, re-acquirer) from the configuration, for `followd
// run`, `followd replay` and `followd sim` alike.
//
//   app::GuiderParts parts = app::make_guider_parts(cfg);
//   guider::VisionWorker vision(cfg.guider, cfg.camera, parts.vision());
#include <memory>

#include "app/config.hpp"
#include "guider/vision_worker.hpp"

namespace followd::app {

struct GuiderParts {
  std::unique_ptr<track::Tracker> tracker;
  std::unique_ptr<guider::PersonDetector> detector;  ///< may be null
  std::unique_ptr<guider::LossJudge> loss;           ///< may be null
  std::unique_ptr<guider::Reacquirer> reacquirer;    ///< may be null

  [[nodiscard]] guider::VisionParts vision() const {
    return {*tracker, detector.get(), loss.get(), reacquirer.get()};
  }
};

[[nodiscard]] GuiderParts make_guider_parts(const Config& cfg);

}  // namespace followd::app
