// SPDX-License-Identifier: Apache-2.0
#pragma once
// The guider as every command runs it (`followd run`, `followd replay`,
// `followd sim`): the configured vision parts (app/guider_parts.hpp), the
// follow state machine (guider::VisionWorker), the product's servo law and
// stage, and the pipeline over the caller's devices. One construction, so
// the simulator and replay cannot drift from the daemon.
//
//   app::GuiderStack guider(cfg, {camera, drive, range, clock});
//   app::Pipeline& p = guider.pipeline();
//   p.bring_up(error); p.command(start); ... p.step() or p.start_threads(...)
#include "app/config.hpp"
#include "app/guider_parts.hpp"
#include "app/pipeline.hpp"
#include "guider/servo_law.hpp"
#include "guider/servo_stage.hpp"
#include "guider/vision_worker.hpp"

namespace followd::app {

/// Owns the stages; borrows the devices, which must outlive it.
class GuiderStack {
 public:
  GuiderStack(const Config& cfg, PipelineDevices devices);
  GuiderStack(const GuiderStack&) = delete;
  GuiderStack& operator=(const GuiderStack&) = delete;

  [[nodiscard]] Pipeline& pipeline() noexcept { return pipeline_; }
  /// The tracker, for display (its mask); only from the vision thread
  /// (a Pipeline frame observer) while the threads run.
  [[nodiscard]] const track::Tracker& tracker() const noexcept { return *parts_.tracker; }
  /// The re-detector, for its last pass's report (the simulator's trace);
  /// the same rule: only from a Pipeline frame observer or the vision thread.
  [[nodiscard]] const redetect::Redetector& redetector() const noexcept {
    return parts_.redetection->redetector();
  }
  /// Re-detection budget by a fixed cost model (Redetection::use_fixed_cost_budget).
  void use_fixed_cost_budget() noexcept { parts_.redetection->use_fixed_cost_budget(); }

 private:
  GuiderParts parts_;
  guider::VisionWorker vision_;
  guider::ServoControllerLaw law_;
  guider::ServoStage stage_;
  Pipeline pipeline_;
};

}  // namespace followd::app
