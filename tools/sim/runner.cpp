// SPDX-License-Identifier: Apache-2.0
#include "sim/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "hal/sim/range_sensor.hpp"

namespace followd::sim {
namespace {

// Ground-truth thresholds (documented in the README's Simulator section).
constexpr double kOnTargetIou = 0.3;      // tracking box counts as the target
constexpr double kOffTargetIou = 0.1;     // below this it is not the target
constexpr double kInView = 0.3;           // visible body fraction counted as "in view"
constexpr double kOutOfView = 0.15;       // below this an out-of-view event starts
constexpr double kBackInView = 0.5;       // above this the person is back
constexpr double kReturnWindow_s = 5.0;   // goal: comebacks within 5 s must be recovered
constexpr double kRecoverWindow_s = 5.0;  // after coming back, tracking on target within this
constexpr double kCollision_m = 0.3;      // clearance from the robot centre under this = contact

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(
      std::clamp(p * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
  return v[i];
}

struct OutOfViewEvent {
  double start_s = 0.0;
  double back_s = -1.0;       ///< when visible again (-1: never)
  double recovered_s = -1.0;  ///< when tracked on target again after back_s (-1: not)
};

/// Accumulates everything the metrics JSON reports.
class Recorder {
 public:
  Recorder(double follow_m, double band_m) : follow_m_(follow_m), band_m_(band_m) {}

  void tick(double t, const Pose2& robot, Vec2 camera, Vec2 target, double obstacle_clear,
            double people_clear, double body_speed, double dt) {
    const double d = std::hypot(target.x - camera.x, target.y - camera.y);
    distances_.push_back(d);
    if (std::abs(d - follow_m_) <= band_m_) ++in_band_;
    ++ticks_;
    min_obstacle_ = std::min(min_obstacle_, obstacle_clear);
    min_people_ = std::min(min_people_, people_clear);
    const bool contact = std::min(obstacle_clear, people_clear) < kCollision_m;
    if (contact && !in_contact_) ++collisions_;
    in_contact_ = contact;
    if (have_prev_) {
      path_m_ += std::hypot(robot.x_m - prev_.x_m, robot.y_m - prev_.y_m);
      const double accel = (body_speed - prev_speed_) / dt;
      peak_accel_ = std::max(peak_accel_, std::abs(accel));
      if (have_accel_) peak_jerk_ = std::max(peak_jerk_, std::abs(accel - prev_accel_) / dt);
      prev_accel_ = accel;
      have_accel_ = true;
    }
    prev_ = robot;
    prev_speed_ = body_speed;
    have_prev_ = true;
    (void)t;
  }

  /// One camera frame: ground truth against the guider's measurement.
  void frame(double t, const core::Measurement& m, const std::optional<core::Box>& target_box,
             const std::vector<std::optional<core::Box>>& other_boxes, double visibility) {
    ++frames_;
    if (visibility >= kInView) ++in_view_frames_;
    const bool tracking = m.state == core::TargetState::kTracking;
    const double iou_target = target_box ? core::iou(m.box, *target_box) : 0.0;
    double iou_other = 0.0;
    for (const auto& b : other_boxes)
      if (b) iou_other = std::max(iou_other, core::iou(m.box, *b));
    const bool on_target = tracking && iou_target >= kOnTargetIou;
    if (tracking) {
      ++tracking_frames_;
      if (on_target) ++on_target_frames_;
      if (iou_target < kOffTargetIou) {
        ++off_target_frames_;
        if (iou_other >= kOnTargetIou) ++distractor_frames_;
      }
    }
    // Lost / recovered transitions of the guider's own state.
    if (prev_tracking_ && m.state == core::TargetState::kLost) {
      ++lost_events_;
      awaiting_recovery_ = true;
    }
    if (awaiting_recovery_ && on_target) {
      ++recovered_events_;
      awaiting_recovery_ = false;
    }
    prev_tracking_ = tracking;
    // Ground-truth out-of-view events.
    if (!out_of_view_ && visibility < kOutOfView && frames_ > 15) {
      out_of_view_ = true;
      events_.push_back({t, -1.0, -1.0});
    } else if (out_of_view_) {
      OutOfViewEvent& e = events_.back();
      if (e.back_s < 0.0 && visibility >= kBackInView) e.back_s = t;
      if (e.back_s >= 0.0 && e.recovered_s < 0.0 && on_target) e.recovered_s = t;
      // The event closes once recovered, or when the recovery window has passed.
      if (e.back_s >= 0.0 && (e.recovered_s >= 0.0 || t - e.back_s > kRecoverWindow_s)) out_of_view_ = false;
    }
  }

  [[nodiscard]] nlohmann::json json(double sim_s, double wall_s) const {
    double sum = 0.0;
    for (double d : distances_) sum += d;
    nlohmann::json events = nlohmann::json::array();
    int short_events = 0, short_recovered = 0;
    for (const auto& e : events_) {
      const double away = e.back_s >= 0.0 ? e.back_s - e.start_s : -1.0;
      const bool short_one = away >= 0.0 && away <= kReturnWindow_s;
      const bool recovered = e.recovered_s >= 0.0;
      short_events += short_one ? 1 : 0;
      short_recovered += short_one && recovered ? 1 : 0;
      events.push_back({{"start_s", e.start_s},
                        {"out_of_view_s", away},
                        {"recovered", recovered},
                        {"recovery_s", recovered ? e.recovered_s - e.back_s : -1.0}});
    }
    const auto frac = [](std::size_t a, std::size_t b) {
      return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
    };
    return {
        {"within_band", frac(in_band_, ticks_)},
        {"band_m", {follow_m_ - band_m_, follow_m_ + band_m_}},
        {"collisions", collisions_},
        {"distractor_frames", distractor_frames_},
        {"off_target_frames", off_target_frames_},
        {"tracking_frames", tracking_frames_},
        {"on_target_frames", on_target_frames_},
        {"frames", frames_},
        {"in_view", frac(in_view_frames_, frames_)},
        {"lost_events", lost_events_},
        {"recovered_events", recovered_events_},
        {"out_of_view_events", events},
        {"short_out_of_view_events", short_events},
        {"short_out_of_view_recovered", short_recovered},
        {"distance_mean_m", distances_.empty() ? 0.0 : sum / static_cast<double>(distances_.size())},
        {"distance_p95_m", percentile(distances_, 0.95)},
        {"distance_max_m", percentile(distances_, 1.0)},
        {"min_clearance_obstacles_m", min_obstacle_},
        {"min_clearance_people_m", min_people_},
        {"peak_accel_m_s2", peak_accel_},
        {"peak_jerk_m_s3", peak_jerk_},
        {"path_m", path_m_},
        {"sim_seconds", sim_s},
        {"wall_seconds", wall_s},
        {"speedup", wall_s > 0.0 ? sim_s / wall_s : 0.0},
    };
  }

  [[nodiscard]] int lost_events() const noexcept { return lost_events_; }

 private:
  double follow_m_, band_m_;
  std::vector<double> distances_;
  std::size_t ticks_ = 0, in_band_ = 0;
  std::size_t frames_ = 0, in_view_frames_ = 0, tracking_frames_ = 0, on_target_frames_ = 0;
  std::size_t off_target_frames_ = 0, distractor_frames_ = 0;
  int lost_events_ = 0, recovered_events_ = 0, collisions_ = 0;
  bool prev_tracking_ = false, awaiting_recovery_ = false, in_contact_ = false, out_of_view_ = false;
  std::vector<OutOfViewEvent> events_;
  double min_obstacle_ = std::numeric_limits<double>::infinity();
  double min_people_ = std::numeric_limits<double>::infinity();
  double peak_accel_ = 0.0, peak_jerk_ = 0.0, path_m_ = 0.0;
  Pose2 prev_;
  double prev_speed_ = 0.0, prev_accel_ = 0.0;
  bool have_prev_ = false, have_accel_ = false;
};

void draw_box(cv::Mat& img, const core::Box& b, const cv::Scalar& colour, int thickness) {
  cv::rectangle(img, cv::Rect2d(b.x_px, b.y_px, b.w_px, b.h_px), colour, thickness);
}

}  // namespace

void write_plot(const std::string& path, const World& world, const Trajectories& paths) {
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  auto grow = [&](Vec2 p) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  };
  for (const auto& p : paths.robot) grow(p);
  for (const auto& p : paths.target) grow(p);
  for (const auto& s : world.segments()) grow(s.a), grow(s.b);
  x0 -= 2, y0 -= 2, x1 += 2, y1 += 2;
  const int size = 1000;
  const double scale = size / std::max(x1 - x0, y1 - y0);
  const int w = static_cast<int>((x1 - x0) * scale) + 1, h = static_cast<int>((y1 - y0) * scale) + 1;
  cv::Mat img(h + 40, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](Vec2 p) {
    return cv::Point(static_cast<int>((p.x - x0) * scale), static_cast<int>((y1 - p.y) * scale) + 40);
  };
  for (const auto& s : world.segments()) cv::line(img, px(s.a), px(s.b), cv::Scalar(60, 60, 60), 2);
  auto polyline = [&](const std::vector<Vec2>& pts, const cv::Scalar& c, int thick) {
    for (std::size_t i = 1; i < pts.size(); ++i) cv::line(img, px(pts[i - 1]), px(pts[i]), c, thick);
  };
  for (const auto& o : paths.others) polyline(o, cv::Scalar(180, 180, 180), 1);
  polyline(paths.target, cv::Scalar(200, 80, 0), 2);
  polyline(paths.robot, cv::Scalar(0, 0, 220), 1);
  for (const auto& p : paths.lost_at)
    cv::drawMarker(img, px(p), cv::Scalar(0, 160, 255), cv::MARKER_TILTED_CROSS, 10, 2);
  cv::putText(img,
              fmt::format("{}: target (blue), robot (red), others (grey), lost (orange x); 10 m bar",
                          world.scenario().name),
              {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  const int bar = static_cast<int>(10.0 * scale);
  cv::line(img, {w - bar - 10, 30}, {w - 10, 30}, cv::Scalar(0, 0, 0), 3);
  cv::imwrite(path, img);
}

RunResult run_scenario(const Scenario& scenario, const SimConfig& config, const GuiderFactory& make_guider,
                       const RunOptions& options) {
  const core::CameraParams& camera = config.camera;
  const core::RobotParams& robot = config.robot;
  const World world(scenario);
  Renderer renderer(world, camera);
  DiffDrivePlant plant(scenario.robot, robot, static_cast<std::uint32_t>(scenario.seed) + 7u);
  hal::sim::SteppedClock clock;
  const SimTime time{clock, clock.now()};
  WorldCamera cam(renderer, plant, time);
  PlantDrive drive(plant, clock);
  hal::sim::SimRangeSensor range(config.range, clock, [&](std::size_t i, core::Timestamp) {
    return ultrasonic_truth(world, plant, i, time.now_s());
  });
  SimDevices devices{clock, cam, drive, range, world, plant, time};
  std::unique_ptr<SteppedGuider> guider = make_guider(devices);

  // Start the follow the way the control interface does: with the target's
  // box in the first frame (its known position projected into the camera).
  const std::size_t target = world.target_index();
  const auto first_box = person_box(camera, camera_pose(camera, plant.pose()), scenario.people[target],
                                    world.person(target, 0.0));
  if (!first_box || !guider->start(*first_box))
    throw std::runtime_error("scenario '" + scenario.name + "': the target is not in the first frame");

  cv::VideoWriter video;
  if (!options.video_path.empty()) {
    video.open(options.video_path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), camera.rate_hz,
               {camera.width_px, camera.height_px});
    if (!video.isOpened()) throw std::runtime_error("cannot write video " + options.video_path);
  }

  Recorder rec(config.follow_distance_m, config.follow_band_m);
  RunResult result;
  result.paths.others.resize(world.person_count() - 1);
  const auto wall_start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const double dt = options.servo_period_s;
  const auto steps = static_cast<std::int64_t>(std::ceil(world.duration_s() / dt));
  std::uint64_t last_seq = 0;
  int last_lost = 0;
  for (std::int64_t k = 0; k < steps; ++k) {
    guider->step();  // at time k*dt: frame if due, servo tick
    const double t = time.now_s();
    const core::Measurement m = guider->measurement();
    const CameraPose pose = camera_pose(camera, plant.pose());
    const Vec2 cam_xy{pose.position.x, pose.position.y};
    const Vec2 robot_xy{plant.pose().x_m, plant.pose().y_m};
    const PersonState ts = world.person(target, t);
    if (cam.last_frame().seq != last_seq) {  // a frame was captured in this step
      last_seq = cam.last_frame().seq;
      std::vector<std::optional<core::Box>> others;
      for (std::size_t i = 0; i < world.person_count(); ++i)
        if (i != target) others.push_back(person_box(camera, pose, scenario.people[i], world.person(i, t)));
      const auto tbox = person_box(camera, pose, scenario.people[target], ts);
      rec.frame(t, m, tbox, others, person_visibility(camera, pose, world, target, t));
      if (rec.lost_events() != last_lost) {
        last_lost = rec.lost_events();
        result.paths.lost_at.push_back(robot_xy);
      }
      if (video.isOpened()) {
        cv::Mat img = cam.last_frame().image.clone();
        if (tbox) draw_box(img, *tbox, cv::Scalar(255, 128, 0), 1);
        for (const auto& b : others)
          if (b) draw_box(img, *b, cv::Scalar(0, 200, 255), 1);
        if (m.state != core::TargetState::kNone)
          draw_box(img, m.box,
                   m.state == core::TargetState::kTracking ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255),
                   2);
        cv::putText(img,
                    fmt::format("t {:.1f} s  {}  d {:.2f} m", t, guider->state_name(),
                                std::hypot(ts.position.x - cam_xy.x, ts.position.y - cam_xy.y)),
                    {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 2);
        video.write(img);
      }
    }
    const core::WheelCommand w = plant.wheel_speed();
    rec.tick(t, plant.pose(), cam_xy, ts.position, world.obstacle_clearance_m(robot_xy),
             world.people_clearance_m(robot_xy, t),
             0.5 * robot.wheel_radius_m * (w.left_rad_s + w.right_rad_s), dt);
    if (k % 10 == 0) {  // 10 Hz trajectory samples for the plot
      result.paths.robot.push_back(robot_xy);
      result.paths.target.push_back(ts.position);
      std::size_t j = 0;
      for (std::size_t i = 0; i < world.person_count(); ++i)
        if (i != target) result.paths.others[j++].push_back(world.person(i, t).position);
    }
    // Advance the world one servo period; the plant moves under the last command.
    clock.advance(core::from_seconds(dt));
    plant.step(dt);
    if (options.speed > 0.0) {
      const auto due =
          wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(static_cast<double>(k + 1) * dt / options.speed));
      std::this_thread::sleep_until(due);
    }
    if (options.progress && k > 0 && k % 1000 == 0)
      options.progress(fmt::format("t {:6.0f} s  {}  distance {:.2f} m", t, guider->state_name(),
                                   std::hypot(ts.position.x - cam_xy.x, ts.position.y - cam_xy.y)));
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.metrics = rec.json(static_cast<double>(steps) * dt, wall_s);
  result.metrics["scenario"] = scenario.name;
  // Process CPU time (all threads): the machine is shared, so wall time alone misleads.
  result.metrics["cpu_seconds"] = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (!options.plot_path.empty()) write_plot(options.plot_path, world, result.paths);
  return result;
}

}  // namespace followd::sim
