// SPDX-License-Identifier: Apache-2.0
#pragma once
// The simulator's people as the camera sees them: an articulated body with
// human proportions (head, neck, sloping shoulders, a torso narrowing to the
// waist, hips, arms hanging beside the torso, legs that swing and bend at the
// knee in stride, shoes), each part a solid of elliptic or circular cross
// section projected with the camera and filled with its clothing texture,
// shaded by its side, outlined darker at its edges. A detector trained on real
// pedestrians (OpenCV's HOG people detector) must find these as it finds
// real people: measured by `followd-sim-detect` and a test.
//
// Proportions are fractions of the body height H (standard adult
// anthropometry: chin 0.87 H, shoulder joint 0.82 H, elbow 0.63 H, wrist
// 0.485 H, hip joint 0.53 H, knee 0.285 H, ankle 0.04 H; shoulder breadth
// 0.26 H, hip breadth 0.19 H).
#include <array>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.hpp"
#include "sim/world.hpp"

namespace followd::sim {

struct CameraPose;

/// One person's look: clothing textures in three shade levels, skin, hair, shoes.
struct Outfit {
  std::array<cv::Mat, 3> shirt, trousers, skin, hair, shoes;  ///< lit, half, dark (BGR8)
  /// Built from the spec's colours and pattern (seeded: every run the same).
  static Outfit make(const PersonSpec& spec, std::mt19937& rng);
};

class FigurePainter {
 public:
  explicit FigurePainter(const core::CameraParams& cam) : cam_(cam) {}
  /// Draws the person over `img` (painter's order inside the body, far parts first).
  void draw(const PersonSpec& spec, const PersonState& state, const Outfit& outfit, const CameraPose& pose,
            cv::Mat& img);

 private:
  /// A part's polygon: the whole silhouette in the darker shade of its
  /// cloth, then the middle band (where a rounded body faces the camera)
  /// in the lighter one, so every part has the light-to-dark edges of a
  /// lit solid inside its outline, not only at it.
  struct Part {
    std::vector<cv::Point> outline;  ///< image polygon, 1/8 px fixed point
    std::vector<cv::Point> middle;   ///< the lit middle band (same units)
    const cv::Mat* texture = nullptr;
    const cv::Mat* lit = nullptr;
    double depth_m = 0.0;  ///< for the order inside the body
  };
  /// Shade levels of a part: `level` for the middle, one darker for the sides.
  struct Cloth {
    const std::array<cv::Mat, 3>* shades;
    std::size_t level;
  };
  void add_capsule(const Vec3& a, const Vec3& b, double ra, double rb, Cloth cloth, const CameraPose& pose);
  void add_stack(const std::vector<std::array<double, 3>>& levels, Vec2 at, Vec2 fwd, Vec2 left, Cloth cloth,
                 const CameraPose& pose);
  void fill(const std::vector<cv::Point>& outline, const cv::Mat& texture, const cv::Rect& bounds,
            cv::Mat& img);
  void draw_part(const Part& part, cv::Mat& img);

  core::CameraParams cam_;
  std::vector<Part> parts_;  ///< scratch, reused per person
  std::vector<std::size_t> order_;
  cv::Mat mask_, texture_;  ///< scratch
};

}  // namespace followd::sim
