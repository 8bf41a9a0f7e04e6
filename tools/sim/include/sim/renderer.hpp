// SPDX-License-Identifier: Apache-2.0
#pragma once
// Renders what the robot's camera sees: a textured ground plane, sky, and
// textured vertical quads (walls, boxes, trees, posters) and people
// (articulated human figures, figure.hpp, or block figures made of quads)
// by perspective projection with the configured
// intrinsics (core::CameraParams), painter's algorithm (far to near).
//
// Speed: the ground is sampled row by row (each image row below the horizon
// is one depth on a flat ground), every quad is one cv::warpPerspective into
// its bounding ROI with BORDER_TRANSPARENT, so a frame costs a few ms.
#include <optional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.hpp"
#include "core/geometry.hpp"
#include "sim/figure.hpp"
#include "sim/world.hpp"

namespace followd::sim {

/// Camera pose in the world: optical centre and yaw (the camera looks
/// horizontally; shake is applied as an extra rotation).
struct CameraPose {
  Vec3 position;
  double yaw_rad = 0.0;
};

/// Where the camera is for a robot pose, by the mounting in CameraParams.
[[nodiscard]] CameraPose camera_pose(const core::CameraParams& cam, const Pose2& robot);

/// Pinhole projection of a world point (no distortion). nullopt when the
/// point is behind the camera (depth under 1 cm).
[[nodiscard]] std::optional<core::Point2> project(const core::CameraParams& cam, const CameraPose& pose,
                                                  const Vec3& world);
/// Depth of a world point along the optical axis.
[[nodiscard]] double depth_m(const CameraPose& pose, const Vec3& world);

/// The image box a person occupies (feet to head, shoulder to shoulder),
/// ignoring occlusion and clipped to the image. nullopt when behind or
/// entirely outside the image.
[[nodiscard]] std::optional<core::Box> person_box(const core::CameraParams& cam, const CameraPose& pose,
                                                  const PersonSpec& spec, const PersonState& state);

/// Fraction (0..1) of sample points on the person's body that are inside
/// the image and not hidden by an obstacle or another person.
[[nodiscard]] double person_visibility(const core::CameraParams& cam, const CameraPose& pose,
                                       const World& world, std::size_t person, double t_s);

class Renderer {
 public:
  /// Textures and the image noise bank come from the scenario's seed (the
  /// world looks the same in every run). The camera shake: with a
  /// noise_seed from a stream of its own, hal::sim::noise_stream(noise_seed,
  /// kCameraShake); without, from the texture generator after the textures
  /// (the simulator's streams before session 10, kept for the default run).
  Renderer(const World& world, const core::CameraParams& cam, std::optional<std::int64_t> noise_seed = {});

  /// Draws the view from `robot` at time `t_s` into `out` (BGR8, resized).
  void render(const Pose2& robot, double t_s, cv::Mat& out);

  [[nodiscard]] const core::CameraParams& camera() const noexcept { return cam_; }

 private:
  struct Quad {
    Vec3 corner[4];          ///< bottom-left, bottom-right, top-right, top-left (front view)
    const cv::Mat* texture;  ///< BGR8
    bool vertical;           ///< static wall face: clipped at the near plane instead of culled
    bool two_sided;
  };

  struct Clothes {  ///< block figures: per person, 3 shade levels
    cv::Mat shirt[3], trousers[3], head_back[3], head_front[3], skin[3];
  };

  void build_static();
  /// Block figures (Scenario::figures "blocks"): boxes for legs, torso, arms, head.
  void add_person(std::vector<Quad>& out, std::size_t i, const PersonState& s, const CameraPose& pose);
  void draw_ground(const CameraPose& pose, cv::Mat& img);
  void draw_quad(const Quad& q, const CameraPose& pose, cv::Mat& img);
  void apply_effects(const Pose2& robot, double t_s, cv::Mat& img);

  const World& world_;
  core::CameraParams cam_;
  bool human_;                        ///< Scenario::figures: "human" (figure.hpp) or "blocks"
  cv::Mat sky_;                       ///< background, sky gradient
  std::vector<cv::Mat> ground_mips_;  ///< tileable ground texture pyramid
  double ground_px_per_m_ = 64.0;
  std::vector<cv::Mat> textures_;  ///< owns static textures (stable addresses: reserved)
  std::vector<Quad> static_quads_;
  FigurePainter figure_;                               ///< human figures (figure.hpp)
  std::vector<Outfit> outfits_;                        ///< per person (human figures)
  std::vector<Clothes> clothes_;                       ///< per person (block figures)
  std::vector<PersonState> people_;                    ///< scratch: this frame's people
  std::vector<Quad> frame_quads_;                      ///< scratch: block figures' quads
  std::vector<std::pair<double, std::size_t>> order_;  ///< scratch: depth, index
  std::vector<cv::Mat> noise_pos_, noise_neg_;
  std::mt19937 rng_;                       ///< textures, outfits, noise bank (construction only)
  std::optional<std::mt19937> shake_rng_;  ///< camera shake, per rendered frame (unset: rng_)
  double shake_[3] = {0.0, 0.0, 0.0};      ///< pitch, yaw, roll (rad), a slow random walk
  std::size_t frame_count_ = 0;
};

}  // namespace followd::sim
