// Segmentation speed on one core, 640×480: the coarse-to-fine Segmenter beside full-resolution
// cv::grabCut on the same frames, in the same run. Frames: the ray-cast breathing balloon with the
// arm sweeping across it (hiding 30–50 %), played forwards then backwards so tracking never
// jumps. cv::grabCut tracks too: its own previous result (the true mask before its first frame)
// becomes the trimap (eroded 12 px: sure object; dilated 16 px: probable; beyond: background),
// then `kGrabCutIterations` iterations with GC_INIT_WITH_MASK on the full image.
//
// Per-frame times are thread CPU times (the machine is shared); the summary printed after the
// benchmarks gives medians, the ratio and the IoU of both against the ray-cast truth.
//
// `imp bench` pairs BM_Segment (the coarse-to-fine Segmenter) with BM_Segment_Baseline (the
// full-resolution cv::grabCut) and prints ratio = Segmenter / grabCut per frame (goal, DESIGN.md
// §9: ≤ 0.1, and ≥ 30 frames/s on one core: counter fps_cpu). Each repetition plays the next
// kTimedFrames playback steps, the same ones for both (a fixed iteration count on both keeps
// their names paired: ".../iterations:10"; ten frames keep grabCut's share of `imp bench` under
// a minute). `--benchmark_repetitions=6` covers the whole 58-step forwards-backwards playback.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "host/segmentation/segmenter.hpp"
#include "tests/host/segmentation/synthetic_scene.hpp"

namespace imp::host {
namespace {

constexpr int kFrames = 30;
constexpr int kGrabCutIterations = 3;
constexpr int kTimedFrames = 10;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

const std::vector<test::SyntheticFrame>& frames() {
  static const std::vector<test::SyntheticFrame> f = test::breathing_sequence(kFrames, 7);
  return f;
}

// Frame index of step s of the forwards-backwards playback.
std::size_t ping_pong(std::size_t s) {
  const std::size_t period = 2 * kFrames - 2;
  const std::size_t p = s % period;
  return p < kFrames ? p : period - p;
}

struct Summary {
  std::vector<double> ms;
  std::vector<double> iou;
  std::vector<double> wrong;     ///< pixels labelled otherwise than the truth, per frame
  std::vector<std::size_t> step;  ///< playback step of each sample
};
Summary g_ours;
Summary g_grabcut;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
double maximum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}
double minimum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v)
    s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// Each run (repetition) plays on from where the previous one stopped, so N repetitions cover
// N × kTimedFrames different playback steps.
std::size_t next_step(const Summary& sum) {
  return sum.step.empty() ? 1 : sum.step.back() + 1;
}

// IoU rounds to 1.0000 within a few pixels of a 40 000-pixel object: the count is the exact
// comparison.
double wrong_pixels(const Mask& result, const Mask& truth) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < truth.data.size(); ++i)
    n += (result.data[i] != 0) != (truth.data[i] != 0);
  return static_cast<double>(n);
}

// This run's samples [first, end): median thread CPU per frame, frames/s on one core, mean IoU.
void report_run(benchmark::State& state, const Summary& sum, std::size_t first) {
  const std::vector<double> ms(sum.ms.begin() + static_cast<std::ptrdiff_t>(first), sum.ms.end());
  const std::vector<double> iou(sum.iou.begin() + static_cast<std::ptrdiff_t>(first),
                                sum.iou.end());
  const double m = median(ms);
  state.counters["cpu_ms"] = m;
  state.counters["fps_cpu"] = m > 0.0 ? 1e3 / m : 0.0;
  state.counters["iou"] = mean(iou);
}

SegmentationConfig config() {
  SegmentationConfig c;
  c.prior.kind = SegmentationPrior::Kind::kBaseBox;
  return c;
}

void BM_Segment(benchmark::State& state) {
  cv::setNumThreads(0);
  const auto& f = frames();
  Segmenter seg(config());
  Mask out;
  const std::size_t first = g_ours.ms.size();
  std::size_t step = next_step(g_ours);
  (void)seg.segment(f[ping_pong(step - 1)].frame, out);  // initialise from the prior (not timed)
  for (auto _ : state) {
    const std::size_t k = ping_pong(step++);
    const double t0 = thread_cpu_ms();
    const SegmentationResult r = seg.segment(f[k].frame, out);
    const double t1 = thread_cpu_ms();
    benchmark::DoNotOptimize(r);
    g_ours.ms.push_back(t1 - t0);
    g_ours.iou.push_back(intersection_over_union(out, f[k].object));
    g_ours.wrong.push_back(wrong_pixels(out, f[k].object));
    g_ours.step.push_back(step - 1);
  }
  report_run(state, g_ours, first);
}
BENCHMARK(BM_Segment)->Unit(benchmark::kMillisecond)->Iterations(kTimedFrames);

void BM_Segment_Baseline(benchmark::State& state) {
  cv::setNumThreads(0);
  const auto& f = frames();
  const int w = f[0].frame.width();
  const int h = f[0].frame.height();
  const cv::Mat fg_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(25, 25));
  const cv::Mat search_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(33, 33));
  cv::Mat prev, sure, search, trimap, bgd, fgd;
  Mask out;
  out.reshape(w, h);
  const std::size_t first = g_grabcut.ms.size();
  std::size_t step = next_step(g_grabcut);
  for (auto _ : state) {
    const std::size_t k = ping_pong(step);
    const std::size_t k_prev = ping_pong(step - 1);
    ++step;
    if (prev.empty()) {
      prev =
          cv::Mat(h, w, CV_8UC1, const_cast<std::uint8_t*>(f[k_prev].object.data.data())).clone();
    }
    const cv::Mat bgr(h, w, CV_8UC3, const_cast<std::uint8_t*>(f[k].frame.bgr.data()));
    const double t0 = thread_cpu_ms();
    cv::erode(prev, sure, fg_kernel);
    cv::dilate(prev, search, search_kernel);
    trimap.create(h, w, CV_8UC1);
    trimap.setTo(cv::GC_BGD);
    trimap.setTo(cv::GC_PR_BGD, search);
    trimap.setTo(cv::GC_PR_FGD, prev);
    trimap.setTo(cv::GC_FGD, sure);
    cv::grabCut(bgr, trimap, cv::Rect(), bgd, fgd, kGrabCutIterations, cv::GC_INIT_WITH_MASK);
    const double t1 = thread_cpu_ms();
    for (std::size_t i = 0; i < out.data.size(); ++i) {
      out.data[i] = (trimap.data[i] & 1) ? Mask::kObject : Mask::kBackground;
      prev.data[i] = out.data[i];
    }
    g_grabcut.ms.push_back(t1 - t0);
    g_grabcut.iou.push_back(intersection_over_union(out, f[k].object));
    g_grabcut.wrong.push_back(wrong_pixels(out, f[k].object));
    g_grabcut.step.push_back(step - 1);
  }
  report_run(state, g_grabcut, first);
}
BENCHMARK(BM_Segment_Baseline)->Unit(benchmark::kMillisecond)->Iterations(kTimedFrames);

}  // namespace
}  // namespace imp::host

int main(int argc, char** argv) {
  using namespace imp::host;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  (void)frames();  // render before timing anything
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The summary goes to stderr: stdout carries the benchmark output (JSON under `imp bench`).
  const double ours = median(g_ours.ms);
  const double theirs = median(g_grabcut.ms);
  if (!g_ours.ms.empty()) {
    std::fprintf(stderr,
        "coarse-to-fine Segmenter: median %.2f ms/frame CPU = %.0f frames/s on one core "
        "(%zu frames), IoU min %.4f mean %.4f\n",
        ours, 1e3 / ours, g_ours.ms.size(), minimum(g_ours.iou), mean(g_ours.iou));
  }
  if (!g_grabcut.ms.empty()) {
    std::fprintf(stderr,
        "full-resolution cv::grabCut (%d iterations): median %.1f ms/frame CPU "
        "(%zu frames), IoU min %.4f mean %.4f\n",
        kGrabCutIterations, theirs, g_grabcut.ms.size(), minimum(g_grabcut.iou),
        mean(g_grabcut.iou));
  }
  if (!g_ours.ms.empty() && !g_grabcut.ms.empty()) {
    // The Segmenter's IoU and errors over the same playback steps as cv::grabCut's (its first
    // pass).
    std::vector<double> same_iou;
    std::vector<double> same_wrong;
    for (std::size_t i = 0; i < g_ours.iou.size(); ++i) {
      if (g_ours.step[i] <= g_grabcut.step.back()) {
        same_iou.push_back(g_ours.iou[i]);
        same_wrong.push_back(g_ours.wrong[i]);
      }
    }
    same_iou.resize(std::min(same_iou.size(), g_grabcut.iou.size()));
    same_wrong.resize(same_iou.size());
    std::fprintf(stderr,
        "on the same %zu frames: Segmenter IoU min %.5f mean %.5f, wrong pixels/frame mean %.1f "
        "max %.0f; cv::grabCut IoU min %.5f mean %.5f, wrong pixels/frame mean %.1f max %.0f\n",
        same_iou.size(), minimum(same_iou), mean(same_iou), mean(same_wrong), maximum(same_wrong),
        minimum(g_grabcut.iou), mean(g_grabcut.iou), mean(g_grabcut.wrong),
        maximum(g_grabcut.wrong));
  }
  if (ours > 0.0 && theirs > 0.0) {
    std::fprintf(stderr, "speed-up (median full-resolution grabCut / median Segmenter): %.1fx\n",
                 theirs / ours);
  }
  return 0;
}
