#pragma once
// Issue 18's failure, as a synthetic scene: a small target (12-20 px) starts on a fixed, strongly
// textured background patch, sits still for a moment (the tracker learns it, and the background
// around it), then moves away across the background. A tracker must follow it or say `lost`; a
// `tracking` box left on the background (IoU < 0.1 with the target) once the target has left is the
// confident-and-wrong output the issue is about. Shared by the vision tests (kcf variants) and the
// tinydrone tests (tinydrone-kcf), which include this header.

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "skytrack/core/random.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision::small_target {

enum class Ground {
  kTextured,        // the whole frame: cloud-like texture at two scales (a tree line, clouds, water)
  kPatchThenPlain,  // a textured patch around the start, plain grey around it
};

struct SceneParams {
  Ground ground = Ground::kTextured;
  int target_px = 14;              // side of the square target, image px
  bool textured_target = false;    // a textured target (else a plain one, darker than the ground)
  int still_frames = 30;           // frames the target sits on its start before it moves
  int frames = 100;                // frames after the init frame
  cv::Point2d start_px{110, 120};  // target centre at the start
  cv::Point2d velocity_px{2.5, 0.8};  // its image velocity once it moves, px per frame
  double noise_grey = 8.0;         // sensor noise per frame, grey levels (standard deviation)
  double target_grey = 108.0;      // the target's mean grey level (the ground's is 128, +-43)
  uint64_t seed = 18;
};

// Zero-mean unit-variance Gaussian noise blurred by sigma, as a float image.
inline cv::Mat blurred_noise(cv::Size size, Rng& rng, double sigma) {
  cv::Mat n(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) n.at<float>(y, x) = float(rng.normal());
  cv::GaussianBlur(n, n, cv::Size(), sigma);
  cv::Scalar mean, sd;
  cv::meanStdDev(n, mean, sd);
  n = (n - mean[0]) / sd[0];
  return n;
}

class Scene {
 public:
  explicit Scene(SceneParams p) : p_(p) {
    Rng rng(p.seed, "small-target-scene");
    const cv::Size size(320, 240);
    // Cloud-like: coarse blobs plus fine grain, strongly contrasted (about +-45 grey levels).
    cv::Mat tex = 128.0 + 35.0 * blurred_noise(size, rng, 6.0) + 25.0 * blurred_noise(size, rng, 1.5);
    cv::Mat ground;
    if (p.ground == Ground::kTextured) {
      ground = tex;
    } else {
      ground = cv::Mat(size, CV_32F, cv::Scalar(128.0)) + 2.0 * blurred_noise(size, rng, 1.0);
      const int half = 3 * p.target_px;
      const cv::Rect patch(int(p.start_px.x) - half, int(p.start_px.y) - half, 2 * half, 2 * half);
      tex(patch).copyTo(ground(patch));
    }
    ground.convertTo(ground_, CV_8U);
    const int s = p.target_px;
    cv::Mat sprite;
    if (p.textured_target) {
      sprite = p.target_grey + 20.0 * blurred_noise(cv::Size(s, s), rng, 1.0);
    } else {
      sprite = cv::Mat(cv::Size(s, s), CV_32F, cv::Scalar(p.target_grey));
    }
    sprite.convertTo(sprite_, CV_8U);
  }

  [[nodiscard]] const SceneParams& params() const { return p_; }
  [[nodiscard]] cv::Point2d centre(int k) const {
    const int moving = std::max(0, k - p_.still_frames);
    return p_.start_px + moving * p_.velocity_px;
  }
  [[nodiscard]] cv::Rect2d truth(int k) const {
    const cv::Point2d c = centre(k);
    const double s = p_.target_px;
    return {std::round(c.x - s / 2.0), std::round(c.y - s / 2.0), s, s};
  }
  // Frame k (BGR), the target pasted at its whole-pixel box.
  [[nodiscard]] cv::Mat frame(int k) const {
    cv::Mat img = ground_.clone();
    const cv::Rect2d b = truth(k);
    const cv::Rect r(int(b.x), int(b.y), p_.target_px, p_.target_px);
    const cv::Rect inside = r & cv::Rect(0, 0, img.cols, img.rows);
    if (inside.area() > 0) sprite_(cv::Rect(inside.x - r.x, inside.y - r.y, inside.width, inside.height)).copyTo(img(inside));
    if (p_.noise_grey > 0.0) {
      // OpenCV's generator, seeded per scene and frame (fast enough for 100 frames of 320 x 240).
      cv::RNG rng(p_.seed * 100003u + uint64_t(k));
      cv::Mat f;
      img.convertTo(f, CV_32F);
      cv::Mat n(img.size(), CV_32F);
      rng.fill(n, cv::RNG::NORMAL, 0.0, p_.noise_grey);
      cv::Mat sum = f + n;
      sum.convertTo(img, CV_8U);
    }
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

 private:
  SceneParams p_;
  cv::Mat ground_, sprite_;
};

inline double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0.0 ? i / u : 0.0;
}

struct Outcome {
  int frames_after_leaving = 0;  // frames on which the target no longer overlaps its start box
  int confident_wrong = 0;       // ... of them, status tracking with IoU < 0.1
  int followed = 0;              // ... of them, IoU >= 0.5 (any status but lost)
  int lost = 0;                  // ... of them, status lost
  int first_confident_wrong = -1;
  std::string error;             // a failed init() or update()
};

// Runs tracker over the scene at 10 fps from frame 0 (init on the true box).
inline Outcome run(Tracker& tracker, const Scene& scene) {
  Outcome o;
  auto t = [](int k) { return Timestamp::from_ns(int64_t(k + 1) * 100'000'000); };
  if (auto s = tracker.init(scene.frame(0), t(0), scene.truth(0)); !s) {
    o.error = s.error().message;
    return o;
  }
  const cv::Rect2d start = scene.truth(0);
  for (int k = 1; k <= scene.params().frames; ++k) {
    auto r = tracker.update(scene.frame(k), t(k));
    if (!r) {
      o.error = r.error().message;
      return o;
    }
    const cv::Rect2d truth = scene.truth(k);
    if ((truth & start).area() > 0.0) continue;
    ++o.frames_after_leaving;
    const double v = iou(r->box_px, truth);
    if (r->status == TrackStatus::kLost) {
      ++o.lost;
    } else if (v >= 0.5) {
      ++o.followed;
    }
    if (r->status == TrackStatus::kTracking && v < 0.1) {
      if (o.first_confident_wrong < 0) o.first_confident_wrong = k;
      ++o.confident_wrong;
    }
  }
  return o;
}

// The scenes every tracker is checked on: both grounds, a plain and a textured target, 12-20 px.
struct NamedScene {
  std::string name;
  SceneParams params;
};
inline std::vector<NamedScene> scenes() {
  std::vector<NamedScene> out;
  for (const Ground g : {Ground::kTextured, Ground::kPatchThenPlain})
    for (const bool textured : {false, true})
      for (const int side : {12, 20}) {
        SceneParams p;
        p.ground = g;
        p.textured_target = textured;
        p.target_px = side;
        p.seed = 18 + uint64_t(side) + (textured ? 100 : 0);
        out.push_back({std::string(g == Ground::kTextured ? "textured-ground" : "patch-then-plain") +
                           (textured ? "/textured-" : "/plain-") + std::to_string(side) + "px",
                       p});
      }
  return out;
}

// Every scene for tracker `name` of registry: no confident-wrong frame once the target has left,
// except on the scenes in expected_failures (a documented known failure: reported, not asserted).
inline void check_tracker(const TrackerRegistry& registry, const std::string& name,
                          const std::set<std::string>& expected_failures = {}) {
  for (const auto& s : scenes()) {
    auto t = registry.create(name);
    ASSERT_TRUE(t.ok()) << name;
    const Scene scene(s.params);
    const Outcome o = run(**t, scene);
    ASSERT_TRUE(o.error.empty()) << name << " " << s.name << ": " << o.error;
    std::cout << name << " " << s.name << ": " << o.frames_after_leaving << " frames after leaving, followed " << o.followed
              << ", lost " << o.lost << ", confident-wrong " << o.confident_wrong << "\n";
    ASSERT_GT(o.frames_after_leaving, 30) << s.name;
    if (expected_failures.count(s.name)) {
      std::cout << "  (a known failure, not asserted)\n";
      continue;
    }
    EXPECT_EQ(o.confident_wrong, 0) << name << " " << s.name << ": `tracking` on the background from frame "
                                    << o.first_confident_wrong;
  }
}

}  // namespace skytrack::vision::small_target
