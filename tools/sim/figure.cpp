// SPDX-License-Identifier: Apache-2.0
#include "sim/figure.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "sim/renderer.hpp"
#include "textures.hpp"

namespace followd::sim {
namespace {

constexpr double kNear_m = 0.15;  // parts nearer than this are not drawn (the renderer's near plane)
constexpr int kShift = 3;         // fixed-point bits of the polygons (1/8 px)
constexpr double kFixed = 1 << kShift;
constexpr std::array<double, 3> kShade{1.0, 0.8, 0.62};  // lit, half, dark

cv::Scalar rgb_to_bgr(const std::vector<double>& rgb) { return {rgb[2], rgb[1], rgb[0]}; }

std::array<cv::Mat, 3> shades(const cv::Mat& tex) {
  return {shaded(tex, kShade[0]), shaded(tex, kShade[1]), shaded(tex, kShade[2])};
}

cv::Mat plain(cv::Scalar bgr, std::mt19937& rng) { return make_cloth(bgr, "plain", {16, 16}, rng); }

}  // namespace

Outfit Outfit::make(const PersonSpec& spec, std::mt19937& rng) {
  Outfit o;
  o.shirt = shades(make_cloth(rgb_to_bgr(spec.shirt_rgb), spec.pattern, {48, 64}, rng));
  o.trousers = shades(make_cloth(rgb_to_bgr(spec.trousers_rgb), "plain", {24, 64}, rng));
  const double hair = std::uniform_real_distribution<double>(10, 60)(rng);
  o.hair = shades(plain(cv::Scalar(hair, hair + 15, hair + 30), rng));
  o.skin = shades(plain(cv::Scalar(110, 150, 200), rng));
  o.shoes = shades(plain(cv::Scalar(35, 35, 40), rng));
  return o;
}

namespace {

constexpr double kMiddle = 0.5;  // the lit band's width, of the part's

cv::Point fixed_point(double x, double y) {
  return {static_cast<int>(std::lround(x * kFixed)), static_cast<int>(std::lround(y * kFixed))};
}

/// Image polygon of a tapered capsule from `pa` (radius ra px) to `pb` (rb px).
void capsule_outline(const core::Point2& pa, const core::Point2& pb, double ra, double rb,
                     std::vector<cv::Point>& out) {
  const double dx = pb.x_px - pa.x_px, dy = pb.y_px - pa.y_px;
  const double len = std::hypot(dx, dy);
  // A limb seen end-on is a disc.
  const double base = len > 1e-6 ? std::atan2(dy, dx) : 0.5 * std::numbers::pi;
  constexpr int kArc = 6;  // segments per half circle
  out.clear();
  for (int end = 0; end < 2; ++end) {
    const core::Point2& c = end == 0 ? pa : pb;
    const double r = end == 0 ? ra : rb;
    // End a: the half circle facing away from b; end b: the one facing away from a.
    const double start = base + (end == 0 ? 0.5 : -0.5) * std::numbers::pi;
    for (int k = 0; k <= kArc; ++k) {
      const double t = start + std::numbers::pi * k / kArc;
      out.push_back(fixed_point(c.x_px + r * std::cos(t), c.y_px + r * std::sin(t)));
    }
  }
}

}  // namespace

void FigurePainter::add_capsule(const Vec3& a, const Vec3& b, double ra, double rb, Cloth cloth,
                                const CameraPose& pose) {
  const double za = depth_m(pose, a), zb = depth_m(pose, b);
  if (za < kNear_m || zb < kNear_m) return;
  const auto pa = project(cam_, pose, a), pb = project(cam_, pose, b);
  if (!pa || !pb) return;
  const double rpa = cam_.fx_px * ra / za, rpb = cam_.fx_px * rb / zb;
  Part part;
  capsule_outline(*pa, *pb, rpa, rpb, part.outline);
  capsule_outline(*pa, *pb, kMiddle * rpa, kMiddle * rpb, part.middle);
  part.texture = &(*cloth.shades)[std::min<std::size_t>(cloth.level + 1, 2)];
  part.lit = &(*cloth.shades)[cloth.level];
  part.depth_m = 0.5 * (za + zb);
  parts_.push_back(std::move(part));
}

void FigurePainter::add_stack(const std::vector<std::array<double, 3>>& levels, Vec2 at, Vec2 fwd, Vec2 left,
                              Cloth cloth, const CameraPose& pose) {
  // The silhouette of a stack of elliptic cross sections (height, lateral and
  // forward half axes): at each level the ellipse's extent across the line
  // of sight (the camera's view of it from where it stands).
  const double vx = at.x - pose.position.x, vy = at.y - pose.position.y;
  const double vl = std::max(std::hypot(vx, vy), 1e-6);
  const Vec2 across{vy / vl, -vx / vl};
  const double cl = left.x * across.x + left.y * across.y, cf = fwd.x * across.x + fwd.y * across.y;
  Part part;
  std::vector<cv::Point> right, middle_right;
  double depth = 0.0;
  for (const auto& [z, a, b] : levels) {
    const double w = std::hypot(a * cl, b * cf);
    const double d = depth_m(pose, {at.x, at.y, z});
    if (d < kNear_m) return;
    depth += d;
    for (double k : {1.0, kMiddle}) {
      const auto il = project(cam_, pose, {at.x - k * w * across.x, at.y - k * w * across.y, z});
      const auto ir = project(cam_, pose, {at.x + k * w * across.x, at.y + k * w * across.y, z});
      if (!il || !ir) return;
      (k == 1.0 ? part.outline : part.middle).push_back(fixed_point(il->x_px, il->y_px));
      (k == 1.0 ? right : middle_right).push_back(fixed_point(ir->x_px, ir->y_px));
    }
  }
  part.outline.insert(part.outline.end(), right.rbegin(), right.rend());
  part.middle.insert(part.middle.end(), middle_right.rbegin(), middle_right.rend());
  part.texture = &(*cloth.shades)[std::min<std::size_t>(cloth.level + 1, 2)];
  part.lit = &(*cloth.shades)[cloth.level];
  part.depth_m = depth / static_cast<double>(levels.size());
  parts_.push_back(std::move(part));
}

void FigurePainter::fill(const std::vector<cv::Point>& outline, const cv::Mat& texture,
                         const cv::Rect& bounds, cv::Mat& img) {
  const cv::Rect fixed = cv::boundingRect(outline);
  const cv::Rect roi = cv::Rect(fixed.x >> kShift, fixed.y >> kShift, (fixed.width >> kShift) + 2,
                                (fixed.height >> kShift) + 2) &
                       bounds & cv::Rect(0, 0, img.cols, img.rows);
  if (roi.width < 1 || roi.height < 1) return;
  std::vector<cv::Point> local(outline.size());
  const cv::Point offset(roi.x << kShift, roi.y << kShift);
  std::transform(outline.begin(), outline.end(), local.begin(),
                 [&](const cv::Point& p) { return p - offset; });
  mask_.create(roi.size(), CV_8UC1);
  mask_.setTo(0);
  const cv::Point* pts[1] = {local.data()};
  const int n[1] = {static_cast<int>(local.size())};
  cv::fillPoly(mask_, pts, n, 1, cv::Scalar(255), cv::LINE_8, kShift);
  // The cloth stretched over the part's whole extent (`bounds`), so that
  // its folds and pattern move and scale with the part.
  cv::resize(texture, texture_, bounds.size(), 0, 0, cv::INTER_LINEAR);
  texture_(cv::Rect(roi.x - bounds.x, roi.y - bounds.y, roi.width, roi.height)).copyTo(img(roi), mask_);
}

void FigurePainter::draw_part(const Part& part, cv::Mat& img) {
  const cv::Rect fixed = cv::boundingRect(part.outline);
  const cv::Rect bounds(fixed.x >> kShift, fixed.y >> kShift, (fixed.width >> kShift) + 2,
                        (fixed.height >> kShift) + 2);
  if ((bounds & cv::Rect(0, 0, img.cols, img.rows)).empty()) return;
  fill(part.outline, *part.texture, bounds, img);
  fill(part.middle, *part.lit, bounds, img);
  // A darker rim: the part's edge turns away from the light (limb against
  // torso, arm against waist), as on real clothes.
  const cv::Scalar rim = cv::mean(*part.texture) * 0.6;
  const int thickness = std::max(1, static_cast<int>(std::lround(bounds.width / 40.0)));
  cv::polylines(img, part.outline, true, rim, thickness, cv::LINE_AA, kShift);
}

void FigurePainter::draw(const PersonSpec& spec, const PersonState& s, const Outfit& o,
                         const CameraPose& pose, cv::Mat& img) {
  parts_.clear();
  const double H = spec.height_m;
  const Vec2 f{std::cos(s.facing_rad), std::sin(s.facing_rad)};
  const Vec2 l{-f.y, f.x};
  const double gait = s.gait;
  const double phase = s.walk_phase_rad;
  const double sway = 0.025 * H / 1.75 * std::sin(phase) * s.sway_share();
  const Vec2 p{s.position.x + sway * l.x, s.position.y + sway * l.y};
  auto at = [&](double lat, double fwd, double z) {
    return Vec3{p.x + lat * l.x + fwd * f.x, p.y + lat * l.y + fwd * f.y, z};
  };
  // Which side the camera sees: back (camera behind the walker) or front.
  const double vx = p.x - pose.position.x, vy = p.y - pose.position.y;
  const double vl = std::max(std::hypot(vx, vy), 1e-6);
  const double back = (f.x * vx + f.y * vy) / vl;  // 1: seen from behind, -1: from the front
  // Shade of the near side by the sun (from the south-west, as the walls'),
  // the far limbs one level darker.
  const double sun = -((vx / vl) * -0.6 + (vy / vl) * -0.8);
  const std::size_t lit = sun > -0.3 ? 0 : 1;
  const std::size_t far = std::min<std::size_t>(lit + 1, 2);

  // Legs: hip flexion swings the thigh, the knee bends in the swing (most
  // as the leg passes under the body), the stance leg nearly straight.
  struct Leg {
    Vec3 hip, knee, ankle;
    double side;
  };
  std::array<Leg, 2> legs;
  double lowest = 1e9;
  for (std::size_t i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    const double ph = phase + (i == 0 ? 0.0 : std::numbers::pi);
    const double hip_a = gait * 0.42 * std::sin(ph);
    const double knee_a = gait * (0.06 + 1.0 * std::pow(std::max(0.0, std::cos(ph)), 2.0));
    const double lat = side * 0.052 * H;
    const double hz = 0.53 * H, thigh = 0.245 * H, shin = 0.245 * H;
    const double kf = thigh * std::sin(hip_a), kz = hz - thigh * std::cos(hip_a);
    const double af = kf + shin * std::sin(hip_a - knee_a), az = kz - shin * std::cos(hip_a - knee_a);
    legs[i] = {{lat, 0.0, hz}, {lat, kf, kz}, {lat * 1.05, af, az}, side};
    lowest = std::min(lowest, az);
  }
  // The body drops so that the lower ankle stands on the ground (the bob of a walk).
  const double drop = lowest - 0.04 * H;
  const auto pt = [&](const Vec3& local) { return at(local.x, local.y, local.z - drop); };
  const auto side_shade = [&](double side_lat) {
    // The limb on the camera's near side is lit, the far one darker.
    const Vec3 w = at(side_lat, 0.0, 0.5 * H);
    return depth_m(pose, w) <= depth_m(pose, at(0.0, 0.0, 0.5 * H)) ? lit : far;
  };
  for (const Leg& g : legs) {
    const std::size_t sh = side_shade(g.side);
    add_capsule(pt(g.hip), pt(g.knee), 0.047 * H, 0.033 * H, Cloth{&o.trousers, sh}, pose);
    add_capsule(pt(g.knee), pt(g.ankle), 0.033 * H, 0.023 * H, Cloth{&o.trousers, sh}, pose);
    const Vec3 heel{g.ankle.x, g.ankle.y - 0.03 * H, std::max(g.ankle.z - 0.02 * H, 0.02 * H + drop)};
    const Vec3 toe{g.ankle.x, g.ankle.y + 0.1 * H, std::max(g.ankle.z - 0.025 * H, 0.015 * H + drop)};
    add_capsule(pt(heel), pt(toe), 0.022 * H, 0.018 * H, Cloth{&o.shoes, sh}, pose);
  }
  // Arms swing against the legs of their side, the elbow bends a little more
  // in the forward swing; they hang just outside the waist.
  for (std::size_t i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    const double ph = phase + (i == 0 ? std::numbers::pi : 0.0);
    const double sh_a = gait * 0.32 * std::sin(ph);
    const double el_a = 0.12 + gait * 0.3 * std::max(0.0, std::sin(ph));
    const Vec3 shoulder{side * 0.118 * H, 0.0, 0.815 * H};
    const Vec3 elbow{side * 0.13 * H, 0.186 * H * std::sin(sh_a), shoulder.z - 0.186 * H * std::cos(sh_a)};
    const Vec3 wrist{side * 0.136 * H, elbow.y + 0.146 * H * std::sin(sh_a + el_a),
                     elbow.z - 0.146 * H * std::cos(sh_a + el_a)};
    const Vec3 hand{wrist.x, wrist.y + 0.06 * H * std::sin(sh_a + el_a),
                    wrist.z - 0.06 * H * std::cos(sh_a + el_a)};
    const std::size_t sh = side_shade(side);
    add_capsule(pt(shoulder), pt(elbow), 0.03 * H, 0.026 * H, Cloth{&o.shirt, sh}, pose);
    add_capsule(pt(elbow), pt(wrist), 0.025 * H, 0.02 * H, Cloth{&o.shirt, sh}, pose);
    add_capsule(pt(wrist), pt(hand), 0.019 * H, 0.017 * H, Cloth{&o.skin, sh}, pose);
  }
  const std::size_t n_limbs = parts_.size();
  const Vec2 centre{p.x, p.y};
  auto levels = [&](std::initializer_list<std::array<double, 3>> rows) {
    std::vector<std::array<double, 3>> out;
    for (const auto& r : rows) out.push_back({r[0] * H - drop, r[1] * H, r[2] * H});
    return out;
  };
  // Pelvis (trousers), then the torso (shirt) with sloping shoulders.
  add_stack(levels({{0.585, 0.092, 0.062}, {0.53, 0.1, 0.066}, {0.475, 0.088, 0.06}}), centre, f, l,
            Cloth{&o.trousers, lit}, pose);
  add_stack(levels({{0.6, 0.09, 0.062},
                    {0.64, 0.089, 0.064},
                    {0.69, 0.099, 0.068},
                    {0.74, 0.112, 0.07},
                    {0.785, 0.127, 0.07},
                    {0.812, 0.132, 0.066},
                    {0.83, 0.115, 0.06},
                    {0.845, 0.075, 0.052},
                    {0.855, 0.045, 0.045}}),
            centre, f, l, Cloth{&o.shirt, lit}, pose);
  add_capsule(at(0.0, 0.005 * H, 0.84 * H - drop), at(0.0, 0.008 * H, 0.885 * H - drop), 0.032 * H, 0.03 * H,
              Cloth{&o.skin, lit}, pose);
  // Head: an ellipsoid (0.13 H tall, 0.092 H wide, 0.11 H deep), hair over
  // the top (and the back of the head when seen from behind).
  const double hc = 0.935 * H - drop, hh = 0.065 * H;
  const Vec2 head_at{p.x + 0.01 * H * f.x, p.y + 0.01 * H * f.y};
  auto oval = [&](double from, double grow) {
    std::vector<std::array<double, 3>> out;
    for (int k = 0; k <= 8; ++k) {
      const double t = from + (0.5 * std::numbers::pi - from) * k / 8.0;  // angle above the centre
      const double c = std::max(std::cos(t), 0.25);
      out.push_back({hc + hh * std::sin(t), grow * 0.046 * H * c, grow * 0.055 * H * c});
    }
    return out;
  };
  add_stack(oval(-0.5 * std::numbers::pi, 1.0), head_at, f, l, Cloth{&o.skin, lit}, pose);
  add_stack(oval(back > 0.2 ? -0.35 * std::numbers::pi : 0.15 * std::numbers::pi, 1.06), head_at, f, l,
            Cloth{&o.hair, lit}, pose);

  // Painter's order: far parts first. The trunk, neck, head and hair keep
  // their order among themselves; a limb beside the torso (an arm hanging
  // at its side) goes over it unless it is clearly behind.
  order_.resize(parts_.size());
  std::iota(order_.begin(), order_.end(), std::size_t{0});
  const auto key = [&](std::size_t i) {
    return i < n_limbs ? parts_[i].depth_m : parts_[i].depth_m + 0.06 - 0.001 * static_cast<double>(i);
  };
  std::stable_sort(order_.begin(), order_.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
  for (std::size_t i : order_) draw_part(parts_[i], img);
}

}  // namespace followd::sim
