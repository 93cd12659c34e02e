// The pipeline on two threads, for real time: frame k+1 is segmented and back-projected
// (Pipeline::front, thread "front") while frame k is tracked, flattened and encoded
// (Pipeline::back, thread "back"). Each thread holds one frame at a time; a third frame waits in
// a single input slot.
//
//   OverlappedPipeline run(pipeline, [](const PipelineOutput& out) { publish(out); });
//   run.submit(frame);   // per camera frame, from the camera thread
//   run.stop();          // drains what was submitted, joins the threads
//
// Input policy: with `drop_when_busy` (a live camera) a frame arriving while the input slot is
// still full replaces the waiting one (latest wins, counted in dropped()); without it (files,
// the simulator) submit() waits for the slot, so nothing is lost.
// The sink runs on the back thread; the output's pointers are valid during the call only.
// Host code: threads and locks are fine here (the target's RT rules do not apply).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include "host/pipeline/pipeline.hpp"

namespace imp::host {

class OverlappedPipeline {
 public:
  using Sink = std::function<void(const PipelineOutput&)>;

  /// Starts the two threads. `pipeline` must outlive this object and must not be used
  /// elsewhere until stop() returns.
  OverlappedPipeline(Pipeline& pipeline, Sink sink, bool drop_when_busy = false);
  ~OverlappedPipeline();  ///< stop()
  OverlappedPipeline(const OverlappedPipeline&) = delete;
  OverlappedPipeline& operator=(const OverlappedPipeline&) = delete;

  /// Hands a frame over (copied). Returns false after stop().
  bool submit(const RgbdFrame& frame);
  /// Processes every frame already submitted, then joins the threads. Idempotent.
  void stop();

  [[nodiscard]] std::uint64_t submitted() const;
  [[nodiscard]] std::uint64_t dropped() const;

 private:
  void front_loop();
  void back_loop();

  Pipeline& pipeline_;
  Sink sink_;
  bool drop_when_busy_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool stopping_ = false;
  bool stopped_ = false;
  // Input slot (camera → front).
  RgbdFrame input_;
  bool input_full_ = false;
  // Handoff (front → back): two buffers, one being filled by front, one read by back.
  FrontResult work_[2];
  int ready_ = -1;      ///< index of a filled buffer waiting for back, −1 none
  int in_back_ = -1;    ///< index back is working on, −1 none
  bool front_busy_ = false;
  std::uint64_t submitted_ = 0;
  std::uint64_t dropped_ = 0;
  std::thread front_;
  std::thread back_;
};

}  // namespace imp::host
