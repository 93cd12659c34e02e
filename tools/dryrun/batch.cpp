#include "tools/dryrun/batch.hpp"

#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace imp::dryrun {

namespace {

class Batch {
 public:
  Batch(std::vector<BatchJob> jobs, const host::PipelineConfig& pipeline,
        const control::ControllerConfig& controller, const BatchOptions& options)
      : pipeline_(for_workers(pipeline, options.workers)),
        controller_(controller),
        options_(options),
        queue_(std::make_move_iterator(jobs.begin()), std::make_move_iterator(jobs.end())),
        slots_(static_cast<std::size_t>(std::max(1, options.workers))) {}

  void run() {
    std::vector<std::thread> threads;
    for (std::size_t w = 0; w < slots_.size(); ++w) threads.emplace_back([this, w] { work(w); });
    for (std::thread& t : threads) t.join();
    if (options_.progress) std::fputs("\n", stderr);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  struct Slot {
    bool busy = false;
    int number = 0;
    std::string label;
    double t_s = 0.0, duration_s = 0.0;
  };

  void work(std::size_t w) {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      // Follow-ups can still arrive while any job runs.
      cv_.wait(lock, [this] { return error_ || !queue_.empty() || running_ == 0; });
      if (error_ || queue_.empty()) {
        cv_.notify_all();
        return;
      }
      BatchJob job = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
      slots_[w] = Slot{true, ++started_, job.label, 0.0, job.seconds};
      print_locked();
      lock.unlock();

      std::vector<BatchJob> next;
      std::exception_ptr failure;
      try {
        ExperimentOptions o;
        o.duration_s = job.seconds;
        o.baselines = job.baselines;
        o.demonstration = job.demonstration.get();
        o.progress = [this, w](double t, double d) {
          const std::lock_guard<std::mutex> g(mu_);
          slots_[w].t_s = t;
          slots_[w].duration_s = d;
          print_locked();
        };
        ExperimentResult r = run_experiment(job.scenario, job.task, pipeline_, controller_, o);
        const std::lock_guard<std::mutex> g(done_mu_);
        if (job.done) next = job.done(std::move(r));
      } catch (...) {
        failure = std::current_exception();
      }

      lock.lock();
      --running_;
      ++finished_;
      slots_[w].busy = false;
      if (failure && !error_) error_ = failure;
      for (BatchJob& j : next) queue_.push_back(std::move(j));
      print_locked();
      cv_.notify_all();
    }
  }

  void print_locked() const {
    if (!options_.progress) return;
    std::string line = "\rimp eval: " + std::to_string(finished_) + "/" +
                       std::to_string(std::max(options_.expected_jobs, started_)) + " runs done";
    for (const Slot& s : slots_) {
      if (!s.busy) continue;
      char part[160];
      std::snprintf(part, sizeof part, " | %d %s %4.1f/%.0f s", s.number, s.label.c_str(), s.t_s,
                    s.duration_s);
      line += part;
    }
    // Pad so a shorter line overwrites the previous one.
    std::fprintf(stderr, "%-*s", static_cast<int>(std::max<std::size_t>(line.size(), 110)),
                 line.c_str());
    std::fflush(stderr);
  }

  /// Runs side by side already fill the cores: each run's FEM tracker without helper threads
  /// (the results are the same with any FemTrackerConfig::threads).
  static host::PipelineConfig for_workers(host::PipelineConfig c, int workers) {
    if (workers > 1) c.tracker.threads = 1;
    return c;
  }
  const host::PipelineConfig pipeline_;
  const control::ControllerConfig& controller_;
  const BatchOptions options_;
  std::mutex mu_;       // queue, counters, slots, progress line
  std::mutex done_mu_;  // one `done` at a time
  std::condition_variable cv_;
  std::deque<BatchJob> queue_;
  std::vector<Slot> slots_;
  int running_ = 0, started_ = 0, finished_ = 0;
  std::exception_ptr error_;
};

}  // namespace

void run_batch(std::vector<BatchJob> jobs, const host::PipelineConfig& pipeline,
               const control::ControllerConfig& controller, const BatchOptions& options) {
  Batch(std::move(jobs), pipeline, controller, options).run();
}

int default_batch_workers() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return static_cast<int>(std::clamp(n, 1L, 4L));
}

}  // namespace imp::dryrun
