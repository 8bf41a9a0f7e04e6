// SPDX-License-Identifier: Apache-2.0
#include "track/opencv_peers.hpp"

#include <cmath>
#include <functional>
#include <utility>

#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>
#include <opencv2/video/tracking.hpp>

namespace followd::track {
namespace {

core::Box to_box(const cv::Rect2d& r) { return {r.x, r.y, r.width, r.height}; }

// Common part: frame checks, exception fence, last-box bookkeeping.
class PeerBase : public Tracker {
 public:
  explicit PeerBase(std::string name) : name_(std::move(name)) {}
  [[nodiscard]] std::string name() const override { return name_; }

  bool init(const cv::Mat& frame, const core::Box& box) override {
    ready_ = false;
    if (frame.empty() || !box.valid()) return false;
    try {
      size_ = frame.size();
      ready_ = do_init(frame, cv::Rect2d(box.x_px, box.y_px, box.w_px, box.h_px));
      last_ = TrackResult{box, 1.0, 0.0, false};
    } catch (const cv::Exception&) {
      ready_ = false;
    }
    return ready_;
  }

  TrackResult update(const cv::Mat& frame) override {
    TrackResult r = last_;
    r.peak = 0.0;
    r.lost = true;
    if (!ready_ || frame.empty() || frame.size() != size_) return r;
    try {
      cv::Rect2d out;
      if (do_update(frame, out) && out.width > 0.0 && out.height > 0.0 && std::isfinite(out.x) &&
          std::isfinite(out.y)) {
        r.box = to_box(out);
        r.peak = 1.0;
        r.lost = false;
        last_ = r;
      }
    } catch (const cv::Exception&) {
      // keep the last box, report lost
    }
    return r;
  }

 protected:
  virtual bool do_init(const cv::Mat& frame, const cv::Rect2d& box) = 0;
  virtual bool do_update(const cv::Mat& frame, cv::Rect2d& box) = 0;

 private:
  std::string name_;
  cv::Size size_{};
  bool ready_ = false;
  TrackResult last_{};
};

// cv::Tracker (the 4.x API, integer boxes).
class ModernPeer final : public PeerBase {
 public:
  ModernPeer(std::string name, std::function<cv::Ptr<cv::Tracker>()> create)
      : PeerBase(std::move(name)), create_(std::move(create)) {}

 private:
  bool do_init(const cv::Mat& frame, const cv::Rect2d& box) override {
    tracker_ = create_();  // a fresh object: re-init is always clean
    tracker_->init(frame, cv::Rect(box));
    return true;
  }
  bool do_update(const cv::Mat& frame, cv::Rect2d& box) override {
    cv::Rect r;
    const bool ok = tracker_->update(frame, r);
    box = r;
    return ok;
  }
  std::function<cv::Ptr<cv::Tracker>()> create_;
  cv::Ptr<cv::Tracker> tracker_;
};

// cv::legacy::Tracker (MOSSE, MedianFlow, TLD live only there in 4.6).
class LegacyPeer final : public PeerBase {
 public:
  LegacyPeer(std::string name, std::function<cv::Ptr<cv::legacy::Tracker>()> create)
      : PeerBase(std::move(name)), create_(std::move(create)) {}

 private:
  bool do_init(const cv::Mat& frame, const cv::Rect2d& box) override {
    tracker_ = create_();
    return tracker_->init(frame, box);
  }
  bool do_update(const cv::Mat& frame, cv::Rect2d& box) override { return tracker_->update(frame, box); }
  std::function<cv::Ptr<cv::legacy::Tracker>()> create_;
  cv::Ptr<cv::legacy::Tracker> tracker_;
};

}  // namespace

std::unique_ptr<Tracker> make_opencv_peer(const std::string& name) {
  if (name == "opencv-kcf") {
    return std::make_unique<ModernPeer>(name, [] { return cv::TrackerKCF::create(); });
  }
  if (name == "opencv-kcf0") {
    return std::make_unique<ModernPeer>(name, [] {
      cv::TrackerKCF::Params p;
      p.detect_thresh = 0.0F;  // never declares failure on its own
      return cv::TrackerKCF::create(p);
    });
  }
  if (name == "opencv-csrt") {
    return std::make_unique<ModernPeer>(name, [] { return cv::TrackerCSRT::create(); });
  }
  if (name == "opencv-mil") {
    return std::make_unique<ModernPeer>(name, [] { return cv::TrackerMIL::create(); });
  }
  if (name == "opencv-mosse") {
    return std::make_unique<LegacyPeer>(name, [] { return cv::legacy::TrackerMOSSE::create(); });
  }
  if (name == "opencv-medianflow") {
    return std::make_unique<LegacyPeer>(name, [] { return cv::legacy::TrackerMedianFlow::create(); });
  }
  if (name == "opencv-tld") {
    return std::make_unique<LegacyPeer>(name, [] { return cv::legacy::TrackerTLD::create(); });
  }
  return nullptr;
}

}  // namespace followd::track
