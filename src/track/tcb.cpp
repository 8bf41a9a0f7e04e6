// SPDX-License-Identifier: Apache-2.0
#include "track/tcb.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace followd::track {

void describe(core::FieldVisitor& f, TcbParams& p) {
  f.integer("history_frames", p.history_frames, {0, 10}, "frames", "frames of the time term (eq. 1, 3)");
  f.real("time_weight", p.time_weight, {0.0, 10.0}, "1", "time term weight against the scale term (eq. 3)");
  f.real("ridge_quantile", p.ridge_quantile, {0.0, 1.0}, "1",
         "ridge points lie above this quantile of D_F (1.3)");
  f.real("sector_radius_factor", p.sector_radius_factor, {1.0, 5.0}, "1",
         "r_phi = factor * distance to the nearest ridge point (1.3, paper 3r/2)");
  f.integer("length_levels", p.length_levels, {1, 10}, "1", "chain length levels (eq. 5)");
  f.real("band_level", p.band_level, {0.0, 1.0}, "1", "epsilon_D as a fraction of the ridge value (1.3)");
  f.real("min_band_units", p.min_band_units, {0.0, 10.0}, "half cells", "epsilon_w: band width floor (1.3)");
  f.integer("reextract_frames", p.reextract_frames, {1, 1000}, "frames",
            "full TCB extraction every k confident frames, normal update in between (1.3)");
  f.real("normal_search_units", p.normal_search_units, {0.0, 10.0}, "half cells",
         "per-frame update: search range along normals (1.3 step 5)");
  f.real("min_area_fraction", p.min_area_fraction, {0.0, 1.0}, "1",
         "an extracted region covers at least this fraction of the box");
  f.real("max_area_fraction", p.max_area_fraction, {1.0, 10.0}, "1", "and at most this multiple of the box");
  f.boolean("basin_chains", p.basin_chains,
            "also offer the boundaries of the low-D_F basin around the centre as chains (1.3 step 2; "
            "ridge chains alone fail on textured backgrounds)");
  f.real("smooth_units", p.smooth_units, {0.0, 10.0}, "half cells", "mask smoothing sigma (1.3 step 6)");
}

namespace {

float at_clamped(const cv::Mat& m, float x, float y) {
  const int xi = std::clamp(static_cast<int>(std::lround(x)), 0, m.cols - 1);
  const int yi = std::clamp(static_cast<int>(std::lround(y)), 0, m.rows - 1);
  return m.at<float>(yi, xi);
}

cv::Mat colour_distance(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::subtract(a, b, d);
  d = d.mul(d);
  std::vector<cv::Mat> ch;
  cv::split(d, ch);
  cv::Mat s = ch[0] + ch[1] + ch[2];
  cv::sqrt(s, s);
  return s;
}

void normalise_by_mean(cv::Mat& m) {
  const double mean = cv::mean(m)[0];
  if (mean > 1e-9) m /= mean;
}

cv::Point2f normal_at(const std::vector<cv::Point2f>& c, std::size_t i) {
  const cv::Point2f t = c[(i + 1) % c.size()] - c[(i + c.size() - 1) % c.size()];
  const float n = std::hypot(t.x, t.y);
  return n > 0.0F ? cv::Point2f(-t.y / n, t.x / n) : cv::Point2f(0.0F, 0.0F);
}

double segment_mean(const cv::Mat& df, cv::Point2f a, cv::Point2f b) {
  const int steps = std::max(2, static_cast<int>(std::ceil(cv::norm(b - a))));
  double s = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const float t = static_cast<float>(k) / static_cast<float>(steps);
    s += at_clamped(df, a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
  }
  return s / (steps + 1);
}

double point_segment_distance(cv::Point2f p, cv::Point2f a, cv::Point2f b) {
  const cv::Point2f ab = b - a;
  const double l2 = ab.dot(ab);
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  const cv::Point2f q(a.x + static_cast<float>(t) * ab.x, a.y + static_cast<float>(t) * ab.y);
  return cv::norm(p - q);
}

// Step 1: local maxima of D_F above a quantile, one per 2x2 block.
std::vector<cv::Point2f> ridge_points(const cv::Mat& df, double quantile) {
  std::vector<float> values(df.begin<float>(), df.end<float>());
  const auto k = static_cast<std::size_t>(quantile * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  const float thr = values[k];
  cv::Mat dil;
  cv::dilate(df, dil, cv::Mat());
  std::vector<cv::Point2f> pts;
  for (int y = 0; y < df.rows; y += 2) {
    for (int x = 0; x < df.cols; x += 2) {
      float best = thr;
      cv::Point2f bp(-1.0F, -1.0F);
      for (int dy = 0; dy < 2 && y + dy < df.rows; ++dy) {
        for (int dx = 0; dx < 2 && x + dx < df.cols; ++dx) {
          const float v = df.at<float>(y + dy, x + dx);
          if (v >= best && v >= dil.at<float>(y + dy, x + dx)) {
            best = v;
            bp = cv::Point2f(static_cast<float>(x + dx), static_cast<float>(y + dy));
          }
        }
      }
      if (bp.x >= 0.0F) pts.push_back(bp);
    }
  }
  return pts;
}

// Step 2: a chain from `start` turning around `centre` in direction `dir`.
std::vector<cv::Point2f> grow_chain(const cv::Mat& df, const std::vector<cv::Point2f>& pts, std::size_t start,
                                    float dir, cv::Point2f centre, double radius_factor) {
  std::vector<char> used(pts.size(), 0);
  std::vector<cv::Point2f> chain{pts[start]};
  used[start] = 1;
  std::size_t cur = start;
  for (std::size_t step = 0; step < pts.size(); ++step) {
    const cv::Point2f p = pts[cur];
    const cv::Point2f radial = p - centre;
    const cv::Point2f tangent(-dir * radial.y, dir * radial.x);  // search direction
    double nearest = 1e9;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (j != cur) nearest = std::min(nearest, cv::norm(pts[j] - p));
    }
    const double r_phi = radius_factor * nearest;
    double best_score = -1e9;
    std::size_t best = pts.size();
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (used[j] != 0 && !(j == start && chain.size() >= 4)) continue;
      const cv::Point2f d = pts[j] - p;
      const double len = cv::norm(d);
      if (len <= 0.0 || len > r_phi || d.dot(tangent) <= 0.0F) continue;  // 180 deg sector
      bool blocked = false;  // no other ridge point on the connecting path
      for (std::size_t k = 0; k < pts.size() && !blocked; ++k) {
        if (k != j && k != cur && point_segment_distance(pts[k], p, pts[j]) < 0.75 &&
            cv::norm(pts[k] - p) < len) {
          blocked = true;
        }
      }
      if (blocked) continue;
      // Optimal path (eq. 2): highest mean D_F, shorter preferred.
      const double score = segment_mean(df, p, pts[j]) - 1e-3 * len;
      if (score > best_score) {
        best_score = score;
        best = j;
      }
    }
    if (best == pts.size() || best == start) break;  // open end, or closed
    used[best] = 1;
    chain.push_back(pts[best]);
    cur = best;
  }
  return chain;
}

double closed_length(const std::vector<cv::Point2f>& c) {
  double l = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) l += cv::norm(c[(i + 1) % c.size()] - c[i]);
  return l;
}

void band_width(const cv::Mat& df, const TcbParams& p, ContourBand& band) {
  double total = 0.0;
  for (std::size_t i = 0; i < band.curve.size(); ++i) {
    const cv::Point2f q = band.curve[i];
    const cv::Point2f n = normal_at(band.curve, i);
    const float level = static_cast<float>(p.band_level) * at_clamped(df, q.x, q.y);
    int w = 0;
    for (float sgn : {1.0F, -1.0F}) {
      for (int k = 1; k <= 4; ++k) {
        const cv::Point2f s = q + sgn * static_cast<float>(k) * n;
        if (at_clamped(df, s.x, s.y) < level) break;
        ++w;
      }
    }
    total += w;
  }
  const double mean = band.curve.empty() ? 0.0 : total / static_cast<double>(band.curve.size());
  band.width_units = static_cast<float>(std::max(mean, p.min_band_units));
}

// Closed chains from the low side of D_F: the boundary of the region below a
// level that contains the centre, for a few levels. Where the background is
// itself textured (ridges everywhere, so ridge-linked chains wander off into
// it) the stable target interior is still the low basin around the centre
// (method.md 1.2: "its lowest values are inside the target"); its boundary
// runs along the inner edge of the contour band.
std::vector<std::vector<cv::Point2f>> basin_chains(const cv::Mat& df, cv::Point2f centre,
                                                   const std::vector<double>& quantiles) {
  std::vector<std::vector<cv::Point2f>> out;
  cv::Mat smooth;
  cv::GaussianBlur(df, smooth, cv::Size(0, 0), 1.0);
  std::vector<float> sorted(smooth.begin<float>(), smooth.end<float>());
  std::sort(sorted.begin(), sorted.end());
  const cv::Point seed(std::clamp(static_cast<int>(centre.x), 0, df.cols - 1),
                       std::clamp(static_cast<int>(centre.y), 0, df.rows - 1));
  for (double q : quantiles) {
    const float level = sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
    cv::Mat below = smooth < level;
    if (below.at<std::uint8_t>(seed) == 0) continue;
    cv::Mat labels;
    cv::connectedComponents(below, labels, 4, CV_32S);
    const cv::Mat basin = labels == labels.at<int>(seed);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(basin, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    if (contours.empty()) continue;
    const auto biggest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
      return cv::contourArea(a) < cv::contourArea(b);
    });
    std::vector<cv::Point> poly;
    cv::approxPolyDP(*biggest, poly, 0.75, true);
    std::vector<cv::Point2f> chain;
    for (const auto& pt : poly) chain.emplace_back(static_cast<float>(pt.x), static_cast<float>(pt.y));
    out.push_back(std::move(chain));
  }
  return out;
}

}  // namespace

void StabilityMap::push(const cv::Mat& lab, const TcbParams& p) {
  cv::Mat f2;
  cv::Mat f3;
  cv::boxFilter(lab, f2, -1, cv::Size(3, 3), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::boxFilter(lab, f3, -1, cv::Size(7, 7), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  // Scale term: high near region edges, low inside uniform regions.
  cv::Mat scale_term = colour_distance(lab, f2) + colour_distance(f2, f3);
  normalise_by_mean(scale_term);
  map_ = scale_term;
  if (!history_.empty() && history_.front().size() != lab.size()) history_.clear();
  // Time term in the sample's coordinates: the aligned target changes little.
  if (!history_.empty() && p.time_weight > 0.0) {
    cv::Mat time_term = cv::Mat::zeros(lab.size(), CV_32F);
    double wsum = 0.0;
    for (std::size_t n = 0; n < history_.size(); ++n) {
      const double w = 1.0 / static_cast<double>(n + 1);
      cv::scaleAdd(colour_distance(f2, history_[n]), w, time_term, time_term);
      wsum += w;
    }
    time_term /= wsum;
    normalise_by_mean(time_term);
    cv::scaleAdd(time_term, p.time_weight, map_, map_);
  }
  history_.push_front(f2);
  while (history_.size() > static_cast<std::size_t>(std::max<std::int64_t>(p.history_frames, 0))) {
    history_.pop_back();
  }
}

ContourBand prior_band(cv::Size work, cv::Size2d target) {
  ContourBand band;
  const cv::Point2d c(0.5 * work.width, 0.5 * work.height);
  const double w = target.width;
  const double h = target.height;
  const bool person = h > 1.6 * w;
  const double ax = 0.5 * w;
  const double ay = person ? 0.42 * h : 0.5 * h;
  const cv::Point2d body = person ? c + cv::Point2d(0.0, 0.08 * h) : c;
  const cv::Point2d head = c - cv::Point2d(0.0, 0.34 * h);
  const double head_r = std::min(0.14 * h, 0.45 * w);
  constexpr int kRays = 48;
  for (int k = 0; k < kRays; ++k) {
    const double th = 2.0 * std::numbers::pi * k / kRays;
    const cv::Point2d u(std::cos(th), std::sin(th));
    // Farthest boundary of the body ellipse along the ray from c.
    const cv::Point2d o = c - body;
    const double qa = u.x * u.x / (ax * ax) + u.y * u.y / (ay * ay);
    const double qb = 2.0 * (o.x * u.x / (ax * ax) + o.y * u.y / (ay * ay));
    const double qc = o.x * o.x / (ax * ax) + o.y * o.y / (ay * ay) - 1.0;
    double r = (-qb + std::sqrt(std::max(qb * qb - 4.0 * qa * qc, 0.0))) / (2.0 * qa);
    if (person) {
      const cv::Point2d oh = c - head;
      const double hb = oh.dot(u);
      const double disc = hb * hb - (oh.dot(oh) - head_r * head_r);
      if (disc >= 0.0) r = std::max(r, -hb + std::sqrt(disc));
    }
    band.curve.emplace_back(static_cast<float>(c.x + r * u.x), static_cast<float>(c.y + r * u.y));
  }
  band.width_units = static_cast<float>(std::max(1.0, 0.08 * std::min(w, h)));
  band.from_prior = true;
  return band;
}

bool extract_band(const cv::Mat& df, cv::Size2d target, const TcbParams& p, ContourBand& out) {
  const std::vector<cv::Point2f> pts = ridge_points(df, p.ridge_quantile);
  if (pts.size() < 6) return false;
  const cv::Point2f centre(0.5F * static_cast<float>(df.cols), 0.5F * static_cast<float>(df.rows));
  // Start chains from the strongest ridge points nearest the target edge.
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return at_clamped(df, pts[a].x, pts[a].y) > at_clamped(df, pts[b].x, pts[b].y);
  });
  order.resize(std::min<std::size_t>(order.size(), 12));
  struct Candidate {
    std::vector<cv::Point2f> chain;
    double length;
    double iso;
  };
  std::vector<Candidate> cands;
  const double box_area = target.area();
  const auto consider = [&](std::vector<cv::Point2f> c) {
    if (c.size() < 5) return;
    const double area = std::abs(cv::contourArea(c));
    const double len = closed_length(c);
    // Rule 3: the enclosed region contains the sample centre; plausible size.
    if (cv::pointPolygonTest(c, centre, false) < 0.0) return;
    if (area < p.min_area_fraction * box_area || area > p.max_area_fraction * box_area) return;
    cands.push_back({std::move(c), len, 4.0 * std::numbers::pi * area / (len * len)});
  };
  for (std::size_t s : order) {
    for (float dir : {1.0F, -1.0F}) consider(grow_chain(df, pts, s, dir, centre, p.sector_radius_factor));
  }
  if (p.basin_chains) {
    for (auto& c : basin_chains(df, centre, {0.2, 0.3, 0.4, 0.5})) consider(std::move(c));
  }
  if (cands.empty()) return false;
  // Rule 1: top length level between L_min and L_max (eq. 5).
  double lmin = 1e18;
  double lmax = 0.0;
  for (const auto& c : cands) {
    lmin = std::min(lmin, c.length);
    lmax = std::max(lmax, c.length);
  }
  const double levels = static_cast<double>(std::max<std::int64_t>(p.length_levels, 1));
  const double top = lmax - (lmax - lmin) / levels - 1e-9;
  // Rule 2: the highest isoperimetric ratio 4 pi A / L^2 in that level (eq. 6-7).
  std::size_t best = 0;  // the longest chain is always in the top level
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (cands[best].length < top || (cands[i].length >= top && cands[i].iso > cands[best].iso)) {
      best = i;
    }
  }
  out.curve = cands[best].chain;
  out.from_prior = false;
  band_width(df, p, out);
  return true;
}

void update_band(const cv::Mat& df, const TcbParams& p, ContourBand& band) {
  if (band.curve.size() < 3 || p.normal_search_units <= 0.0) return;
  const double area_before = std::abs(cv::contourArea(band.curve));
  std::vector<cv::Point2f> moved = band.curve;
  for (std::size_t i = 0; i < band.curve.size(); ++i) {
    const cv::Point2f q = band.curve[i];
    const cv::Point2f n = normal_at(band.curve, i);
    float best_v = at_clamped(df, q.x, q.y);
    float best_t = 0.0F;
    for (float t = -static_cast<float>(p.normal_search_units); t <= static_cast<float>(p.normal_search_units);
         t += 0.5F) {
      const float v = at_clamped(df, q.x + t * n.x, q.y + t * n.y);
      if (v > best_v) {
        best_v = v;
        best_t = t;
      }
    }
    moved[i] = q + best_t * n;
  }
  // Light smoothing along the curve keeps it from zig-zagging.
  std::vector<cv::Point2f> smooth(moved.size());
  for (std::size_t i = 0; i < moved.size(); ++i) {
    smooth[i] = 0.25F * moved[(i + moved.size() - 1) % moved.size()] + 0.5F * moved[i] +
                0.25F * moved[(i + 1) % moved.size()];
  }
  const double area_after = std::abs(cv::contourArea(smooth));
  // A drifting update (area change > 30 %) is refused.
  if (area_after > 0.7 * area_before && area_after < 1.3 * area_before) band.curve = smooth;
}

cv::Mat render_mask(const ContourBand& band, cv::Size work, cv::Size grid, double floor,
                    double smooth_units) {
  cv::Mat inside = cv::Mat::zeros(work, CV_8U);
  std::vector<cv::Point> poly;
  for (const auto& q : band.curve) {
    poly.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
  }
  if (poly.size() >= 3) cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{poly}, 255);
  if (cv::countNonZero(inside) == 0) return cv::Mat::ones(grid, CV_32F);  // never all floor
  cv::Mat outside;
  cv::bitwise_not(inside, outside);
  cv::Mat dist;
  cv::distanceTransform(outside, dist, cv::DIST_L2, 3);
  // 1 inside, falling linearly across the band to the floor outside.
  const double w = std::max(static_cast<double>(band.width_units), 1e-3);
  cv::Mat m;
  dist.convertTo(m, CV_32F, -(1.0 - floor) / w, 1.0);
  cv::max(m, floor, m);
  if (smooth_units > 0.0) cv::GaussianBlur(m, m, cv::Size(0, 0), smooth_units);
  cv::Mat out;
  cv::resize(m, out, grid, 0.0, 0.0, cv::INTER_AREA);
  return out;
}

}  // namespace followd::track
