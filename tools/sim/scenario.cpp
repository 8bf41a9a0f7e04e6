// SPDX-License-Identifier: Apache-2.0
#include "sim/scenario.hpp"

#include "app/config.hpp"

namespace followd::sim {
namespace {

constexpr core::Range<double> kCoord{-10000.0, 10000.0};

void describe_rgb(core::FieldVisitor& f, std::string_view key, std::vector<double>& rgb,
                  std::string_view doc) {
  f.reals(key, rgb, {0.0, 255.0}, {3, 3}, "0-255", doc);
}

void describe(core::FieldVisitor& f, Waypoint& w) {
  f.real("x_m", w.x_m, kCoord, "m", "waypoint x");
  f.real("y_m", w.y_m, kCoord, "m", "waypoint y");
  f.real("speed_m_s", w.speed_m_s, {0.05, 3.0}, "m/s", "walking speed on the leg ending here");
  f.real("pause_s", w.pause_s, {0.0, 600.0}, "s", "standing still on arrival");
}

void describe(core::FieldVisitor& f, PersonSpec& p) {
  f.text("name", p.name, "label in metrics and plots", true);
  f.choice("role", p.role, {"target", "distractor"}, "the person to follow, or another one");
  describe_rgb(f, "shirt_rgb", p.shirt_rgb, "shirt colour");
  describe_rgb(f, "trousers_rgb", p.trousers_rgb, "trousers colour");
  f.choice("pattern", p.pattern, {"plain", "stripes", "checks"}, "shirt pattern");
  f.real("height_m", p.height_m, {1.0, 2.2}, "m", "body height");
  f.real("start_s", p.start_s, {0.0, 1e5}, "s", "stands at the first waypoint until then");
  f.integer("laps", p.laps, {0, 1000}, "1", "times the waypoints are walked (0: forever)");
  f.list("waypoints", "the walk", p.waypoints, [](core::FieldVisitor& s, Waypoint& w) { describe(s, w); });
  f.check(!p.waypoints.empty(), "waypoints", "a person needs at least one waypoint");
}

void describe(core::FieldVisitor& f, WallSpec& w) {
  f.real("x0_m", w.x0_m, kCoord, "m", "first end x");
  f.real("y0_m", w.y0_m, kCoord, "m", "first end y");
  f.real("x1_m", w.x1_m, kCoord, "m", "second end x");
  f.real("y1_m", w.y1_m, kCoord, "m", "second end y");
  f.real("bottom_m", w.bottom_m, {0.0, 50.0}, "m", "bottom edge above ground");
  f.real("height_m", w.height_m, {0.1, 50.0}, "m", "top edge above ground");
  f.choice("texture", w.texture, {"brick", "concrete", "hedge", "poster", "glass"}, "surface");
  f.check(w.height_m > w.bottom_m, "height_m", "top edge must be above the bottom edge");
}

void describe(core::FieldVisitor& f, BoxSpec& b) {
  f.real("x_m", b.x_m, kCoord, "m", "centre x");
  f.real("y_m", b.y_m, kCoord, "m", "centre y");
  f.real("width_m", b.width_m, {0.05, 50.0}, "m", "size along its yaw direction");
  f.real("depth_m", b.depth_m, {0.05, 50.0}, "m", "size across");
  f.real("height_m", b.height_m, {0.1, 50.0}, "m", "height");
  f.real("yaw_deg", b.yaw_deg, {-360.0, 360.0}, "deg", "orientation");
  f.choice("texture", b.texture, {"concrete", "metal", "bark", "brick", "poster"}, "surface");
}

void describe(core::FieldVisitor& f, TreeSpec& t) {
  f.real("x_m", t.x_m, kCoord, "m", "trunk x");
  f.real("y_m", t.y_m, kCoord, "m", "trunk y");
  f.real("trunk_m", t.trunk_m, {0.05, 2.0}, "m", "trunk width");
  f.real("height_m", t.height_m, {2.5, 30.0}, "m", "tree height");
}

void describe(core::FieldVisitor& f, LightingEvent& e) {
  f.real("start_s", e.start_s, {0.0, 1e5}, "s", "when the change starts");
  f.real("ramp_s", e.ramp_s, {0.0, 600.0}, "s", "how long it takes");
  f.real("gain", e.gain, {0.05, 3.0}, "1", "brightness factor reached");
}

void describe(core::FieldVisitor& f, ShadeRegion& r) {
  f.real("x0_m", r.x0_m, kCoord, "m", "corner x");
  f.real("y0_m", r.y0_m, kCoord, "m", "corner y");
  f.real("x1_m", r.x1_m, kCoord, "m", "opposite corner x");
  f.real("y1_m", r.y1_m, kCoord, "m", "opposite corner y");
  f.real("gain", r.gain, {0.05, 3.0}, "1", "brightness while the camera is inside");
}

void describe(core::FieldVisitor& f, RobotSimSpec& r) {
  f.real("x_m", r.x_m, kCoord, "m", "start x");
  f.real("y_m", r.y_m, kCoord, "m", "start y");
  f.real("yaw_deg", r.yaw_deg, {-360.0, 360.0}, "deg", "start heading");
  f.real("body_radius_m", r.body_radius_m, {0.05, 2.0}, "m", "footprint radius");
  f.real("motor_lag_s", r.motor_lag_s, {0.0, 2.0}, "s", "first-order wheel speed lag");
  f.real("max_wheel_rad_s", r.max_wheel_rad_s, {0.1, 200.0}, "rad/s", "motor speed limit");
  f.real("max_wheel_accel_rad_s2", r.max_wheel_accel_rad_s2, {0.1, 1000.0}, "rad/s^2",
         "motor acceleration limit");
  f.real("slip_noise", r.slip_noise, {0.0, 0.5}, "1", "relative wheel slip, standard deviation");
}

}  // namespace

void describe(core::FieldVisitor& f, Scenario& s) {
  f.text("name", s.name, "scenario name", true);
  f.text("description", s.description, "what it exercises");
  f.real("duration_s", s.duration_s, {0.0, 1e5}, "s",
         "simulated time (0: until the target's walk ends, plus 3 s)");
  f.integer(
      "seed", s.seed, {0, 1'000'000'000}, "1",
      "random seed: the world's looks (textures, clothes), and the noise seed of followd sim without --seed");
  f.choice("ground", s.ground, {"paving", "grass", "asphalt"}, "ground texture");
  f.choice("figures", s.figures, {"blocks", "human"},
           "people as boxes, or as human figures the people detector finds (sim/figure.hpp)");
  f.table("robot", "simulated robot plant (its ultrasonic sensors are the config's [[range.sensors]])",
          [&](core::FieldVisitor& t) { describe(t, s.robot); });
  f.table("camera", "camera effects", [&](core::FieldVisitor& t) {
    t.real("shake_deg", s.camera.shake_deg, {0.0, 10.0}, "deg", "RMS camera jitter");
    t.real("noise_sigma", s.camera.noise_sigma, {0.0, 50.0}, "grey levels", "image noise");
  });
  f.list("people", "target and distractors", s.people,
         [](core::FieldVisitor& t, PersonSpec& p) { describe(t, p); });
  f.list("walls", "vertical textured walls", s.walls,
         [](core::FieldVisitor& t, WallSpec& w) { describe(t, w); });
  f.list("boxes", "pillars, parked objects", s.boxes,
         [](core::FieldVisitor& t, BoxSpec& b) { describe(t, b); });
  f.list("trees", "trees", s.trees, [](core::FieldVisitor& t, TreeSpec& tr) { describe(t, tr); });
  f.list("lighting", "brightness changes over time", s.lighting,
         [](core::FieldVisitor& t, LightingEvent& e) { describe(t, e); });
  f.list("shade", "shaded regions", s.shade, [](core::FieldVisitor& t, ShadeRegion& r) { describe(t, r); });
  int targets = 0;
  for (const auto& p : s.people) targets += p.role == "target" ? 1 : 0;
  f.check(targets == 1, "people", "a scenario needs exactly one person with role = \"target\"");
}

Scenario load_scenario(const std::filesystem::path& path) {
  Scenario s;
  app::load_fields(path, [&](core::FieldVisitor& f) { describe(f, s); });
  return s;
}

}  // namespace followd::sim
