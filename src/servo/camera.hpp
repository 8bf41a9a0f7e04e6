// SPDX-License-Identifier: Apache-2.0
#pragma once
// Calibrated pinhole camera with Brown-Conrady distortion (OpenCV's model and
// coefficient order). Normalised coordinates: x = X/Z right, y = Y/Z down.
// Real-time safe: no allocation, no exceptions.
#include "core/camera_model.hpp"
#include "core/geometry.hpp"

namespace followd::servo {

struct Normalized {
  double x = 0.0;
  double y = 0.0;
};

/// How far the image reaches to either side of the optical axis along the
/// principal row, as tangents of the angles (both positive for a centred axis).
struct EdgeTangents {
  double left = 0.0;
  double right = 0.0;
};

class CameraModel {
 public:
  explicit CameraModel(const core::CameraParams& p) noexcept : p_(p) {}

  /// Pixel -> undistorted normalised coordinates (fixed-point inversion of
  /// the distortion, as cv::undistortPoints does).
  [[nodiscard]] Normalized normalize(core::Point2 px) const noexcept;
  /// Undistorted normalised -> pixel (applies the distortion).
  [[nodiscard]] core::Point2 to_pixel(Normalized n) const noexcept;
  [[nodiscard]] bool has_distortion() const noexcept;
  /// The image's left and right edges (pixel columns 0 and width) at the
  /// principal row, undistorted.
  [[nodiscard]] EdgeTangents edge_tangents() const noexcept;
  [[nodiscard]] const core::CameraParams& params() const noexcept { return p_; }

 private:
  [[nodiscard]] Normalized distort(Normalized n) const noexcept;
  core::CameraParams p_;
};

}  // namespace followd::servo
