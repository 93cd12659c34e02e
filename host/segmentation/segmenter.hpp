// Real-time foreground segmentation of the tracked object in RGB-D frames: GrabCut (Rother et
// al., SIGGRAPH 2004 — the paper's ref. [79], Sec. V-A) made fast enough for 640×480 at camera
// rate on one CPU core by working coarse-to-fine and seeding each frame from the last:
//
//   1. Coarse: cv::grabCut on the image downsampled by `downsample` (¼ by default), in CIE Lab
//      with the lightness scaled down (shading does not split the object) unless configured
//      otherwise. Its trimap comes from the previous frame's mask: eroded = sure foreground,
//      the mask = probable foreground, a band around it = probable background, beyond =
//      background. Depth-gated pixels up to `reacquire_margin_px` away stay probable, so parts
//      the arm had cut off come back. Depth also acts: pixels much nearer than the object (the
//      robot in front of it) or much farther (what is behind it) are background. The cut uses
//      the colour models (two 5-component GMMs) learnt from the previous frame's result, frozen
//      (GC_EVAL_FREEZE_MODEL). The models are then re-learnt from this frame's result.
//   2. Fine: the upsampled coarse contour is refined at full resolution inside a narrow band
//      (±`refine_band_px`), together with the pixels the coarse cut left as probable background.
//      Each pixel's score is the log-likelihood ratio of the colour models plus the depth gate,
//      smoothed edge-aware (a joint bilateral filter guided by the colour) and thresholded at 0.
//   3. The largest connected component is kept, any other at least `keep_component_fraction`
//      of it (the arm can cut the visible object in two), and any piece next to the arm (the
//      rim seen past the arm's edge).
//   First frame (and after a loss): initialised from a configured prior, with no human in the
//   loop. A box in the robot base frame gives the first mask directly (what lies in it at a valid
//   depth). An image region is split by GrabCut from scratch. Either is plus a depth range.
//   docs/segmentation.md has the details and the measured IoU and speed.
//
// The robot is not the object: it is background whether it occludes the object or not.
// Host code: configuration errors and malformed frames throw; OpenCV stays in segmenter.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "host/camera/mask.hpp"
#include "host/camera/rgbd_frame.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

/// Where to look for the object on the first frame (and after a loss).
struct SegmentationPrior {
  enum class Kind { kImageRegion, kBaseBox };
  Kind kind = Kind::kImageRegion;
  /// kImageRegion: [u_min, v_min, u_max, v_max] [px], clipped to the image.
  std::array<double, 4> region_px{0.0, 0.0, 640.0, 480.0};
  /// kBaseBox: the object lies in this axis-aligned box of the robot base frame [m]: pixels whose
  /// back-projected depth falls inside it are probable object, all others background.
  std::array<double, 3> box_min_base_m{0.14, -0.10, 0.085};
  std::array<double, 3> box_max_base_m{0.38, 0.15, 0.20};
  /// The object is never nearer or farther than this from the camera [m]; applied on every
  /// frame (pixels outside it are background).
  std::array<double, 2> depth_range_m{0.2, 2.0};
};

struct SegmentationConfig {
  /// What the colour models see: kChroma = CIE Lab with the lightness scaled down by
  /// `lightness_weight` (so shading does not split the object), kBgr = the raw colour.
  enum class ColourSpace { kChroma, kBgr };
  ColourSpace colour_space = ColourSpace::kChroma;
  /// kChroma: the Lab lightness is scaled by this. 0 drops it (a, b only), 1 keeps full Lab. A
  /// little of it tells the object's shaded rim from a background of the same hue.
  double lightness_weight = 0.25;
  int downsample = 4;          ///< coarse level = full resolution / downsample
  int initial_iterations = 5;  ///< coarse GrabCut iterations when initialising from the prior
  double sure_foreground_margin_px = 12.0;  ///< previous mask eroded by this is sure object
  double search_margin_px = 16.0;  ///< beyond the previous mask dilated by this: sure background
  /// ... except pixels within this of the previous mask whose depth passes the depth gate: they
  /// stay probable background, so a part of the object the arm had cut off (and that moved
  /// farther than search_margin_px from the tracked part) is found again.
  double reacquire_margin_px = 64.0;
  double near_margin_m = 0.03;       ///< nearer than the object's near depth minus this: background
  double far_margin_m = 0.05;        ///< farther than the object's far depth plus this: background
  double depth_quantile = 0.01;      ///< the object's near/far depth: these quantiles of its depths
  double refine_band_px = 6.0;       ///< half-width of the full-resolution refinement band
  double refine_smoothing_px = 1.0;  ///< σ of the Gaussian smoothing the band's scores (0: none)
  /// The smoothing is edge-aware (a joint bilateral filter): a neighbour's vote is weighted by
  /// exp(−|Δf|²/2σ²), Δf its feature difference [8-bit counts], so it does not round the
  /// object's corners off or average a thin sliver away across a colour edge. 0: plain Gaussian.
  double refine_colour_sigma = 8.0;
  double keep_component_fraction = 0.002;  ///< keep components ≥ this × the largest (1: largest)
  /// A cut whose object pixels agree with the object's colour model (log-likelihood ratio > 0)
  /// less often than this counts as lost: the sure-object seed is a hard constraint, so without
  /// this check a vanished object would leave its seed tracked on whatever replaced it.
  double min_colour_agreement = 0.5;
  int min_area_px = 400;  ///< a smaller result counts as lost (re-initialise next frame)
  SegmentationPrior prior;
};

void bind(config::Section& s, SegmentationPrior& prior);
void bind(config::Section& s, SegmentationConfig& config);

enum class SegmentationState {
  kInitialised,  ///< this frame was segmented from the prior
  kTracked,      ///< this frame was segmented from the previous frame's mask
  kLost,         ///< nothing object-like found; the mask is empty, the next frame re-initialises
};

struct SegmentationResult {
  SegmentationState state = SegmentationState::kLost;
  std::size_t area_px = 0;    ///< object pixels in the mask
  double depth_near_m = 0.0;  ///< depth gate used on this frame [m]
  double depth_far_m = 0.0;
};

class Segmenter {
 public:
  /// @throws std::invalid_argument naming the field when the configuration is inconsistent.
  explicit Segmenter(const SegmentationConfig& config);
  ~Segmenter();
  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;
  Segmenter(const Segmenter&) = delete;
  Segmenter& operator=(const Segmenter&) = delete;

  /// Segments `frame` into `out` (resized to the frame; its storage is reused). Buffers are kept
  /// across frames, so after the first frame of a given size the segmenter's own images are not
  /// reallocated (cv::grabCut still allocates its graph internally).
  /// @throws std::invalid_argument when the frame's buffers do not match its size or the image is
  ///         smaller than 8×downsample pixels in either direction.
  [[nodiscard]] SegmentationResult segment(const RgbdFrame& frame, Mask& out);

  /// Forgets the previous frame: the next segment() initialises from the prior.
  void reset();

  [[nodiscard]] const SegmentationConfig& config() const { return config_; }

 private:
  struct Impl;
  SegmentationConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::host
