// SPDX-License-Identifier: Apache-2.0
#include "sim/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <numbers>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "app/guider_stack.hpp"
#include "core/geometry.hpp"
#include "hal/sim/noise_stream.hpp"
#include "hal/sim/range_sensor.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "sim/metrics.hpp"

namespace followd::sim {
namespace {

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

namespace {

// Where RunOptions::start_s puts the robot: on the target's own path (so
// clear of walls she walked past) where she last was `distance_m` away
// before `t_s`, facing her. Throws when she has not walked that far yet or
// the spot leaves the robot's body no room.
RobotSimSpec start_behind_target(const World& world, double t_s, double distance_m) {
  constexpr double kStepBack_s = 0.05;
  const PersonWalk& walk = world.walk(world.target_index());
  const Vec2 now = walk.at(t_s).position;
  for (double t = t_s - kStepBack_s; t >= 0.0; t -= kStepBack_s) {
    const Vec2 p = walk.at(t).position;
    if (std::hypot(now.x - p.x, now.y - p.y) < distance_m) continue;
    RobotSimSpec spec = world.scenario().robot;
    spec.x_m = p.x;
    spec.y_m = p.y;
    spec.yaw_deg = core::rad_to_deg(std::atan2(now.y - p.y, now.x - p.x));
    if (world.obstacle_clearance_m(p) <= spec.body_radius_m)
      throw std::runtime_error(
          fmt::format("--start-at {:.1f}: the start pose ({:.2f}, {:.2f}) m behind the "
                      "target leaves the robot's body no room",
                      t_s, p.x, p.y));
    return spec;
  }
  throw std::runtime_error(
      fmt::format("--start-at {:.1f}: the target has not yet walked {:.1f} m by then", t_s, distance_m));
}

}  // namespace

std::string budget_mode(const RunOptions& options) {
  return options.wall_clock_budget ? "wall clock (the daemon's; decisions vary with the machine's load)"
                                   : redetect::FixedCostModel::describe();
}

RunResult run_scenario(const Scenario& scenario, const app::Config& config, const RunOptions& options) {
  const core::CameraParams& camera = config.camera;
  const core::RobotParams& robot = config.robot;
  World world(scenario);
  if (options.start_s < 0.0 || options.start_s >= world.duration_s())
    throw std::runtime_error(fmt::format("--start-at {:.1f}: outside scenario '{}' (0 to {:.1f} s)",
                                         options.start_s, scenario.name, world.duration_s()));
  const double start_s = options.start_s;
  if (options.until_s > 0.0 && options.until_s <= start_s)
    throw std::runtime_error(
        fmt::format("--until {:.1f} is not after --start-at {:.1f}", options.until_s, start_s));
  const RobotSimSpec robot_start =
      start_s > 0.0 ? start_behind_target(world, start_s, config.servo.follow_distance_m) : scenario.robot;
  // Every noise source (each range sensor, the wheel slip, the camera shake)
  // draws from a stream of its own seeded from the run's seed (the
  // scenario's unless given), so one source's draws never re-order
  // another's. The world itself (textures, clothes, people's paths) always
  // comes from the scenario.
  const std::int64_t seed = options.seed.value_or(scenario.seed);
  Renderer renderer(world, camera, seed);
  DiffDrivePlant plant(robot_start, robot, hal::sim::noise_stream(seed, hal::sim::NoiseSource::kWheelSlip));
  // Idle until the start: wheels at rest, so the pose stays.
  plant.advance_to(start_s);
  world.start_avoiding_at(start_s);
  hal::sim::SteppedClock clock;
  // Scenario time = the clock's time since the start, plus start_s.
  const SimTime time{clock, clock.now() - core::from_seconds(start_s)};
  WorldCamera cam(renderer, plant, time, camera.rate_hz);
  PlantDrive drive(plant, time);
  hal::RangeParams range_params = config.range;
  range_params.sim_seed = static_cast<int>(seed);
  // SimRangeSensor::measure checks the index against the same sensor list.
  hal::sim::SimRangeSensor range(range_params, clock, [&](std::size_t i, core::Timestamp) {
    return ultrasonic_truth(world, plant, config.range.sensors[i], config.range.max_range_m, time.now_s());
  });
  // The daemon's guider, built exactly as `followd run` builds it.
  app::GuiderStack guider(config, {cam, drive, &range, clock});
  if (!options.wall_clock_budget) guider.use_fixed_cost_budget();
  app::Pipeline& pipeline = guider.pipeline();
  pipeline.set_pipelined_vision(options.pipelined);
  // One sensor per fl-range period, in turn, as fl-range reads real sensors
  // (each reading replaced every 150 ms with three), each reading the median
  // of that sensor's last pings (SimRangeSensor).
  pipeline.set_stepped_range_round(true);
  std::string error;
  if (!pipeline.bring_up(error)) throw std::runtime_error("sim: " + error);

  // Start the follow the way the control interface does: with the target's
  // box in the first frame (its known position projected into the camera).
  // The first frame is grabbed on the first step, one servo period from now;
  // the person moves under 2 cm in that time.
  const std::size_t target = world.target_index();
  const auto first_box = person_box(camera, camera_pose(camera, plant.pose()), scenario.people[target],
                                    world.person(target, start_s));
  if (!first_box)
    throw std::runtime_error("scenario '" + scenario.name + "': the target is not in the first frame");
  if (guider::Refusal r = pipeline.command({guider::CommandKind::kStart, true, *first_box}))
    throw std::runtime_error("scenario '" + scenario.name + "': start refused: " + r);

  cv::VideoWriter video;
  if (!options.video_path.empty()) {
    video.open(options.video_path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), camera.rate_hz,
               {camera.width_px, camera.height_px});
    if (!video.isOpened()) throw std::runtime_error("cannot write video " + options.video_path);
  }

  std::ofstream trace;
  if (!options.trace_path.empty()) {
    trace.open(options.trace_path);
    if (!trace) throw std::runtime_error("cannot write trace " + options.trace_path);
  }
  const auto box_json = [](const std::optional<core::Box>& b) {
    return b ? nlohmann::json{b->x_px, b->y_px, b->w_px, b->h_px} : nlohmann::json(nullptr);
  };
  // Each sensor's latest reading (m; null: no echo), what the obstacle stop saw.
  const auto range_json = [&range] {
    nlohmann::json r = nlohmann::json::array();
    for (std::size_t i = 0; i < range.sensor_count(); ++i) {
      const core::RangeReading& reading = range.last_reading(i);
      r.push_back(reading.valid ? nlohmann::json(reading.range_m) : nlohmann::json(nullptr));
    }
    return r;
  };

  // The re-detection pass of each frame that ran one, for the trace: read in
  // the frame observer, where the vision worker is between frames.
  struct FramePass {
    std::uint64_t seq = 0;
    redetect::PassReport pass;
  };
  std::optional<FramePass> frame_pass;
  // The presence check's verdict of each frame that ran one (a new check
  // since the last frame), for the trace.
  struct FramePresence {
    std::uint64_t seq = 0;
    redetect::PresenceVerdict verdict;
  };
  std::optional<FramePresence> frame_presence;
  std::int64_t presence_checks = 0;
  if (trace.is_open())
    pipeline.set_frame_observer([&](const hal::Frame& f, const guider::VisionOutput& out) {
      frame_pass.reset();
      if (out.search_ms > 0.0) frame_pass = FramePass{f.seq, guider.redetector().last_pass()};
      frame_presence.reset();
      const redetect::PresenceCheck& presence = guider.redetector().presence();
      if (presence.checks() != presence_checks)
        frame_presence = FramePresence{f.seq, presence.last_checked()};
      presence_checks = presence.checks();
    });

  Metrics rec(config.servo.follow_distance_m, config.servo.follow_band_m, camera.width_px, camera.height_px,
              start_s);
  RunResult result;
  result.paths.others.resize(world.person_count() - 1);
  nlohmann::json transitions = nlohmann::json::array();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  int last_lost = 0;
  double step_wall_s = 0.0, search_wall_s = 0.0;
  double prev_t = start_s, next_sample = start_s, next_progress = start_s + 10.0;
  std::string state = "IDLE";
  const double end_s =
      options.until_s > 0.0 ? std::min(options.until_s, world.duration_s()) : world.duration_s();
  while (time.now_s() < end_s) {
    const auto step_start = std::chrono::steady_clock::now();
    const app::StepResult step = pipeline.step();  // advances the clock one servo period
    step_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
    const double t = time.now_s();
    plant.advance_to(t);  // the pose the metrics see is the pose at the clock
    // People sidestep the robot where it is now (acts after t: this tick's
    // frame and ground truth were already taken with the sidesteps before).
    world.avoid_robot(t, {plant.pose().x_m, plant.pose().y_m});
    state = std::string(guider::to_string(step.vision.state));
    guider::Transition tr;
    while (pipeline.pop_transition(tr))
      transitions.push_back({{"t_s", core::to_seconds(tr.stamp - time.start)},
                             {"frame", tr.frame_seq},
                             {"from", std::string(guider::to_string(tr.from))},
                             {"to", std::string(guider::to_string(tr.to))},
                             {"reason", tr.reason}});
    app::FrameRecord record;  // per-frame replay lines: not used here, drained so none pile up
    while (pipeline.pop_record(record)) continue;
    const CameraPose pose = camera_pose(camera, plant.pose());
    const Vec2 cam_xy{pose.position.x, pose.position.y};
    const Vec2 robot_xy{plant.pose().x_m, plant.pose().y_m};
    const PersonState ts = world.person(target, t);
    const double distance = std::hypot(ts.position.x - cam_xy.x, ts.position.y - cam_xy.y);
    const std::optional<WorldCamera::Capture> shot = step.frame ? cam.capture(step.frame_seq) : std::nullopt;
    if (shot) {
      // Ground truth where and when the frame was captured: with pipelined
      // vision its output arrives one frame later.
      search_wall_s += 1e-3 * step.vision.search_ms;
      const double tc = shot->t_s;
      const CameraPose cpose = camera_pose(camera, shot->robot);
      std::vector<std::optional<core::Box>> others;
      for (std::size_t i = 0; i < world.person_count(); ++i)
        if (i != target) others.push_back(person_box(camera, cpose, scenario.people[i], world.person(i, tc)));
      const PersonState tsc = world.person(target, tc);
      const auto tbox = person_box(camera, cpose, scenario.people[target], tsc);
      const double visibility = person_visibility(camera, cpose, world, target, tc);
      const double distance_c =
          std::hypot(tsc.position.x - cpose.position.x, tsc.position.y - cpose.position.y);
      rec.frame(tc, step.vision, tbox, others, visibility);
      if (trace.is_open()) {
        const core::Measurement& m = step.vision.measurement;
        nlohmann::json line = {
            {"t_s", tc},
            {"acted_s", t},
            {"state", state},
            {"box",
             box_json(m.state != core::TargetState::kNone ? std::optional<core::Box>(m.box) : std::nullopt)},
            {"peak", m.peak},
            {"truth", box_json(tbox)},
            {"visible", visibility},
            {"distance_m", distance_c},
            {"robot",
             {{"x_m", plant.pose().x_m},
              {"y_m", plant.pose().y_m},
              {"yaw_deg", core::rad_to_deg(plant.pose().yaw_rad)},
              {"obstacle_clearance_m", world.obstacle_clearance_m(robot_xy)}}},
            {"v", step.servo.twist.linear_m_s},
            {"w", step.servo.twist.angular_rad_s},
            {"stop_reason",
             step.servo.stop_reason != nullptr ? nlohmann::json(step.servo.stop_reason) : nullptr},
            {"ranges", range_json()}};
        if (frame_pass && frame_pass->seq == step.frame_seq) {
          const redetect::PassReport& p = frame_pass->pass;
          line["search"] = {
              {"detections", p.detections},
              {"candidates", p.candidates},
              {"best_peak", p.best_peak},
              {"best_psr", p.best_psr},
              {"threshold", p.threshold},
              {"psr_threshold", p.psr_threshold},
              {"best_x", p.best_center.x_px},
              {"best_y", p.best_center.y_px},
              {"in_gate", p.best_in_gate},
              {"reference_peak", p.reference_peak},
              {"colour", p.colour},
              {"colour_level", p.colour_level},
              {"context", p.context},
              {"runner_up", p.runner_up},
              // Which tier of rule 3 held (neither: strictly or not at all).
              {"colour_tier", p.colour_tier},
              {"impostor_tier", p.impostor_tier},
              {"on_walk", p.on_walk},
              // On the ground behind her last place against her walk: no tier held (rules.walk_back_m).
              {"against_walk", p.against_walk},
              {"walk_along_m", p.walk_along_m},
              // The pending candidate's motion over its confirming passes (rules.walk_confirm_s).
              {"motion_span_s", p.motion_span_s},
              {"motion_along_m_s", p.motion_along_m_s},
              {"motion_v", {p.motion_velocity.x_m, p.motion_velocity.y_m}},
              {"against_motion", p.against_motion},
              // After a no_person loss, the detector on the box to adopt: 1 found, 0 not, -1 not run.
              {"person_check", p.person_check},
              {"strip", {p.strip.x, p.strip.y, p.strip.width, p.strip.height}},
              // The strip's expected time: > 0 with an empty strip, it did not fit the budget.
              {"strip_ms", p.strip_expected_ms},
              {"accepted", p.accepted}};
        }
        // The candidate being confirmed (the search turn keeps it in view).
        line["candidate"] = m.has_candidate ? nlohmann::json{m.candidate.x_px, m.candidate.y_px} : nullptr;
        if (frame_presence && frame_presence->seq == step.frame_seq) {
          const redetect::PresenceVerdict& p = frame_presence->verdict;
          line["presence"] = {{"person", p.person},
                              {"person_h", p.person_h_px},
                              {"person_box", box_json(p.person_box)},
                              {"anchor_h", p.anchor ? p.anchor->h_px : 0.0},
                              {"stalled", p.stalled},
                              {"absent", p.absent}};
        }
        trace << line.dump() << '\n';
      }
      if (rec.lost_events() != last_lost) {
        last_lost = rec.lost_events();
        result.paths.lost_at.push_back(robot_xy);
      }
      if (video.isOpened()) {
        cv::Mat img = step.image.clone();
        if (tbox) draw_box(img, *tbox, cv::Scalar(255, 128, 0), 1);
        for (const auto& b : others)
          if (b) draw_box(img, *b, cv::Scalar(0, 200, 255), 1);
        const core::Measurement& m = step.vision.measurement;
        if (m.state != core::TargetState::kNone)
          draw_box(img, m.box,
                   m.state == core::TargetState::kTracking ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255),
                   2);
        cv::putText(img,
                    fmt::format("t {:.2f} s  {}  {}  d {:.2f} m", tc, state,
                                step.servo.stop_reason != nullptr ? step.servo.stop_reason : "", distance_c),
                    {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 2);
        video.write(img);
      }
    }
    const core::WheelCommand w = plant.wheel_speed();
    const double body_speed = 0.5 * robot.wheel_radius_m * (w.left_rad_s + w.right_rad_s);
    const double body_turn = robot.wheel_radius_m * (w.right_rad_s - w.left_rad_s) / robot.track_width_m;
    rec.tick(plant.pose(), cam_xy, ts.position, world.obstacle_clearance_m(robot_xy),
             world.people_clearance_m(robot_xy, t), body_speed, std::max(t - prev_t, 1e-6));
    rec.still(t, body_speed, body_turn);
    prev_t = t;
    if (t >= next_sample) {  // 10 Hz trajectory samples for the plot
      next_sample += 0.1;
      result.paths.robot.push_back(robot_xy);
      result.paths.target.push_back(ts.position);
      std::size_t j = 0;
      for (std::size_t i = 0; i < world.person_count(); ++i)
        if (i != target) result.paths.others[j++].push_back(world.person(i, t).position);
    }
    if (options.speed > 0.0)
      std::this_thread::sleep_until(wall_start +
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>((t - start_s) / options.speed)));
    if (options.progress && t >= next_progress) {
      next_progress += 10.0;
      options.progress(fmt::format("t {:6.0f} s  {}  distance {:.2f} m", t, state, distance));
    }
  }
  const double end_time_s = time.now_s();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  (void)pipeline.shut_down();
  result.metrics = rec.json(end_time_s, wall_s);
  result.metrics["scenario"] = scenario.name;
  result.metrics["seed"] = seed;
  result.metrics["noise_streams"] = "one per source";
  result.metrics["range_round"] = "one sensor per period";
  result.metrics["final_state"] = state;
  result.metrics["transitions"] = transitions;
  // Process CPU time (all threads): the machine is shared, so wall time alone misleads.
  result.metrics["cpu_seconds"] = cpu_s;
  result.metrics["vision_latency"] = options.pipelined ? "one frame" : "zero";
  result.metrics["budget"] = options.wall_clock_budget ? "wall clock" : "cost model";
  result.metrics["scenario_seconds"] = world.duration_s();
  // Where the wall time went: rendering, the guider (vision worker, servo,
  // devices), and the rest (ground truth, trace, video, plot samples).
  result.metrics["time_split_s"] = {{"render", cam.render_wall_s()},
                                    {"guider", step_wall_s - cam.render_wall_s()},
                                    {"redetect", search_wall_s},
                                    {"other", wall_s - step_wall_s}};
  if (!options.plot_path.empty()) write_plot(options.plot_path, world, result.paths);
  return result;
}

}  // namespace followd::sim
