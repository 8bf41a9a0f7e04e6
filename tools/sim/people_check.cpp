// SPDX-License-Identifier: Apache-2.0
#include "sim/people_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/geometry.hpp"
#include "redetect/detector.hpp"
#include "redetect/presence_check.hpp"
#include "sim/renderer.hpp"
#include "sim/world.hpp"

namespace followd::sim {

std::optional<PeopleCheckResult> check_person(const Scenario& background, const PersonSpec& person,
                                              const Placement& where, const app::Config& config,
                                              cv::Mat* image) {
  const Pose2 robot{background.robot.x_m, background.robot.y_m, core::deg_to_rad(background.robot.yaw_deg)};
  const core::CameraParams& cam = config.camera;
  const CameraPose pose = camera_pose(cam, robot);
  const Vec2 fwd{std::cos(pose.yaw_rad), std::sin(pose.yaw_rad)};
  const Vec2 left{-fwd.y, fwd.x};
  // Distance d along the axis from the camera, and s metres further on.
  const auto ahead = [&](double d) {
    return Waypoint{pose.position.x + d * fwd.x + where.lateral_m * left.x,
                    pose.position.y + d * fwd.y + where.lateral_m * left.y};
  };
  Scenario s = background;
  s.people.clear();
  PersonSpec p = person;
  p.role = "target";
  p.start_s = 0.0;
  p.laps = 1;
  const double away = where.facing_camera ? -1.0 : 1.0;
  double t = 0.0;
  if (where.speed_m_s > 0.0) {
    // Walked one whole cycle plus `phase` when passing the distance: in gait,
    // at the asked phase (PersonWalk: phase = walked / stride).
    const double walked = (1.0 + where.phase) * PersonWalk::kStride_m;
    Waypoint a = ahead(where.distance_m - away * walked), b = ahead(where.distance_m + away * 5.0);
    b.speed_m_s = where.speed_m_s;
    p.waypoints = {a, b};
    t = walked / where.speed_m_s;
  } else {
    Waypoint a = ahead(where.distance_m), b = ahead(where.distance_m + away * 5.0);
    a.pause_s = 60.0;
    p.waypoints = {a, b};
  }
  s.people = {p};
  s.duration_s = 60.0;
  const World world(s);
  Renderer renderer(world, cam);
  const PersonState state = world.person(0, t);
  const auto box = person_box(cam, pose, p, state);
  if (!box) return std::nullopt;
  PeopleCheckResult r;
  r.truth = *box;
  // person_box clips to the image: a box on an edge is a cut-off person.
  r.clipped = box->x_px < 0.5 || box->y_px < 0.5 || box->right_px() > cam.width_px - 0.5 ||
              box->bottom_px() > cam.height_px - 0.5;
  r.visibility = person_visibility(cam, pose, world, 0, t);
  if (r.visibility < 0.9) return std::nullopt;
  cv::Mat img;
  const auto t0 = std::chrono::steady_clock::now();
  renderer.render(robot, t, img);
  r.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  redetect::HogPeopleDetector hog(config.redetect.detector, config.redetect.rules.max_size_ratio);
  const redetect::PresenceCheck presence(config.redetect.loss, hog);
  std::vector<redetect::Detection> found;
  hog.detect(img, {presence.region(r.truth, img.size()), r.truth.h_px}, found);
  if (const redetect::Detection* d = presence.person_on(r.truth, found); d != nullptr) {
    r.presence = true;
    r.presence_box = d->box;
  }
  // A re-detection strip: the image width over the person's rows (the
  // re-detector's strips are narrower; the width shows false detections too).
  const int y0 = std::max(0, static_cast<int>(r.truth.y_px - 0.3 * r.truth.h_px));
  const int y1 = std::min(img.rows, static_cast<int>(r.truth.bottom_px() + 0.3 * r.truth.h_px));
  hog.detect(img, {cv::Rect(0, y0, img.cols, y1 - y0), r.truth.h_px}, found);
  // A hit by the presence check's own rule, each detection alone.
  for (const auto& d : found) {
    const bool on_person = presence.covers(r.truth, {d});
    r.strip = r.strip || on_person;
    r.strip_false += on_person ? 0 : 1;
    r.strip_best_iou = std::max(r.strip_best_iou, core::iou(d.box, r.truth));
  }
  if (image != nullptr) *image = img;
  return r;
}

}  // namespace followd::sim
