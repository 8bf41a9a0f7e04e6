// SPDX-License-Identifier: Apache-2.0
#include "sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/geometry.hpp"
#include "hal/sim/noise_stream.hpp"
#include "sim/figure.hpp"
#include "textures.hpp"

namespace followd::sim {
namespace {

constexpr double kNear_m = 0.15;     // near clipping plane
constexpr double kWallTile_m = 1.0;  // walls are split so painter's order stays right
constexpr double kHazeStart_m = 25.0;
constexpr double kHazeFull_m = 90.0;
const cv::Vec3b kHaze(200, 190, 180);

struct CamAxes {
  Vec2 fwd, right;
};

CamAxes axes(const CameraPose& p) {
  const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  return {{c, s}, {s, -c}};
}

/// World point to camera coordinates (x right, y down, z forward).
Vec3 to_camera(const CameraPose& pose, const Vec3& w) {
  const CamAxes a = axes(pose);
  const double dx = w.x - pose.position.x, dy = w.y - pose.position.y;
  return {dx * a.right.x + dy * a.right.y, pose.position.z - w.z, dx * a.fwd.x + dy * a.fwd.y};
}

cv::Point2d pixel(const core::CameraParams& cam, const Vec3& c) {
  return {cam.cx_px + cam.fx_px * c.x / c.z, cam.cy_px + cam.fy_px * c.y / c.z};
}

Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
}

cv::Scalar rgb_to_bgr(const std::vector<double>& rgb) { return {rgb[2], rgb[1], rgb[0]}; }

/// Shade level (0 lit .. 2 dark) of a face with outward normal n, sun from the south-west.
int shade_level(Vec2 n) {
  const double sx = -0.6, sy = -0.8;
  const double d = n.x * sx + n.y * sy;
  return d > 0.3 ? 0 : (d > -0.3 ? 1 : 2);
}
constexpr std::array<double, 3> kShade{1.0, 0.82, 0.66};

}  // namespace

CameraPose camera_pose(const core::CameraParams& cam, const Pose2& robot) {
  return {{robot.x_m + cam.mount_forward_m * std::cos(robot.yaw_rad),
           robot.y_m + cam.mount_forward_m * std::sin(robot.yaw_rad), cam.mount_height_m},
          robot.yaw_rad};
}

double depth_m(const CameraPose& pose, const Vec3& world) { return to_camera(pose, world).z; }

std::optional<core::Point2> project(const core::CameraParams& cam, const CameraPose& pose,
                                    const Vec3& world) {
  const Vec3 c = to_camera(pose, world);
  if (c.z < 0.01) return std::nullopt;
  const cv::Point2d p = pixel(cam, c);
  return core::Point2{p.x, p.y};
}

std::optional<core::Box> person_box(const core::CameraParams& cam, const CameraPose& pose,
                                    const PersonSpec& spec, const PersonState& state) {
  const CamAxes a = axes(pose);
  const double half_w = 0.25 * spec.height_m / 1.75;  // shoulders and arms
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (double side : {-1.0, 1.0})
    for (double z : {0.0, spec.height_m}) {
      const Vec3 w{state.position.x + side * half_w * a.right.x, state.position.y + side * half_w * a.right.y,
                   z};
      const auto p = project(cam, pose, w);
      if (!p || depth_m(pose, w) < kNear_m) return std::nullopt;
      x0 = std::min(x0, p->x_px), x1 = std::max(x1, p->x_px);
      y0 = std::min(y0, p->y_px), y1 = std::max(y1, p->y_px);
    }
  const core::Box box =
      core::intersection({x0, y0, x1 - x0, y1 - y0},
                         {0.0, 0.0, static_cast<double>(cam.width_px), static_cast<double>(cam.height_px)});
  if (box.w_px < 1.0 || box.h_px < 1.0) return std::nullopt;
  return box;
}

double person_visibility(const core::CameraParams& cam, const CameraPose& pose, const World& world,
                         std::size_t person, double t_s) {
  const PersonSpec& spec = world.scenario().people[person];
  const PersonState s = world.person(person, t_s);
  const CamAxes a = axes(pose);
  int visible = 0, total = 0;
  for (double lateral : {-0.14, 0.0, 0.14})
    for (double zf : {0.08, 0.25, 0.42, 0.58, 0.74, 0.92}) {
      ++total;
      const Vec3 w{s.position.x + lateral * a.right.x, s.position.y + lateral * a.right.y,
                   zf * spec.height_m};
      const auto p = project(cam, pose, w);
      if (!p || p->x_px < 0 || p->y_px < 0 || p->x_px >= cam.width_px || p->y_px >= cam.height_px) continue;
      if (world.line_of_sight(pose.position, w, person, t_s)) ++visible;
    }
  return static_cast<double>(visible) / total;
}

// --------------------------------------------------------------- Renderer --

Renderer::Renderer(const World& world, const core::CameraParams& cam, std::optional<std::int64_t> noise_seed)
    : world_(world),
      cam_(cam),
      human_(world.scenario().figures == "human"),
      figure_(cam),
      rng_(static_cast<std::uint32_t>(world.scenario().seed)),
      shake_rng_(noise_seed
                     ? std::optional(hal::sim::noise_stream(*noise_seed, hal::sim::NoiseSource::kCameraShake))
                     : std::nullopt) {
  // Sky: a vertical gradient over the whole frame; the ground overwrites the lower part.
  sky_.create(cam_.height_px, cam_.width_px, CV_8UC3);
  for (int v = 0; v < cam_.height_px; ++v) {
    const double a = std::clamp(static_cast<double>(v) / std::max(1.0, cam_.cy_px), 0.0, 1.0);
    sky_.row(v).setTo(cv::Scalar(235 - 35 * a, 190 + 0 * a, 150 + 30 * a));
  }
  ground_mips_.push_back(make_ground(world_.scenario().ground, 512, rng_));
  while (ground_mips_.back().cols > 8) {
    cv::Mat down;
    cv::pyrDown(ground_mips_.back(), down);
    ground_mips_.push_back(down);
  }
  if (human_) {
    for (const auto& p : world_.scenario().people) outfits_.push_back(Outfit::make(p, rng_));
  } else {
    // Clothes per person, three shade levels each.
    for (const auto& p : world_.scenario().people) {
      Clothes c;
      const cv::Mat shirt = make_cloth(rgb_to_bgr(p.shirt_rgb), p.pattern, {48, 64}, rng_);
      const cv::Mat trousers = make_cloth(rgb_to_bgr(p.trousers_rgb), "plain", {24, 64}, rng_);
      const cv::Scalar hair(std::uniform_real_distribution<double>(10, 60)(rng_), 40, 60);
      const cv::Scalar skin(110, 150, 200);
      const cv::Mat back = make_head(false, hair, skin, rng_);
      const cv::Mat front = make_head(true, hair, skin, rng_);
      for (int k = 0; k < 3; ++k) {
        c.shirt[k] = shaded(shirt, kShade[static_cast<std::size_t>(k)]);
        c.trousers[k] = shaded(trousers, kShade[static_cast<std::size_t>(k)]);
        c.head_back[k] = shaded(back, kShade[static_cast<std::size_t>(k)]);
        c.head_front[k] = shaded(front, kShade[static_cast<std::size_t>(k)]);
      }
      clothes_.push_back(std::move(c));
    }
  }
  // Image noise bank: a few frames of positive and negative noise, cycled.
  const double sigma = world_.scenario().camera.noise_sigma;
  for (int i = 0; i < 4 && sigma > 0.0; ++i) {
    cv::Mat pos(sky_.size(), CV_8UC3), neg(sky_.size(), CV_8UC3);
    cv::theRNG().state = rng_();
    cv::randn(pos, 0, sigma);  // saturates negatives to 0: half-normal
    cv::randn(neg, 0, sigma);
    noise_pos_.push_back(pos);
    noise_neg_.push_back(neg);
  }
  build_static();
}

void Renderer::build_static() {
  const Scenario& sc = world_.scenario();
  // Count textures first so the vector never reallocates (quads keep pointers).
  std::size_t n = 0;
  for (const auto& w : sc.walls)
    n += static_cast<std::size_t>(std::ceil(std::hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m) / kWallTile_m));
  n += 4 * sc.boxes.size() + 8 * sc.trees.size() + 8;
  textures_.reserve(n);
  auto texture = [&](std::string_view kind, double w_m, double h_m, Vec2 normal) {
    const cv::Size size(std::clamp(static_cast<int>(w_m * 64), 16, 256),
                        std::clamp(static_cast<int>(h_m * 64), 16, 256));
    textures_.push_back(
        shaded(make_surface(kind, size, rng_), kShade[static_cast<std::size_t>(shade_level(normal))]));
    return &textures_.back();
  };
  for (const auto& w : sc.walls) {
    const double len = std::hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m);
    const int tiles = std::max(1, static_cast<int>(std::ceil(len / kWallTile_m)));
    const Vec2 normal{-(w.y1_m - w.y0_m) / len, (w.x1_m - w.x0_m) / len};
    for (int i = 0; i < tiles; ++i) {
      const double a = static_cast<double>(i) / tiles, b = static_cast<double>(i + 1) / tiles;
      const Vec2 p{w.x0_m + a * (w.x1_m - w.x0_m), w.y0_m + a * (w.y1_m - w.y0_m)};
      const Vec2 q{w.x0_m + b * (w.x1_m - w.x0_m), w.y0_m + b * (w.y1_m - w.y0_m)};
      // Posters are a whole picture per tile; other surfaces repeat per tile.
      const cv::Mat* tex = texture(w.texture, len / tiles, w.height_m - w.bottom_m, normal);
      static_quads_.push_back(
          {{{p.x, p.y, w.bottom_m}, {q.x, q.y, w.bottom_m}, {q.x, q.y, w.height_m}, {p.x, p.y, w.height_m}},
           tex,
           true,
           true});
    }
  }
  auto box_with_textures = [&](const BoxSpec& b, std::string_view kind, double z0, bool two_sided) {
    const auto c = box_corners(b);
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec2 p = c[k], q = c[(k + 1) % 4];
      const double len = std::hypot(q.x - p.x, q.y - p.y);
      const Vec2 normal{(q.y - p.y) / len, -(q.x - p.x) / len};
      const cv::Mat* tex = texture(kind, len, b.height_m - z0, normal);
      static_quads_.push_back(
          {{{p.x, p.y, z0}, {q.x, q.y, z0}, {q.x, q.y, b.height_m}, {p.x, p.y, b.height_m}},
           tex,
           true,
           two_sided});
    }
  };
  for (const auto& b : sc.boxes) box_with_textures(b, b.texture, 0.0, false);
  for (const auto& t : sc.trees) {
    box_with_textures({t.x_m, t.y_m, t.trunk_m, t.trunk_m, 0.45 * t.height_m + 0.2, 0.0, "bark"}, "bark", 0.0,
                      false);
    const double crown = 0.45 * t.height_m;
    // Two-sided: the inner back faces close the canopy's underside seen from below.
    box_with_textures({t.x_m, t.y_m, crown, crown, t.height_m, 30.0, "leaves"}, "leaves", 0.45 * t.height_m,
                      true);
  }
}

void Renderer::add_person(std::vector<Quad>& out, std::size_t i, const PersonState& s,
                          const CameraPose& pose) {
  const PersonSpec& spec = world_.scenario().people[i];
  const Clothes& cl = clothes_[i];
  const double k = spec.height_m / 1.75;
  const Vec2 f{std::cos(s.facing_rad), std::sin(s.facing_rad)};
  const Vec2 l{-f.y, f.x};
  const double gait = s.gait;
  const double swing = 0.28 * k * gait * std::sin(s.walk_phase_rad);
  const double sway = 0.025 * k * std::sin(s.walk_phase_rad) * s.sway_share();
  const Vec2 p{s.position.x + sway * l.x, s.position.y + sway * l.y};
  auto at = [&](double lat, double fwd, double z) {
    return Vec3{p.x + lat * l.x + fwd * f.x, p.y + lat * l.y + fwd * f.y, z};
  };
  // A box from `bottom` to `top` (centres), half sizes `a` (lateral) and `b` (forward).
  enum Part { kShirt, kTrousers, kHead };
  auto add_part = [&](Vec3 bottom, Vec3 top, double a, double b, Part part) {
    const Vec2 off[4] = {{b * f.x - a * l.x, b * f.y - a * l.y},
                         {b * f.x + a * l.x, b * f.y + a * l.y},
                         {-b * f.x + a * l.x, -b * f.y + a * l.y},
                         {-b * f.x - a * l.x, -b * f.y - a * l.y}};
    for (std::size_t e = 0; e < 4; ++e) {
      const Vec2 o0 = off[e], o1 = off[(e + 1) % 4];
      const Vec2 normal{(o1.y - o0.y), -(o1.x - o0.x)};
      const double nl = std::hypot(normal.x, normal.y);
      const Vec2 n{normal.x / nl, normal.y / nl};
      const Vec2 mid{0.5 * (bottom.x + top.x) + 0.5 * (o0.x + o1.x),
                     0.5 * (bottom.y + top.y) + 0.5 * (o0.y + o1.y)};
      // Back-face culling here already saves building quads that draw_quad would drop.
      if (n.x * (pose.position.x - mid.x) + n.y * (pose.position.y - mid.y) <= 0.0) continue;
      const auto lvl = static_cast<std::size_t>(shade_level(n));
      const cv::Mat* tex = part == kShirt      ? &cl.shirt[lvl]
                           : part == kTrousers ? &cl.trousers[lvl]
                                               : (e == 0 ? &cl.head_front[lvl] : &cl.head_back[lvl]);
      out.push_back({{{bottom.x + o0.x, bottom.y + o0.y, bottom.z},
                      {bottom.x + o1.x, bottom.y + o1.y, bottom.z},
                      {top.x + o1.x, top.y + o1.y, top.z},
                      {top.x + o0.x, top.y + o0.y, top.z}},
                     tex,
                     false,
                     false});
    }
  };
  const double hip = 0.49 * spec.height_m, shoulder = 0.81 * spec.height_m;
  add_part(at(0.09 * k, swing, 0.0), at(0.09 * k, 0.0, hip), 0.065 * k, 0.07 * k, kTrousers);
  add_part(at(-0.09 * k, -swing, 0.0), at(-0.09 * k, 0.0, hip), 0.065 * k, 0.07 * k, kTrousers);
  add_part(at(0.0, 0.0, hip - 0.04 * k), at(0.0, 0.0, shoulder), 0.18 * k, 0.11 * k, kShirt);
  add_part(at(0.23 * k, -0.6 * swing, 0.46 * spec.height_m), at(0.23 * k, 0.0, shoulder), 0.045 * k, 0.05 * k,
           kShirt);
  add_part(at(-0.23 * k, 0.6 * swing, 0.46 * spec.height_m), at(-0.23 * k, 0.0, shoulder), 0.045 * k,
           0.05 * k, kShirt);
  add_part(at(0.0, 0.01, shoulder), at(0.0, 0.01, spec.height_m), 0.08 * k, 0.1 * k, kHead);
}

void Renderer::draw_ground(const CameraPose& pose, cv::Mat& img) {
  const CamAxes a = axes(pose);
  const double h = pose.position.z;
  const int v0 = std::max(0, static_cast<int>(std::floor(cam_.cy_px)) + 1);
  const int max_level = static_cast<int>(ground_mips_.size()) - 1;
  for (int v = v0; v < img.rows; ++v) {
    const double z = h * cam_.fy_px / (v - cam_.cy_px);  // depth of this row on flat ground
    if (z > kHazeFull_m) {
      img.row(v).setTo(cv::Scalar(kHaze[0], kHaze[1], kHaze[2]));
      continue;
    }
    // Mip level from the pixel's ground footprint (lateral x longitudinal).
    const double footprint_px = std::sqrt((z / cam_.fx_px) * (z * z / (h * cam_.fy_px))) * ground_px_per_m_;
    const int level =
        std::clamp(static_cast<int>(std::lround(std::log2(std::max(footprint_px, 1.0)))), 0, max_level);
    const cv::Mat& tex = ground_mips_[static_cast<std::size_t>(level)];
    const auto mask = static_cast<std::int64_t>(tex.cols - 1);
    const double scale = ground_px_per_m_ / static_cast<double>(1 << level);
    // Ground point under pixel u: C + z*fwd + z*(u-cx)/fx*right, linear in u.
    const double lat0 = z * (0.0 - cam_.cx_px) / cam_.fx_px, dlat = z / cam_.fx_px;
    double gx = (pose.position.x + z * a.fwd.x + lat0 * a.right.x) * scale;
    double gy = (pose.position.y + z * a.fwd.y + lat0 * a.right.y) * scale;
    const double dx = dlat * a.right.x * scale, dy = dlat * a.right.y * scale;
    constexpr double kOffset = 1 << 26;  // keeps coordinates positive for the bit mask
    const int haze =
        static_cast<int>(256.0 * std::clamp((z - kHazeStart_m) / (kHazeFull_m - kHazeStart_m), 0.0, 1.0));
    auto* row = img.ptr<cv::Vec3b>(v);
    for (int u = 0; u < img.cols; ++u, gx += dx, gy += dy) {
      const auto ix = static_cast<std::int64_t>(gx + kOffset) & mask;
      const auto iy = static_cast<std::int64_t>(gy + kOffset) & mask;
      const cv::Vec3b t = tex.at<cv::Vec3b>(static_cast<int>(iy), static_cast<int>(ix));
      for (int c = 0; c < 3; ++c)
        row[u][c] = static_cast<std::uint8_t>((t[c] * (256 - haze) + kHaze[c] * haze) >> 8);
    }
  }
}

void Renderer::draw_quad(const Quad& q, const CameraPose& pose, cv::Mat& img) {
  if (!q.two_sided) {
    // Back-face culling: the outward normal of the bottom edge 0 -> 1 (corners run
    // counter-clockwise seen from above) must point towards the camera.
    const double ex = q.corner[1].x - q.corner[0].x, ey = q.corner[1].y - q.corner[0].y;
    if (ey * (pose.position.x - q.corner[0].x) - ex * (pose.position.y - q.corner[0].y) <= 0.0) return;
  }
  Vec3 c[4];
  for (int i = 0; i < 4; ++i) c[i] = to_camera(pose, q.corner[i]);
  double s0 = 0.0, s1 = 1.0;  // texture columns kept, as fractions of the width
  Vec3 w[4] = {q.corner[0], q.corner[1], q.corner[2], q.corner[3]};
  if (q.vertical) {
    // Left edge (0,3) and right edge (1,2) each have one depth.
    const double zl = c[0].z, zr = c[1].z;
    if (zl < kNear_m && zr < kNear_m) return;
    if (zl < kNear_m) s0 = (kNear_m - zl) / (zr - zl);
    if (zr < kNear_m) s1 = (kNear_m - zl) / (zr - zl);
    const Vec3 bl = lerp(q.corner[0], q.corner[1], s0), br = lerp(q.corner[0], q.corner[1], s1);
    const Vec3 tl = lerp(q.corner[3], q.corner[2], s0), tr = lerp(q.corner[3], q.corner[2], s1);
    w[0] = bl, w[1] = br, w[2] = tr, w[3] = tl;
    for (int i = 0; i < 4; ++i) c[i] = to_camera(pose, w[i]);
  } else {
    for (const auto& ci : c)
      if (ci.z < kNear_m) return;
  }
  cv::Point2f dst[4];
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d p = pixel(cam_, c[i]);
    dst[i] = cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(std::max(x0, -1.0))),
                                          static_cast<int>(std::floor(std::max(y0, -1.0)))),
                                cv::Point(static_cast<int>(std::ceil(std::min(x1, 1e5))) + 1,
                                          static_cast<int>(std::ceil(std::min(y1, 1e5))) + 1)) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (roi.width < 1 || roi.height < 1) return;
  const cv::Mat& tex = *q.texture;
  const int col0 = std::clamp(static_cast<int>(std::floor(s0 * tex.cols)), 0, tex.cols - 1);
  const int col1 = std::clamp(static_cast<int>(std::ceil(s1 * tex.cols)), col0 + 1, tex.cols);
  const cv::Mat src = tex.colRange(col0, col1);
  // Texture corners (pixel-edge coordinates) of the kept columns, in the quad's corner order.
  const auto fw = static_cast<float>(s1 * tex.cols - col0), fs = static_cast<float>(s0 * tex.cols - col0);
  const auto fh = static_cast<float>(tex.rows);
  const cv::Point2f from[4] = {
      {fs - 0.5f, fh - 0.5f}, {fw - 0.5f, fh - 0.5f}, {fw - 0.5f, -0.5f}, {fs - 0.5f, -0.5f}};
  for (auto& d : dst) d -= cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
  const cv::Mat h = cv::getPerspectiveTransform(from, dst);
  cv::Mat view = img(roi);
  cv::warpPerspective(src, view, h, roi.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

void Renderer::apply_effects(const Pose2& robot, double t_s, cv::Mat& img) {
  const Scenario& sc = world_.scenario();
  if (sc.camera.shake_deg > 0.0) {
    // A slow random walk pulled back to zero (Ornstein-Uhlenbeck), per axis.
    std::normal_distribution<double> n(0.0, 1.0);
    const double sigma = core::deg_to_rad(sc.camera.shake_deg);
    std::mt19937& g = shake_rng_ ? *shake_rng_ : rng_;
    for (double& a : shake_) a += -0.3 * a + sigma * 0.77 * n(g);  // stationary std = sigma
    // A pure camera rotation is exactly the image homography K R K^-1.
    const cv::Matx33d k(cam_.fx_px, 0, cam_.cx_px, 0, cam_.fy_px, cam_.cy_px, 0, 0, 1);
    cv::Matx33d r;
    cv::Rodrigues(cv::Vec3d(shake_[0], shake_[1], shake_[2]), r);
    const cv::Matx33d hm = k * r * k.inv();
    cv::Mat shaken;
    cv::warpPerspective(img, shaken, cv::Mat(hm), img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    img = shaken;
  }
  const CameraPose pose = camera_pose(cam_, robot);
  const double gain = world_.lighting_gain(t_s, {pose.position.x, pose.position.y});
  if (std::abs(gain - 1.0) > 1e-3) img.convertTo(img, -1, gain, 0.0);
  if (!noise_pos_.empty()) {
    const std::size_t k = frame_count_ % noise_pos_.size();
    cv::add(img, noise_pos_[k], img);
    cv::subtract(img, noise_neg_[(k + 1) % noise_neg_.size()], img);
  }
}

void Renderer::render(const Pose2& robot, double t_s, cv::Mat& out) {
  const CameraPose pose = camera_pose(cam_, robot);
  sky_.copyTo(out);
  draw_ground(pose, out);
  people_.clear();
  frame_quads_.clear();
  for (std::size_t i = 0; i < world_.person_count(); ++i) {
    people_.push_back(world_.person(i, t_s));
    if (!human_) add_person(frame_quads_, i, people_.back(), pose);
  }
  order_.clear();
  auto key = [&](const Quad& q) {
    const double mx = 0.25 * (q.corner[0].x + q.corner[1].x + q.corner[2].x + q.corner[3].x);
    const double my = 0.25 * (q.corner[0].y + q.corner[1].y + q.corner[2].y + q.corner[3].y);
    return std::hypot(mx - pose.position.x, my - pose.position.y);
  };
  const std::size_t n_static = static_quads_.size();
  for (std::size_t i = 0; i < n_static; ++i) order_.emplace_back(key(static_quads_[i]), i);
  // A human figure is one item of the painter's order (the body orders its
  // own parts); a block figure is a set of quads.
  if (human_) {
    for (std::size_t i = 0; i < people_.size(); ++i)
      order_.emplace_back(
          std::hypot(people_[i].position.x - pose.position.x, people_[i].position.y - pose.position.y),
          n_static + i);
  } else {
    for (std::size_t i = 0; i < frame_quads_.size(); ++i)
      order_.emplace_back(key(frame_quads_[i]), n_static + i);
  }
  std::sort(order_.begin(), order_.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [d, i] : order_) {
    if (d > kHazeFull_m) continue;
    if (i < n_static) {
      draw_quad(static_quads_[i], pose, out);
    } else if (human_) {
      const std::size_t k = i - n_static;
      figure_.draw(world_.scenario().people[k], people_[k], outfits_[k], pose, out);
    } else {
      draw_quad(frame_quads_[i - n_static], pose, out);
    }
  }
  apply_effects(robot, t_s, out);
  ++frame_count_;
}

}  // namespace followd::sim
