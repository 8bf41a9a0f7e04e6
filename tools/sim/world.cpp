// SPDX-License-Identifier: Apache-2.0
#include "sim/world.hpp"
#include "core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace followd::sim {
namespace {

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

/// Parameter t along p + t*d where it crosses segment a-b, if it does.
std::optional<double> ray_segment(Vec2 p, Vec2 d, Vec2 a, Vec2 b) {
  const Vec2 e{b.x - a.x, b.y - a.y};
  const double den = cross(d, e);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Vec2 ap{a.x - p.x, a.y - p.y};
  const double t = cross(ap, e) / den;
  const double u = cross(ap, d) / den;
  if (t < 0.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

/// Smallest t >= 0 where p + t*d (|d| = 1) enters the circle (c, r).
std::optional<double> ray_circle(Vec2 p, Vec2 d, Vec2 c, double r) {
  const Vec2 f{p.x - c.x, p.y - c.y};
  const double b = f.x * d.x + f.y * d.y;
  const double cc = f.x * f.x + f.y * f.y - r * r;
  const double disc = b * b - cc;
  if (disc < 0.0) return std::nullopt;
  const double s = std::sqrt(disc);
  const double t0 = -b - s;
  if (t0 >= 0.0) return t0;
  if (-b + s >= 0.0) return 0.0;  // inside
  return std::nullopt;
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 e{b.x - a.x, b.y - a.y};
  const double len2 = e.x * e.x + e.y * e.y;
  double t = len2 > 0.0 ? ((p.x - a.x) * e.x + (p.y - a.y) * e.y) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * e.x), p.y - (a.y + t * e.y));
}

double smoothstep01(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

std::vector<Vec2> box_corners(const BoxSpec& b) {
  const double c = std::cos(core::deg_to_rad(b.yaw_deg));
  const double s = std::sin(core::deg_to_rad(b.yaw_deg));
  const double hw = 0.5 * b.width_m;
  const double hd = 0.5 * b.depth_m;
  const Vec2 local[4] = {{-hw, -hd}, {hw, -hd}, {hw, hd}, {-hw, hd}};
  std::vector<Vec2> out;
  for (const auto& l : local) out.push_back({b.x_m + c * l.x - s * l.y, b.y_m + s * l.x + c * l.y});
  return out;
}

// ------------------------------------------------------------ PersonWalk --

PersonWalk::PersonWalk(const PersonSpec& spec) : start_s_(spec.start_s), laps_(spec.laps) {
  std::vector<Waypoint> pts = spec.waypoints;
  if (laps_ != 1 && pts.size() > 1) pts.push_back(pts.front());  // closed loop
  double t = pts.front().pause_s;
  double dist = 0.0;
  double heading = 0.0;
  if (pts.size() > 1) heading = std::atan2(pts[1].y_m - pts[0].y_m, pts[1].x_m - pts[0].x_m);
  const Vec2 first{pts.front().x_m, pts.front().y_m};
  legs_.push_back({0.0, t, first, first, 0.0, heading});
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2 a{pts[i - 1].x_m, pts[i - 1].y_m};
    const Vec2 b{pts[i].x_m, pts[i].y_m};
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len > 1e-9) heading = std::atan2(b.y - a.y, b.x - a.x);
    const double dt = len / pts[i].speed_m_s;
    legs_.push_back({t, t + dt, a, b, dist, heading});
    t += dt;
    dist += len;
    if (pts[i].pause_s > 0.0) {
      legs_.push_back({t, t + pts[i].pause_s, b, b, dist, heading});
      t += pts[i].pause_s;
    }
  }
  lap_s_ = t;
  lap_m_ = dist;
  if (laps_ == 0) {
    end_s_ = std::numeric_limits<double>::infinity();
    length_m_ = lap_m_;
  } else {
    end_s_ = start_s_ + lap_s_ * laps_;
    length_m_ = lap_m_ * laps_;
  }
}

PersonState PersonWalk::path_at(double t_s) const {
  double tau = std::max(0.0, t_s - start_s_);
  double lap_dist = 0.0;
  if (laps_ == 0 && lap_s_ > 0.0) {
    const double k = std::floor(tau / lap_s_);
    tau -= k * lap_s_;
    lap_dist = k * lap_m_;
  } else if (lap_s_ > 0.0) {
    const double k = std::min(std::floor(tau / lap_s_), static_cast<double>(laps_ - 1));
    tau -= k * lap_s_;
    lap_dist = k * lap_m_;
    tau = std::min(tau, lap_s_);
  }
  // Legs are sorted by start time; find the one containing tau.
  auto it =
      std::upper_bound(legs_.begin(), legs_.end(), tau, [](double v, const Leg& l) { return v < l.t0; });
  const Leg& leg = *std::prev(it == legs_.begin() ? std::next(it) : it);
  const double span = leg.t1 - leg.t0;
  const double a = span > 0.0 ? std::clamp((tau - leg.t0) / span, 0.0, 1.0) : 1.0;
  PersonState s;
  s.position = {leg.from.x + a * (leg.to.x - leg.from.x), leg.from.y + a * (leg.to.y - leg.from.y)};
  const double leg_len = std::hypot(leg.to.x - leg.from.x, leg.to.y - leg.from.y);
  const double walked = lap_dist + leg.dist0 + a * leg_len;
  s.walk_phase_rad = 2.0 * std::numbers::pi * walked / PersonWalk::kStride_m;
  s.heading_rad = leg.heading;
  const bool moving = leg_len > 1e-9 && a < 1.0 && tau >= leg.t0 && (t_s - start_s_) >= 0.0;
  s.speed_m_s = moving && span > 0.0 ? leg_len / span : 0.0;
  return s;
}

// The stride amplitude is the speed's (up to kFullGait_m_s) averaged over
// kGaitRamp_s around t_s: a start or stop becomes a linear ramp over that
// time, centred on the moment the walk starts or stops; the facing is the
// mean direction of the headings over kTurn_s (a turn back, 180 degrees,
// still flips at its middle). Sampled, so the same t_s always gives the same
// figure.
PersonState PersonWalk::at(double t_s) const {
  PersonState s = path_at(t_s);
  constexpr int kSamples = 24;  // one sample per 33 ms: about one a frame at 30 Hz
  double gait = 0.0, fx = 0.0, fy = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double u = (i + 0.5) / kSamples - 0.5;
    gait += std::min(1.0, path_at(t_s + kGaitRamp_s * u).speed_m_s / kFullGait_m_s);
    const double h = path_at(t_s + kTurn_s * u).heading_rad;
    fx += std::cos(h);
    fy += std::sin(h);
  }
  s.gait = gait / kSamples;
  s.facing_rad = std::hypot(fx, fy) > 1e-9 ? std::atan2(fy, fx) : s.heading_rad;
  return s;
}

// ------------------------------------------------------------------ World --

World::World(Scenario scenario) : scenario_(std::move(scenario)) {
  for (const auto& w : scenario_.walls)
    segments_.push_back({{w.x0_m, w.y0_m}, {w.x1_m, w.y1_m}, w.bottom_m, w.height_m});
  auto add_box = [&](const BoxSpec& b) {
    const auto c = box_corners(b);
    for (std::size_t i = 0; i < 4; ++i) segments_.push_back({c[i], c[(i + 1) % 4], 0.0, b.height_m});
  };
  for (const auto& b : scenario_.boxes) add_box(b);
  for (const auto& t : scenario_.trees)
    add_box({t.x_m, t.y_m, t.trunk_m, t.trunk_m, t.height_m, 0.0, "bark"});
  for (std::size_t i = 0; i < scenario_.people.size(); ++i) {
    walks_.emplace_back(scenario_.people[i]);
    sidesteps_.push_back({Sidestep{}});
    if (scenario_.people[i].role == "target") target_ = i;
  }
  duration_s_ = scenario_.duration_s > 0.0 ? scenario_.duration_s : walks_[target_].end_s() + 3.0;
}

PersonState World::person(std::size_t i, double t_s) const {
  PersonState s = walks_[i].at(t_s);
  // The latest sidestep decided before t_s (the oldest kept one for earlier times).
  const auto& steps = sidesteps_[i];
  auto it = std::lower_bound(steps.begin(), steps.end(), t_s,
                             [](const Sidestep& e, double t) { return e.from_s < t; });
  const Vec2 o = it == steps.begin() ? it->offset : std::prev(it)->offset;
  s.position.x += o.x;
  s.position.y += o.y;
  return s;
}

void World::avoid_robot(double t_s, Vec2 robot_xy) {
  constexpr double kKeep_s = 3.0;  // history kept: frames are scored at capture time, < 0.3 s back
  const double dt = std::max(0.0, t_s - last_avoid_s_);
  last_avoid_s_ = t_s;
  const double keep_m = scenario_.robot.body_radius_m + kPersonRadius_m + kAvoidMargin_m;
  const auto free_of_walls = [&](Vec2 p) { return obstacle_clearance_m(p) > kPersonRadius_m + 0.05; };
  for (std::size_t i = 0; i < walks_.size(); ++i) {
    const PersonState path = walks_[i].at(t_s);
    Vec2 o = sidesteps_[i].back().offset;
    if (path.speed_m_s > 0.0) {
      const Vec2 u{std::cos(path.heading_rad), std::sin(path.heading_rad)};
      const Vec2 left{-u.y, u.x};
      // The robot relative to the person standing at path + offset.
      const auto relative = [&](Vec2 offset) {
        const Vec2 d{robot_xy.x - path.position.x - offset.x, robot_xy.y - path.position.y - offset.y};
        return Vec2{d.x * u.x + d.y * u.y, d.x * left.x + d.y * left.y};  // ahead, lateral (left +)
      };
      const auto in_the_way = [&](Vec2 r) {
        return r.x > 0.0 && r.x < kAvoidLookahead_m && std::abs(r.y) < keep_m;
      };
      const Vec2 r = relative(o);
      if (in_the_way(r)) {
        // Step away from the robot's side (to the right when dead ahead).
        const double step = path.speed_m_s * dt;
        const double side = r.y >= 0.0 ? -1.0 : 1.0;
        for (double s : {side, -side}) {
          const Vec2 to{o.x + s * step * left.x, o.y + s * step * left.y};
          if (free_of_walls({path.position.x + to.x, path.position.y + to.y})) {
            o = to;
            break;
          }
        }
      } else if (const double off = std::hypot(o.x, o.y); off > 0.0) {
        // Back towards the path, unless that puts the robot in the way or within reach again.
        const double back = std::min(off, kRejoin_m_s * dt) / off;
        const Vec2 to{o.x * (1.0 - back), o.y * (1.0 - back)};
        const Vec2 rt = relative(to);
        if (!in_the_way(rt) && std::hypot(rt.x, rt.y) >= keep_m) o = to;
      }
    }
    auto& steps = sidesteps_[i];
    if (o.x != steps.back().offset.x || o.y != steps.back().offset.y) steps.push_back({t_s, o});
    while (steps.size() > 1 && steps[1].from_s < t_s - kKeep_s) steps.pop_front();
  }
}

std::optional<double> World::ray_cast(Vec2 origin, double yaw_rad, double z_m, double max_m,
                                      double t_s) const {
  const Vec2 d{std::cos(yaw_rad), std::sin(yaw_rad)};
  double best = max_m;
  bool hit = false;
  for (const auto& s : segments_) {
    if (z_m < s.z0_m || z_m > s.z1_m) continue;
    if (auto t = ray_segment(origin, d, s.a, s.b); t && *t < best) {
      best = *t;
      hit = true;
    }
  }
  for (std::size_t i = 0; i < walks_.size(); ++i) {
    if (z_m > scenario_.people[i].height_m) continue;
    const PersonState p = person(i, t_s);
    if (auto t = ray_circle(origin, d, p.position, kPersonRadius_m); t && *t < best) {
      best = *t;
      hit = true;
    }
  }
  if (!hit) return std::nullopt;
  return best;
}

double World::obstacle_clearance_m(Vec2 p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segments_) best = std::min(best, point_segment_distance(p, s.a, s.b));
  return best;
}

double World::people_clearance_m(Vec2 p, double t_s) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < walks_.size(); ++i) {
    const PersonState s = person(i, t_s);
    best = std::min(best, std::hypot(p.x - s.position.x, p.y - s.position.y) - kPersonRadius_m);
  }
  return best;
}

bool World::line_of_sight(const Vec3& eye, const Vec3& point, std::size_t self, double t_s) const {
  const Vec2 o{eye.x, eye.y};
  const Vec2 d{point.x - eye.x, point.y - eye.y};
  const double len = std::hypot(d.x, d.y);
  if (len < 1e-9) return true;
  const Vec2 u{d.x / len, d.y / len};
  auto z_at = [&](double t) { return eye.z + (point.z - eye.z) * (t / len); };
  for (const auto& s : segments_) {
    if (auto t = ray_segment(o, u, s.a, s.b); t && *t < len) {
      const double z = z_at(*t);
      if (z >= s.z0_m && z <= s.z1_m) return false;
    }
  }
  for (std::size_t i = 0; i < walks_.size(); ++i) {
    if (i == self) continue;
    const PersonState p = person(i, t_s);
    if (auto t = ray_circle(o, u, p.position, kPersonRadius_m * 0.8); t && *t < len) {
      const double z = z_at(*t);
      if (z >= 0.0 && z <= scenario_.people[i].height_m) return false;
    }
  }
  return true;
}

double World::lighting_gain(double t_s, Vec2 where) const {
  double gain = 1.0;
  for (const auto& e : scenario_.lighting) {
    // Each event moves the brightness from the current value to e.gain.
    const double a =
        e.ramp_s > 0.0 ? smoothstep01((t_s - e.start_s) / e.ramp_s) : (t_s >= e.start_s ? 1.0 : 0.0);
    gain = gain + a * (e.gain - gain);
  }
  for (const auto& r : scenario_.shade) {
    const double x0 = std::min(r.x0_m, r.x1_m), x1 = std::max(r.x0_m, r.x1_m);
    const double y0 = std::min(r.y0_m, r.y1_m), y1 = std::max(r.y0_m, r.y1_m);
    // Soft 1 m edge, so walking in is a ramp, as with a real camera's exposure lag.
    const double dx = std::max({x0 - where.x, where.x - x1, 0.0});
    const double dy = std::max({y0 - where.y, where.y - y1, 0.0});
    const double a = 1.0 - smoothstep01(std::hypot(dx, dy));
    gain *= 1.0 + a * (r.gain - 1.0);
  }
  return gain;
}

}  // namespace followd::sim
