#include "host/pipeline/overlapped_pipeline.hpp"

#include <utility>

namespace imp::host {

OverlappedPipeline::OverlappedPipeline(Pipeline& pipeline, Sink sink, bool drop_when_busy)
    : pipeline_(pipeline), sink_(std::move(sink)), drop_when_busy_(drop_when_busy) {
  front_ = std::thread([this] { front_loop(); });
  back_ = std::thread([this] { back_loop(); });
}

OverlappedPipeline::~OverlappedPipeline() { stop(); }

bool OverlappedPipeline::submit(const RgbdFrame& frame) {
  std::unique_lock lock(mutex_);
  if (stopping_) return false;
  if (input_full_) {
    if (drop_when_busy_) {
      ++dropped_;
    } else {
      changed_.wait(lock, [&] { return !input_full_ || stopping_; });
      if (stopping_) return false;
    }
  }
  input_ = frame;  // reuses input_'s buffers once they have the image size
  input_full_ = true;
  ++submitted_;
  changed_.notify_all();
  return true;
}

void OverlappedPipeline::front_loop() {
  RgbdFrame frame;
  while (true) {
    int slot = -1;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return input_full_ || stopping_; });
      if (!input_full_) return;  // stopping and drained
      std::swap(frame, input_);
      input_full_ = false;
      front_busy_ = true;  // before waiting: back must not take "nothing left" for the end
      changed_.notify_all();
      // The buffer back is not reading, once the previous result has been taken.
      changed_.wait(lock, [&] { return ready_ < 0; });
      slot = in_back_ == 0 ? 1 : 0;
    }
    pipeline_.front(frame, work_[slot]);
    {
      std::lock_guard lock(mutex_);
      ready_ = slot;
      front_busy_ = false;
      changed_.notify_all();
    }
  }
}

void OverlappedPipeline::back_loop() {
  while (true) {
    int slot = -1;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] {
        return ready_ >= 0 || (stopping_ && !input_full_ && !front_busy_);
      });
      if (ready_ < 0) return;  // stopping and everything processed
      slot = ready_;
      ready_ = -1;
      in_back_ = slot;
      changed_.notify_all();
    }
    const PipelineOutput& out = pipeline_.back(work_[slot]);
    if (sink_) sink_(out);
    {
      std::lock_guard lock(mutex_);
      in_back_ = -1;
      changed_.notify_all();
    }
  }
}

void OverlappedPipeline::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    stopping_ = true;
    stopped_ = true;
    changed_.notify_all();
  }
  if (front_.joinable()) front_.join();
  {
    // Front has finished; wake back so that it sees the end condition.
    std::lock_guard lock(mutex_);
    changed_.notify_all();
  }
  if (back_.joinable()) back_.join();
}

std::uint64_t OverlappedPipeline::submitted() const {
  std::lock_guard lock(mutex_);
  return submitted_;
}

std::uint64_t OverlappedPipeline::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace imp::host
