#include "target/control/loop.hpp"

#include <alloca.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "shared/config/config.hpp"
#include "shared/rt/clock.hpp"

namespace imp::control {

void bind(config::Section& s, RealtimeConfig& c) {
  s.boolean("sched_fifo", c.sched_fifo, "run the control thread with SCHED_FIFO");
  s.integer("priority", c.priority, {1, 99}, "SCHED_FIFO priority of the control thread");
  s.boolean("enforce_sched_fifo", c.enforce_sched_fifo,
            "fail start-up when SCHED_FIFO cannot be set (else: report and continue)");
  s.boolean("lock_memory", c.lock_memory, "mlockall(MCL_CURRENT | MCL_FUTURE) at start-up");
  s.boolean("enforce_lock_memory", c.enforce_lock_memory, "fail start-up when mlockall fails");
  s.integer("prefault_stack_bytes", c.prefault_stack_bytes, {0, 4 * 1024 * 1024},
            "bytes of the control thread's stack touched before the loop starts (0: none)");
  s.boolean("enforce_prefault", c.enforce_prefault,
            "fail start-up when the stack cannot be prefaulted by that much");
  s.integer("cpu", c.cpu, {-1, 1023}, "pin the control thread to this CPU (-1: no pinning)");
  s.integer("cpu_latency_us", c.cpu_latency_us, {-1, 1000000},
            "while the loop runs, hold a PM QoS request (/dev/cpu_dma_latency) that keeps CPUs "
            "out of idle states slower than this to leave [µs]; 0 for a real-time loop (-1: none)");
  s.boolean("enforce_cpu_latency", c.enforce_cpu_latency,
            "fail start-up when the CPU latency request cannot be made");
  s.integer("phase_us", c.phase_us, {-1, 1000000},
            "put every tick at a multiple of the period on CLOCK_MONOTONIC plus this offset [µs], "
            "less than the period, so that periodic work aligned the same way keeps its distance "
            "(-1: one period after start)");
}

std::int64_t first_deadline_ns(std::int64_t now_ns, std::int64_t period_ns,
                               std::int64_t phase_ns) {
  if (phase_ns < 0) return now_ns + period_ns;
  std::int64_t t = now_ns - now_ns % period_ns + phase_ns;  // CLOCK_MONOTONIC is never negative
  while (t <= now_ns) t += period_ns;
  return t;
}

namespace {

// Touches `bytes` of stack below the caller so that the pages are mapped before the loop.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096)
    p[i] = 0;
  if (bytes > 0) p[bytes - 1] = 0;
}

std::size_t thread_stack_size() {
  pthread_attr_t attr;
  std::size_t size = 0;
  if (pthread_getattr_np(pthread_self(), &attr) == 0) {
    (void)pthread_attr_getstacksize(&attr, &size);
    pthread_attr_destroy(&attr);
  }
  return size;
}

}  // namespace

std::string RealtimeLoop::start() {
  if (running()) return "control loop: already running";
  report_ = RealtimeReport{};
  const std::int64_t period_us = rt::s_to_ns(1.0 / controller_.config().rate_hz) / 1000;
  if (config_.phase_us >= period_us) {
    return "control loop: realtime.phase_us = " + std::to_string(config_.phase_us) +
           " is not less than the period (" + std::to_string(period_us) + " µs)";
  }
  if (config_.cpu_latency_us >= 0 && cpu_latency_fd_ < 0) {
    // The request lasts as long as the file stays open (Documentation/power/pm_qos_interface).
    const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    const auto value = static_cast<std::int32_t>(config_.cpu_latency_us);
    if (fd >= 0 && ::write(fd, &value, sizeof value) == static_cast<ssize_t>(sizeof value)) {
      cpu_latency_fd_ = fd;
      report_.cpu_latency_us = config_.cpu_latency_us;
    } else {
      const std::string why = std::string("CPU latency request (/dev/cpu_dma_latency) failed: ") +
                              std::strerror(errno) + " (needs root or write access to it)";
      if (fd >= 0) ::close(fd);
      if (config_.enforce_cpu_latency) return "control loop: " + why;
      report_.notes += why + "; ";
    }
  }
  if (config_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      const std::string why = std::string("mlockall failed: ") + std::strerror(errno) +
                              " (needs CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK)";
      if (config_.enforce_lock_memory) {
        release_cpu_latency();
        return "control loop: " + why;
      }
      report_.notes += why + "; ";
    } else {
      report_.memory_locked = true;
    }
  }
  stop_.store(false);
  thread_error_.clear();
  std::atomic<int> setup{0};  // 0 pending, 1 running, 2 failed
  thread_ = std::thread([this, &setup] { run(&setup); });
  while (setup.load(std::memory_order_acquire) == 0)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  if (setup.load(std::memory_order_acquire) == 2) {
    thread_.join();
    release_cpu_latency();
    return thread_error_;
  }
  return {};
}

void RealtimeLoop::release_cpu_latency() {
  if (cpu_latency_fd_ < 0) return;
  ::close(cpu_latency_fd_);  // drops the request
  cpu_latency_fd_ = -1;
}

void RealtimeLoop::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  release_cpu_latency();
}

void RealtimeLoop::run(std::atomic<int>* setup) {
  auto fail = [&](const std::string& why) {
    thread_error_ = "control loop: " + why;
    setup->store(2, std::memory_order_release);
  };
  if (config_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<int>(config_.cpu), &set);
    if (pthread_setaffinity_np(pthread_self(), sizeof(set), &set) != 0) {
      report_.notes += "could not pin to CPU " + std::to_string(config_.cpu) + "; ";
    } else {
      report_.cpu = static_cast<int>(config_.cpu);
    }
  }
  if (config_.sched_fifo) {
    sched_param sp{};
    sp.sched_priority = static_cast<int>(config_.priority);
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
      const std::string why = std::string("SCHED_FIFO priority ") +
                              std::to_string(config_.priority) + " refused: " + std::strerror(rc) +
                              " (needs CAP_SYS_NICE or an rtprio limit)";
      if (config_.enforce_sched_fifo) return fail(why);
      report_.notes += why + "; ";
    } else {
      report_.sched_fifo = true;
      report_.priority = static_cast<int>(config_.priority);
    }
  }
  if (config_.prefault_stack_bytes > 0) {
    const auto want = static_cast<std::size_t>(config_.prefault_stack_bytes);
    const std::size_t have = thread_stack_size();
    if (have == 0 || want + 64 * 1024 > have) {
      const std::string why = "cannot prefault " + std::to_string(want) + " bytes of a " +
                              std::to_string(have) + "-byte stack";
      if (config_.enforce_prefault) return fail(why);
      report_.notes += why + "; ";
    } else {
      prefault_stack(want);
      report_.stack_prefaulted_bytes = config_.prefault_stack_bytes;
    }
  }
  const std::int64_t period_ns = rt::s_to_ns(1.0 / controller_.config().rate_hz);
  running_.store(true, std::memory_order_release);
  setup->store(1, std::memory_order_release);  // `setup` must not be touched after this

  std::int64_t next = first_deadline_ns(rt::monotonic_ns(), period_ns, config_.phase_us * 1000);
  controller_.start(next - period_ns);
  while (!stop_.load(std::memory_order_acquire)) {
    rt::sleep_until_ns(next);
    const std::int64_t now = rt::monotonic_ns();
    (void)controller_.tick(now, now - next);
    ticks_.fetch_add(1, std::memory_order_relaxed);
    next += period_ns;
    const std::int64_t after = rt::monotonic_ns();
    if (after > next) {
      const std::int64_t skipped = (after - next) / period_ns + 1;
      next += skipped * period_ns;
      missed_.fetch_add(static_cast<std::uint64_t>(skipped), std::memory_order_relaxed);
    }
  }
  controller_.stop(rt::monotonic_ns());
  running_.store(false, std::memory_order_release);
}

}  // namespace imp::control
