#include "host/segmentation/segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace imp::host {
namespace {

constexpr int kComponents = 5;        // cv::grabCut's GMMs have 5 components
constexpr float kSureScore = 4.0F;    // score given outside the band: a confident pixel
constexpr int kArmReachPx = 4;        // a small piece this close to the arm is kept (spans the
                                      // rims without depth of both the arm and the object)
constexpr double kMaxLogRatio = 4.0;  // clamp of the colour log-likelihood ratio (symmetric,
                                      // so that smoothing is a vote, not led by one side)

// One of cv::grabCut's colour models, read from its 1×65 CV_64F array: 5 weights, then 5 BGR
// means, then 5 row-major 3×3 covariances (the layout of grabcut.cpp's GMM class).
class ColourModel {
 public:
  void load(const cv::Mat& model) {
    if (model.type() != CV_64FC1 || model.total() != 13 * kComponents) {
      throw std::logic_error("Segmenter: unexpected cv::grabCut model layout");
    }
    const double* coefs = model.ptr<double>(0);
    const double* means = coefs + kComponents;
    const double* covs = means + 3 * kComponents;
    count_ = 0;
    for (int k = 0; k < kComponents; ++k) {
      if (!(coefs[k] > 0.0)) continue;
      Eigen::Matrix3d cov;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
          cov(i, j) = covs[9 * k + 3 * i + j];
      }
      double det = cov.determinant();
      if (det <= std::numeric_limits<double>::epsilon()) {
        cov.diagonal().array() += 0.01;  // the same singularity fix as grabcut.cpp
        det = cov.determinant();
      }
      if (!(det > 0.0)) continue;
      Component& c = components_[static_cast<std::size_t>(count_++)];
      c.log_weight = std::log(coefs[k]) - 0.5 * std::log(det);
      c.mean = Eigen::Vector3d(means[3 * k], means[3 * k + 1], means[3 * k + 2]);
      c.inv_cov = cov.inverse();
    }
  }

  /// log p(colour) up to the constant −1.5·log(2π) shared by both models; colour in BGR counts.
  [[nodiscard]] double log_likelihood(const Eigen::Vector3d& bgr) const {
    std::array<double, kComponents> terms{};
    double best = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      const Component& c = components_[static_cast<std::size_t>(k)];
      const Eigen::Vector3d d = bgr - c.mean;
      terms[static_cast<std::size_t>(k)] = c.log_weight - 0.5 * d.dot(c.inv_cov * d);
      best = std::max(best, terms[static_cast<std::size_t>(k)]);
    }
    if (count_ == 0) return -std::numeric_limits<double>::infinity();
    double sum = 0.0;
    for (int k = 0; k < count_; ++k)
      sum += std::exp(terms[static_cast<std::size_t>(k)] - best);
    return best + std::log(sum);
  }

 private:
  struct Component {
    double log_weight = 0.0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inv_cov = Eigen::Matrix3d::Identity();
  };
  std::array<Component, kComponents> components_{};
  int count_ = 0;
};

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("SegmentationConfig." + field + ": " + what);
}

// The image GrabCut and the refinement see. kChroma: CIE Lab with the lightness scaled by
// `lightness_weight` about mid-grey, so that shading (the balloon's rim is darker than its lit
// side) barely separates the object from itself, while a shaded rim still differs from a
// brighter background of the same hue.
void to_features(const cv::Mat& bgr, cv::Mat& out, const SegmentationConfig& c) {
  if (c.colour_space == SegmentationConfig::ColourSpace::kBgr) {
    bgr.copyTo(out);
    return;
  }
  cv::cvtColor(bgr, out, cv::COLOR_BGR2Lab);
  std::array<std::uint8_t, 256> lightness{};
  for (int v = 0; v < 256; ++v) {
    lightness[static_cast<std::size_t>(v)] =
        static_cast<std::uint8_t>(std::lround(128.0 + c.lightness_weight * (v - 128.0)));
  }
  for (int y = 0; y < out.rows; ++y) {
    auto* p = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x)
      p[3 * x] = lightness[p[3 * x]];
  }
}

cv::Mat disc(double radius_px) {
  const int r = std::max(0, static_cast<int>(std::lround(radius_px)));
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

}  // namespace

// ---- configuration -----------------------------------------------------------------------------

void bind(config::Section& s, SegmentationPrior& p) {
  static constexpr std::array<std::pair<SegmentationPrior::Kind, std::string_view>, 2> kKinds{{
      {SegmentationPrior::Kind::kImageRegion, "image_region"},
      {SegmentationPrior::Kind::kBaseBox, "base_box"},
  }};
  s.enumeration("kind", p.kind, kKinds,
                "image_region: the object is inside region_px; base_box: inside the box of the "
                "robot base frame");
  s.numbers("region_px", p.region_px, {-1e5, 1e5}, "px",
            "[u_min, v_min, u_max, v_max] of the image region holding the object");
  s.numbers("box_min_base_m", p.box_min_base_m, {-100.0, 100.0}, "m",
            "lower corner of the base-frame box holding the object");
  s.numbers("box_max_base_m", p.box_max_base_m, {-100.0, 100.0}, "m",
            "upper corner of the base-frame box holding the object");
  s.numbers("depth_range_m", p.depth_range_m, {0.0, 100.0}, "m",
            "[near, far]: the object's depth from the camera always lies inside this");
  if (s.reading()) {
    if (!(p.region_px[0] < p.region_px[2] && p.region_px[1] < p.region_px[3])) {
      s.fail("region_px", "empty region: expected u_min < u_max and v_min < v_max");
    }
    for (int i = 0; i < 3; ++i) {
      if (!(p.box_min_base_m[static_cast<std::size_t>(i)] <
            p.box_max_base_m[static_cast<std::size_t>(i)])) {
        s.fail("box_max_base_m", "empty box: every max must exceed its min");
        break;
      }
    }
    if (!(p.depth_range_m[0] < p.depth_range_m[1])) {
      s.fail("depth_range_m", "empty range: expected near < far");
    }
  }
}

void bind(config::Section& s, SegmentationConfig& c) {
  static constexpr std::array<std::pair<SegmentationConfig::ColourSpace, std::string_view>, 2>
      kSpaces{{{SegmentationConfig::ColourSpace::kChroma, "chroma"},
               {SegmentationConfig::ColourSpace::kBgr, "bgr"}}};
  s.enumeration("colour_space", c.colour_space, kSpaces,
                "what the colour models see: chroma (CIE Lab, lightness scaled by "
                "lightness_weight: insensitive to shading) or bgr");
  s.number("lightness_weight", c.lightness_weight, {0.0, 1.0}, "",
           "chroma: the Lab lightness is scaled by this (0: a, b only; 1: full Lab)");
  s.integer_as("downsample", c.downsample, {1, 16}, "coarse level = full resolution / downsample");
  s.integer_as("initial_iterations", c.initial_iterations, {1, 50},
               "coarse GrabCut iterations when initialising from the prior");
  s.number("sure_foreground_margin_px", c.sure_foreground_margin_px, {0.0, 200.0}, "px",
           "the previous mask eroded by this is sure object");
  s.number("search_margin_px", c.search_margin_px, {1.0, 400.0}, "px",
           "beyond the previous mask dilated by this is sure background");
  s.number("reacquire_margin_px", c.reacquire_margin_px, {0.0, 1000.0}, "px",
           "pixels this close to the previous mask whose depth passes the gate stay probable "
           "background (re-acquires parts the arm had cut off; 0: off)");
  s.number("near_margin_m", c.near_margin_m, {0.0, 10.0}, "m",
           "nearer than the object's near depth minus this is background (the robot)");
  s.number("far_margin_m", c.far_margin_m, {0.0, 10.0}, "m",
           "farther than the object's far depth plus this is background");
  s.number("depth_quantile", c.depth_quantile, {0.0, 0.25}, "",
           "the object's near and far depths are these quantiles of its pixels' depths");
  s.number("refine_band_px", c.refine_band_px, {1.0, 64.0}, "px",
           "half-width of the full-resolution refinement band around the coarse contour");
  s.number("refine_smoothing_px", c.refine_smoothing_px, {0.0, 8.0}, "px",
           "sigma of the Gaussian smoothing the band's scores (0: none)");
  s.number("refine_colour_sigma", c.refine_colour_sigma, {0.0, 255.0}, "",
           "edge-aware smoothing: a neighbour's vote weighs exp(-|feature difference|^2 / "
           "2 sigma^2), in 8-bit counts (0: plain Gaussian)");
  s.number("keep_component_fraction", c.keep_component_fraction, {0.0, 1.0}, "",
           "keep connected components at least this fraction of the largest (1: only it)");
  s.number("min_colour_agreement", c.min_colour_agreement, {0.0, 1.0}, "",
           "a cut whose object pixels favour the object's colour model less often than this "
           "counts as lost (0: never)");
  s.integer_as("min_area_px", c.min_area_px, {1, 100000000},
               "a smaller result counts as lost: the next frame re-initialises from the prior");
  s.table(
      "prior", [&](config::Section& t) { bind(t, c.prior); },
      "where the object is on the first frame (no human in the loop)");
}

// ---- the segmenter -----------------------------------------------------------------------------

struct Segmenter::Impl {
  explicit Impl(const SegmentationConfig& c)
      : fg_kernel(disc(c.sure_foreground_margin_px / c.downsample)),
        search_kernel(disc(c.search_margin_px / c.downsample)),
        reacquire_kernel(disc(c.reacquire_margin_px / c.downsample)),
        band_kernel(cv::getStructuringElement(
            cv::MORPH_RECT, cv::Size(2 * static_cast<int>(std::lround(c.refine_band_px)) + 1,
                                     2 * static_cast<int>(std::lround(c.refine_band_px)) + 1))) {
    build_smoothing_weights(c);
  }

  // Builds the coarse trimap; returns false when it lacks object or background samples.
  bool build_trimap(const SegmentationConfig& c, const CameraModel& cam, bool from_prior);
  // Full-resolution refinement of the coarse result into `mask` (CV_8U 0/255, full size).
  void refine(const SegmentationConfig& c, const RgbdFrame& frame, const cv::Mat& bgr,
              const cv::Mat& depth);
  // Re-learns the colour models from this frame's result (for the next frame's frozen cut).
  // Share of the coarse cut's object pixels whose colour favours the object model (1 if none).
  double colour_agreement();
  // Returns false (models unchanged) when the result has too few object or background samples.
  bool learn_models(const SegmentationConfig& c);
  // Keeps the largest component (and those ≥ fraction of it) of `mask`; returns the area.
  std::size_t keep_components(double fraction, const cv::Mat& depth, double unit_m);
  void update_depth_gate(const SegmentationConfig& c, const RgbdFrame& frame);
  // The refinement's smoothing kernel: spatial weights exp(−|Δp|²/2σ²) over a square of
  // radius ⌈2σ⌉, and the colour weight of each squared feature difference (empty: none).
  void build_smoothing_weights(const SegmentationConfig& c);
  // out (r.size(), CV_8U): 255 where a pixel of `r` lies within kArmReachPx of a depth nearer
  // than the object's gate (the arm in front of the object, and the ring without depth that a
  // depth camera leaves along its silhouette).
  void mark_near_arm(const cv::Mat& depth, const cv::Rect& r, double unit_m, cv::Mat& out) const {
    out.create(r.size(), CV_8UC1);
    for (int y = 0; y < r.height; ++y) {
      const auto* d = depth.ptr<std::uint16_t>(r.y + y) + r.x;
      auto* a = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < r.width; ++x)
        a[x] = nearer_than_object(d[x], unit_m) ? 255 : 0;
    }
    cv::dilate(out, out, arm_kernel);
  }
  [[nodiscard]] bool depth_ok(std::uint16_t counts, double unit_m) const {
    if (counts == 0) return true;  // no measurement: no evidence either way
    const double z = counts * unit_m;
    return z >= gate_near_m && z <= gate_far_m;
  }
  /// A measured depth in front of the object's gate (the arm between camera and object).
  [[nodiscard]] bool nearer_than_object(std::uint16_t counts, double unit_m) const {
    return counts != 0 && counts * unit_m < gate_near_m;
  }

  cv::Mat fg_kernel, search_kernel, reacquire_kernel, band_kernel;
  cv::Mat arm_kernel = disc(kArmReachPx);
  cv::Mat reacquire, learn;
  bool tracking = false;
  int width = 0;
  int height = 0;
  double sx = 1.0;  // full-resolution pixels per coarse pixel
  double sy = 1.0;
  double gate_near_m = 0.0;
  double gate_far_m = 0.0;
  cv::Rect work;  // the coarse region GrabCut runs on

  cv::Mat coarse_colour, roi_features;
  cv::Mat coarse_bgr, coarse_depth, trimap, bgd_model, fgd_model;
  cv::Mat prev_coarse, sure_fg, search, coarse_fg, coarse_unsure, coarse_any;
  /// Coarse pixels the trimap would have let the cut label but whose (sampled) depth failed the
  /// gate or was missing: mostly the robot, but a coarse pixel on the robot's edge samples one
  /// of its downsample² pixels, and the object's sliver beside the arm hides under it. The
  /// refinement re-decides them at full resolution with each pixel's own depth.
  cv::Mat depth_vetoed;
  cv::Mat up, unsure_up, dilated, eroded, score, decide, labels, stats, centroids, near_arm;
  cv::Mat mask;  // full resolution, CV_8U 0/255: this frame's result, next frame's seed
  ColourModel fg_colour, bg_colour;
  std::vector<std::uint16_t> depth_samples;
  std::vector<std::uint8_t> keep;  // per component label: kept?
  int smoothing_radius = 0;
  std::vector<float> spatial_weight;  // (2·radius + 1)², row-major
  std::vector<float> colour_weight;   // by squared feature difference; beyond its end: 0
};

bool Segmenter::Impl::build_trimap(const SegmentationConfig& c, const CameraModel& cam,
                                   bool from_prior) {
  const int cw = coarse_bgr.cols;
  const int ch = coarse_bgr.rows;
  trimap.create(ch, cw, CV_8UC1);
  depth_vetoed.create(ch, cw, CV_8UC1);
  depth_vetoed.setTo(0);
  if (from_prior) {
    const SegmentationPrior& p = c.prior;
    trimap.setTo(cv::GC_BGD);
    const auto& k = cam.intrinsics;
    for (int y = 0; y < ch; ++y) {
      auto* t = trimap.ptr<std::uint8_t>(y);
      const auto* d = coarse_depth.ptr<std::uint16_t>(y);
      const double v = (y + 0.5) * sy - 0.5;  // full-resolution pixel coordinates
      for (int x = 0; x < cw; ++x) {
        const double u = (x + 0.5) * sx - 0.5;
        const bool depth_in = depth_ok(d[x], cam.depth_unit_m);
        bool inside = false;
        if (p.kind == SegmentationPrior::Kind::kImageRegion) {
          inside = u >= p.region_px[0] && u < p.region_px[2] && v >= p.region_px[1] &&
                   v < p.region_px[3];
        } else if (d[x] != 0) {
          const double z = d[x] * cam.depth_unit_m;
          const Eigen::Vector3d p_base =
              cam.T_base_camera * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
          inside = true;
          for (int i = 0; i < 3; ++i) {
            const auto ii = static_cast<std::size_t>(i);
            inside =
                inside && p_base(i) >= p.box_min_base_m[ii] && p_base(i) <= p.box_max_base_m[ii];
          }
        }
        if (inside && depth_in) t[x] = cv::GC_PR_FGD;
      }
    }
  } else {
    cv::resize(mask, prev_coarse, coarse_bgr.size(), 0.0, 0.0, cv::INTER_AREA);
    cv::threshold(prev_coarse, prev_coarse, 127.0, 255.0, cv::THRESH_BINARY);
    cv::erode(prev_coarse, sure_fg, fg_kernel);
    cv::dilate(prev_coarse, search, search_kernel);
    trimap.setTo(cv::GC_BGD);
    if (c.reacquire_margin_px > c.search_margin_px) {
      cv::dilate(prev_coarse, reacquire, reacquire_kernel);
      for (int y = 0; y < ch; ++y) {
        auto* t = trimap.ptr<std::uint8_t>(y);
        auto* vetoed = depth_vetoed.ptr<std::uint8_t>(y);
        const auto* r = reacquire.ptr<std::uint8_t>(y);
        const auto* d = coarse_depth.ptr<std::uint16_t>(y);
        for (int x = 0; x < cw; ++x) {
          if (!r[x]) continue;
          // A measured depth inside the gate: probable object. Outside it, or none (the rim
          // beside the arm is mostly without depth, seen at grazing incidence): the coarse
          // pixel's one sample speaks for downsample² pixels, so the refinement re-decides it
          // pixel by pixel.
          if (d[x] != 0 && depth_ok(d[x], cam.depth_unit_m)) {
            t[x] = cv::GC_PR_BGD;
          } else {
            vetoed[x] = 255;
          }
        }
      }
    }
    trimap.setTo(cv::GC_PR_BGD, search);
    trimap.setTo(cv::GC_PR_FGD, prev_coarse);
    trimap.setTo(cv::GC_FGD, sure_fg);
    for (int y = 0; y < ch; ++y) {
      auto* t = trimap.ptr<std::uint8_t>(y);
      auto* vetoed = depth_vetoed.ptr<std::uint8_t>(y);
      const auto* d = coarse_depth.ptr<std::uint16_t>(y);
      for (int x = 0; x < cw; ++x) {
        if (depth_ok(d[x], cam.depth_unit_m)) continue;
        if (t[x] != cv::GC_BGD) vetoed[x] = 255;
        t[x] = cv::GC_BGD;
      }
    }
  }
  // GrabCut runs on the bounding box of the pixels it may label, grown by a margin of sure
  // background: the colour models then describe the object's surroundings, not the whole scene,
  // and the graph is a fraction of the image.
  int x0 = cw;
  int y0 = ch;
  int x1 = -1;
  int y1 = -1;
  for (int y = 0; y < ch; ++y) {
    const auto* t = trimap.ptr<std::uint8_t>(y);
    for (int x = 0; x < cw; ++x) {
      if (t[x] != cv::GC_BGD) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  if (x1 < 0) return false;
  const int margin = std::max(4, static_cast<int>(std::lround(c.search_margin_px / c.downsample)));
  work = cv::Rect(x0 - margin, y0 - margin, x1 - x0 + 1 + 2 * margin, y1 - y0 + 1 + 2 * margin) &
         cv::Rect(0, 0, cw, ch);
  int object = 0;
  int background = 0;
  for (int y = work.y; y < work.y + work.height; ++y) {
    const auto* t = trimap.ptr<std::uint8_t>(y);
    for (int x = work.x; x < work.x + work.width; ++x) {
      if (t[x] & 1) {
        ++object;
      } else {
        ++background;
      }
    }
  }
  return object >= 4 * kComponents && background >= 4 * kComponents;
}

void Segmenter::Impl::refine(const SegmentationConfig& c, const RgbdFrame& frame,
                             const cv::Mat& bgr, const cv::Mat& depth) {
  mask.setTo(0);
  // The coarse graph cut decides the interior; a band of ±refine_band_px around its (upsampled)
  // contour is re-decided pixel by pixel at full resolution, and so is every pixel the cut was
  // free to give to the object but gave to the background (GC_PR_BGD), or that the depth gate
  // took from it (depth_vetoed): thin parts of the object (a crescent between the arm and the
  // rim) are mixed pixels at the coarse level and lost there.
  if (cv::countNonZero(coarse_fg) == 0) return;
  cv::compare(trimap, cv::GC_BGD, coarse_any, cv::CMP_NE);
  const cv::Rect coarse_box = cv::boundingRect(coarse_any);
  fg_colour.load(fgd_model);
  bg_colour.load(bgd_model);

  // Work in the bounding box of the coarse object, grown by the band and the smoothing's reach.
  const int grow = static_cast<int>(std::ceil(c.refine_band_px + 3.0 * c.refine_smoothing_px)) +
                   static_cast<int>(std::ceil(std::max(sx, sy))) + 2;
  cv::Rect roi(static_cast<int>(std::floor(coarse_box.x * sx)) - grow,
               static_cast<int>(std::floor(coarse_box.y * sy)) - grow,
               static_cast<int>(std::ceil(coarse_box.width * sx)) + 2 * grow,
               static_cast<int>(std::ceil(coarse_box.height * sy)) + 2 * grow);
  roi &= cv::Rect(0, 0, width, height);

  cv::resize(coarse_fg, up, cv::Size(width, height), 0.0, 0.0, cv::INTER_LINEAR);
  cv::compare(trimap, cv::GC_PR_BGD, coarse_unsure, cv::CMP_EQ);
  cv::bitwise_or(coarse_unsure, depth_vetoed, coarse_unsure);
  cv::resize(coarse_unsure, unsure_up, cv::Size(width, height), 0.0, 0.0, cv::INTER_NEAREST);
  const cv::Mat unsure_roi = unsure_up(roi);
  const cv::Mat up_roi = up(roi);
  cv::threshold(up_roi, up_roi, 127.0, 255.0, cv::THRESH_BINARY);
  cv::dilate(up_roi, dilated, band_kernel);
  cv::erode(up_roi, eroded, band_kernel);
  score.create(roi.size(), CV_32FC1);
  decide.create(roi.size(), CV_8UC1);
  to_features(bgr(roi), roi_features, c);
  const double unit = frame.camera.depth_unit_m;
  for (int y = 0; y < roi.height; ++y) {
    const auto* px = roi_features.ptr<std::uint8_t>(y);
    const auto* d = depth.ptr<std::uint16_t>(roi.y + y) + roi.x;
    const auto* object = up_roi.ptr<std::uint8_t>(y);
    const auto* in = eroded.ptr<std::uint8_t>(y);
    const auto* near = dilated.ptr<std::uint8_t>(y);
    const auto* unsure = unsure_roi.ptr<std::uint8_t>(y);
    auto* s = score.ptr<float>(y);
    auto* dec = decide.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      const bool in_band = (near[x] && !in[x]) || (unsure[x] && !object[x]);
      dec[x] = in_band && depth_ok(d[x], unit);
      if (!dec[x]) {
        s[x] = object[x] && depth_ok(d[x], unit) ? kSureScore : -kSureScore;
      } else {
        const Eigen::Vector3d colour(px[3 * x], px[3 * x + 1], px[3 * x + 2]);
        const double ratio = fg_colour.log_likelihood(colour) - bg_colour.log_likelihood(colour);
        s[x] = static_cast<float>(
            std::clamp(std::isnan(ratio) ? 0.0 : ratio, -kMaxLogRatio, kMaxLogRatio));
      }
    }
  }
  // Each pixel the band re-decides votes with its neighbours' scores, weighted by distance and
  // by feature difference (a joint bilateral filter guided by the colour): a neighbour across a
  // colour edge has little say, so a corner of the object's outline is not rounded off and a
  // 1–2 px sliver of its rim beside the arm is not averaged away. Only the vote's sign matters,
  // so the weights need no normalisation. A gated pixel stays background whatever its
  // neighbours say; every other pixel keeps its own (sure) score.
  const int r = smoothing_radius;
  const int side = 2 * r + 1;
  const auto n_colour = static_cast<int>(colour_weight.size());
  cv::Mat mask_roi = mask(roi);
  for (int y = 0; y < roi.height; ++y) {
    const auto* dec = decide.ptr<std::uint8_t>(y);
    const auto* own = score.ptr<float>(y);
    const auto* f0 = roi_features.ptr<std::uint8_t>(y);
    auto* out = mask_roi.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      float vote = own[x];
      if (dec[x] && r > 0) {
        vote = 0.0F;
        const std::uint8_t* c0 = f0 + 3 * x;
        for (int yy = std::max(0, y - r); yy <= std::min(roi.height - 1, y + r); ++yy) {
          const auto* s1 = score.ptr<float>(yy);
          const auto* f1 = roi_features.ptr<std::uint8_t>(yy);
          const float* ws = spatial_weight.data() + (yy - y + r) * side + r;
          for (int xx = std::max(0, x - r); xx <= std::min(roi.width - 1, x + r); ++xx) {
            float w = ws[xx - x];
            if (n_colour > 0) {
              const std::uint8_t* c1 = f1 + 3 * xx;
              const int d0 = c1[0] - c0[0];
              const int d1 = c1[1] - c0[1];
              const int d2 = c1[2] - c0[2];
              const int dc = d0 * d0 + d1 * d1 + d2 * d2;
              if (dc >= n_colour) continue;
              w *= colour_weight[static_cast<std::size_t>(dc)];
            }
            vote += w * s1[xx];
          }
        }
      }
      out[x] = vote > 0.0F ? Mask::kObject : Mask::kBackground;
    }
  }
}

void Segmenter::Impl::build_smoothing_weights(const SegmentationConfig& c) {
  const double sigma = c.refine_smoothing_px;
  smoothing_radius = sigma > 0.0 ? static_cast<int>(std::ceil(2.0 * sigma)) : 0;
  const int side = 2 * smoothing_radius + 1;
  spatial_weight.assign(static_cast<std::size_t>(side * side), 1.0F);
  for (int dy = -smoothing_radius; dy <= smoothing_radius; ++dy) {
    for (int dx = -smoothing_radius; dx <= smoothing_radius; ++dx) {
      spatial_weight[static_cast<std::size_t>((dy + smoothing_radius) * side + dx +
                                              smoothing_radius)] =
          static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma)));
    }
  }
  colour_weight.clear();
  if (c.refine_colour_sigma <= 0.0) return;
  // Weights below 1e-3 are dropped: squared differences from 2σ²·ln(1000) on weigh nothing.
  constexpr int kMaxSquaredDifference = 3 * 255 * 255;
  const double two_sigma2 = 2.0 * c.refine_colour_sigma * c.refine_colour_sigma;
  const int n = static_cast<int>(
      std::min<double>(kMaxSquaredDifference + 1, std::ceil(two_sigma2 * std::log(1000.0))));
  colour_weight.resize(static_cast<std::size_t>(n));
  for (int d = 0; d < n; ++d)
    colour_weight[static_cast<std::size_t>(d)] = static_cast<float>(std::exp(-d / two_sigma2));
}

double Segmenter::Impl::colour_agreement() {
  fg_colour.load(fgd_model);
  bg_colour.load(bgd_model);
  std::size_t object = 0;
  std::size_t agree = 0;
  for (int y = work.y; y < work.y + work.height; ++y) {
    const auto* f = coarse_fg.ptr<std::uint8_t>(y);
    const auto* px = coarse_bgr.ptr<std::uint8_t>(y);
    for (int x = work.x; x < work.x + work.width; ++x) {
      if (f[x] == 0) continue;
      ++object;
      const Eigen::Vector3d colour(px[3 * x], px[3 * x + 1], px[3 * x + 2]);
      agree += fg_colour.log_likelihood(colour) > bg_colour.log_likelihood(colour);
    }
  }
  return object == 0 ? 1.0 : static_cast<double>(agree) / static_cast<double>(object);
}

bool Segmenter::Impl::learn_models(const SegmentationConfig& c) {
  // The result at the coarse level as sure labels: one GrabCut iteration on it learns the GMMs
  // from exactly these labels (its cut then changes nothing; its labels are discarded).
  cv::resize(mask, prev_coarse, coarse_bgr.size(), 0.0, 0.0, cv::INTER_AREA);
  const cv::Rect box = cv::boundingRect(prev_coarse > 127);
  if (box.area() == 0) return false;
  const int margin = std::max(4, static_cast<int>(std::lround(c.search_margin_px / c.downsample)));
  const cv::Rect rect =
      cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
      cv::Rect(0, 0, coarse_bgr.cols, coarse_bgr.rows);
  learn.create(coarse_bgr.size(), CV_8UC1);
  int object = 0;
  int background = 0;
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    const auto* p = prev_coarse.ptr<std::uint8_t>(y);
    auto* l = learn.ptr<std::uint8_t>(y);
    for (int x = rect.x; x < rect.x + rect.width; ++x) {
      const bool fg = p[x] > 127;
      l[x] = fg ? cv::GC_FGD : cv::GC_BGD;
      object += fg;
      background += !fg;
    }
  }
  if (object < 4 * kComponents || background < 4 * kComponents) return false;
  cv::Mat learn_roi = learn(rect);
  cv::grabCut(coarse_bgr(rect), learn_roi, cv::Rect(), bgd_model, fgd_model, 1, cv::GC_EVAL);
  return true;
}

std::size_t Segmenter::Impl::keep_components(double fraction, const cv::Mat& depth,
                                             double unit_m) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return 0;
  cv::Mat roi = mask(box);
  const int n = cv::connectedComponentsWithStats(roi, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int i = 1; i < n; ++i)
    largest = std::max(largest, stats.at<int>(i, cv::CC_STAT_AREA));
  const double keep_from = std::max(1.0, fraction * largest);
  keep.assign(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= keep_from) keep[static_cast<std::size_t>(i)] = 1;
  }
  // A small piece that comes within kArmReachPx of something nearer than the object (the arm in
  // front of it) is the object seen past the arm's edge, not a stray speckle: kept too. The reach
  // spans the ring without depth that a depth camera leaves along the arm's silhouette.
  if (std::find(keep.begin() + 1, keep.end(), 0) != keep.end()) {
    const cv::Rect grown =
        cv::Rect(box.x - kArmReachPx, box.y - kArmReachPx, box.width + 2 * kArmReachPx,
                 box.height + 2 * kArmReachPx) &
        cv::Rect(0, 0, depth.cols, depth.rows);
    mark_near_arm(depth, grown, unit_m, near_arm);
    for (int y = 0; y < roi.rows; ++y) {
      const auto* l = labels.ptr<int>(y);
      const auto* a = near_arm.ptr<std::uint8_t>(box.y - grown.y + y) + (box.x - grown.x);
      for (int x = 0; x < roi.cols; ++x) {
        const auto i = static_cast<std::size_t>(l[x]);
        if (a[x] && i != 0) keep[i] = 1;
      }
    }
  }
  std::size_t area = 0;
  for (int i = 1; i < n; ++i) {
    if (keep[static_cast<std::size_t>(i)]) {
      area += static_cast<std::size_t>(stats.at<int>(i, cv::CC_STAT_AREA));
    }
  }
  for (int y = 0; y < roi.rows; ++y) {
    auto* m = roi.ptr<std::uint8_t>(y);
    const auto* l = labels.ptr<int>(y);
    for (int x = 0; x < roi.cols; ++x) {
      m[x] = keep[static_cast<std::size_t>(l[x])] ? Mask::kObject : Mask::kBackground;
    }
  }
  return area;
}

void Segmenter::Impl::update_depth_gate(const SegmentationConfig& c, const RgbdFrame& frame) {
  depth_samples.clear();
  for (int y = 0; y < height; ++y) {
    const auto* m = mask.ptr<std::uint8_t>(y);
    const std::uint16_t* d =
        frame.depth.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
    for (int x = 0; x < width; ++x) {
      if (m[x] && d[x]) depth_samples.push_back(d[x]);
    }
  }
  const double range_near = c.prior.depth_range_m[0];
  const double range_far = c.prior.depth_range_m[1];
  if (depth_samples.empty()) {
    gate_near_m = range_near;
    gate_far_m = range_far;
    return;
  }
  const std::size_t last = depth_samples.size() - 1;
  const auto lo_i =
      static_cast<std::size_t>(std::floor(c.depth_quantile * static_cast<double>(last)));
  const auto hi_i = last - lo_i;
  std::nth_element(depth_samples.begin(), depth_samples.begin() + static_cast<std::ptrdiff_t>(lo_i),
                   depth_samples.end());
  const double lo = depth_samples[lo_i] * frame.camera.depth_unit_m;
  std::nth_element(depth_samples.begin(), depth_samples.begin() + static_cast<std::ptrdiff_t>(hi_i),
                   depth_samples.end());
  const double hi = depth_samples[hi_i] * frame.camera.depth_unit_m;
  gate_near_m = std::max(range_near, lo - c.near_margin_m);
  gate_far_m = std::min(range_far, hi + c.far_margin_m);
}

Segmenter::Segmenter(const SegmentationConfig& config) : config_(config) {
  const auto& c = config_;
  require(c.downsample >= 1 && c.downsample <= 16, "downsample", "expected 1..16");
  require(c.initial_iterations >= 1, "initial_iterations", "expected at least 1");
  require(c.sure_foreground_margin_px >= 0.0, "sure_foreground_margin_px", "must be >= 0");
  require(c.search_margin_px > 0.0, "search_margin_px", "must be > 0");
  require(c.reacquire_margin_px >= 0.0, "reacquire_margin_px", "must be >= 0");
  require(c.near_margin_m >= 0.0 && c.far_margin_m >= 0.0, "near_margin_m/far_margin_m",
          "must be >= 0");
  require(c.depth_quantile >= 0.0 && c.depth_quantile < 0.5, "depth_quantile", "expected [0, 0.5)");
  require(c.refine_band_px >= 1.0, "refine_band_px", "must be >= 1");
  require(c.refine_smoothing_px >= 0.0, "refine_smoothing_px", "must be >= 0");
  require(c.refine_colour_sigma >= 0.0, "refine_colour_sigma", "must be >= 0");
  require(c.lightness_weight >= 0.0 && c.lightness_weight <= 1.0, "lightness_weight",
          "expected [0, 1]");
  require(c.keep_component_fraction >= 0.0 && c.keep_component_fraction <= 1.0,
          "keep_component_fraction", "expected [0, 1]");
  require(c.min_area_px >= 1, "min_area_px", "must be >= 1");
  require(c.min_colour_agreement >= 0.0 && c.min_colour_agreement <= 1.0, "min_colour_agreement",
          "expected [0, 1]");
  require(c.prior.depth_range_m[0] < c.prior.depth_range_m[1], "prior.depth_range_m",
          "expected near < far");
  require(
      c.prior.region_px[0] < c.prior.region_px[2] && c.prior.region_px[1] < c.prior.region_px[3],
      "prior.region_px", "empty region");
  for (std::size_t i = 0; i < 3; ++i) {
    require(c.prior.box_min_base_m[i] < c.prior.box_max_base_m[i], "prior.box_max_base_m",
            "empty box");
  }
  impl_ = std::make_unique<Impl>(config_);
}

Segmenter::~Segmenter() = default;
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;

void Segmenter::reset() {
  impl_->tracking = false;
}

SegmentationResult Segmenter::segment(const RgbdFrame& frame, Mask& out) {
  Impl& m = *impl_;
  const auto& c = config_;
  const int w = frame.width();
  const int h = frame.height();
  const std::size_t n =
      static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0));
  if (w < 8 * c.downsample || h < 8 * c.downsample) {
    throw std::invalid_argument("Segmenter::segment: frame " + std::to_string(frame.sequence) +
                                " is " + std::to_string(w) + "x" + std::to_string(h) +
                                ", smaller than 8 x downsample (" +
                                std::to_string(8 * c.downsample) + ") pixels");
  }
  if (frame.bgr.size() != 3 * n || frame.depth.size() != n) {
    throw std::invalid_argument("Segmenter::segment: frame " + std::to_string(frame.sequence) +
                                " holds " + std::to_string(frame.bgr.size()) +
                                " colour bytes and " + std::to_string(frame.depth.size()) +
                                " depth samples, expected " + std::to_string(3 * n) + " and " +
                                std::to_string(n));
  }
  if (w != m.width || h != m.height) {
    m.width = w;
    m.height = h;
    m.tracking = false;
    m.mask.create(h, w, CV_8UC1);
  }
  // Wrap the frame's buffers (read only) without copying.
  const cv::Mat bgr(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.bgr.data()));
  const cv::Mat depth(h, w, CV_16UC1, const_cast<std::uint16_t*>(frame.depth.data()));
  const cv::Size coarse(w / c.downsample, h / c.downsample);
  m.sx = static_cast<double>(w) / coarse.width;
  m.sy = static_cast<double>(h) / coarse.height;
  cv::resize(bgr, m.coarse_colour, coarse, 0.0, 0.0, cv::INTER_AREA);
  to_features(m.coarse_colour, m.coarse_bgr, c);
  cv::resize(depth, m.coarse_depth, coarse, 0.0, 0.0, cv::INTER_NEAREST);

  SegmentationResult result;
  const bool initialising = !m.tracking;
  // Initialisation: one pass from the prior (GrabCut learns the colour models from scratch),
  // then one tracking pass on the same frame. Tracking passes cut with the colour models learnt
  // from the previous result, frozen: re-learning them from labels seeded by the previous mask
  // would teach the background model the colour of every part of the object the previous mask
  // missed (a part the arm had cut off), and the cut would never give it back.
  const int passes = initialising ? 2 : 1;
  std::size_t area = 0;
  for (int pass = 0; pass < passes; ++pass) {
    const bool from_prior = initialising && pass == 0;
    if (from_prior) {
      m.gate_near_m = c.prior.depth_range_m[0];
      m.gate_far_m = c.prior.depth_range_m[1];
    }
    result.depth_near_m = m.gate_near_m;
    result.depth_far_m = m.gate_far_m;
    if (!m.build_trimap(c, frame.camera, from_prior)) {
      area = 0;
      break;
    }
    // A base-frame box is itself a fair first mask (what lies in it at the right depth): the
    // colour models are learnt from it directly. An image region holds background too: there
    // GrabCut iterates from scratch (k-means initialisation) to split it.
    const bool box_mask = from_prior && c.prior.kind == SegmentationPrior::Kind::kBaseBox;
    if (!box_mask) {
      cv::Mat work_trimap = m.trimap(m.work);
      cv::grabCut(m.coarse_bgr(m.work), work_trimap, cv::Rect(), m.bgd_model, m.fgd_model,
                  from_prior ? c.initial_iterations : 1,
                  from_prior ? cv::GC_INIT_WITH_MASK : cv::GC_EVAL_FREEZE_MODEL);
    }
    m.coarse_fg.create(coarse, CV_8UC1);
    for (int y = 0; y < coarse.height; ++y) {
      const auto* t = m.trimap.ptr<std::uint8_t>(y);
      auto* f = m.coarse_fg.ptr<std::uint8_t>(y);
      for (int x = 0; x < coarse.width; ++x)
        f[x] = (t[x] & 1) ? 255 : 0;
    }
    if (!box_mask && m.colour_agreement() < c.min_colour_agreement) {
      area = 0;
      break;
    }
    if (box_mask) {
      cv::resize(m.coarse_fg, m.mask, m.mask.size(), 0.0, 0.0, cv::INTER_NEAREST);
    } else {
      m.refine(c, frame, bgr, depth);
    }
    area = m.keep_components(c.keep_component_fraction, depth, frame.camera.depth_unit_m);
    if (area < static_cast<std::size_t>(c.min_area_px)) {
      area = 0;
      break;
    }
    m.update_depth_gate(c, frame);
    // Without models learnt from this frame (a result with too few object or background samples
    // at the coarse level), a first frame is lost; a tracked frame keeps the previous models.
    if (!m.learn_models(c) && from_prior) {
      area = 0;
      break;
    }
  }

  out.reshape(w, h);
  if (area == 0) {
    m.tracking = false;
    result.state = SegmentationState::kLost;
    return result;
  }
  std::memcpy(out.data.data(), m.mask.data, n);
  m.tracking = true;
  result.state = initialising ? SegmentationState::kInitialised : SegmentationState::kTracked;
  result.area_px = area;
  return result;
}

}  // namespace imp::host
