#include "topex_rt/stage_thread.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <spdlog/spdlog.h>

namespace topex::rt {
namespace {

// Process-wide by nature: the warning is once per process, not per thread.
std::atomic<bool> g_fifo_refused{false};

constexpr std::size_t kMaxNameLength = 15;  // TASK_COMM_LEN - 1

void validate(const StageThreadConfig& c) {
  if (c.name.empty()) {
    throw std::invalid_argument("StageThread: empty name");
  }
  if (c.core < -1) {
    throw std::invalid_argument("StageThread '" + c.name + "': core must be -1 or >= 0");
  }
  const int max_priority = sched_get_priority_max(SCHED_FIFO);
  if (c.fifo_priority < 0 || c.fifo_priority > max_priority) {
    throw std::invalid_argument("StageThread '" + c.name + "': fifo_priority must be in [0, " +
                                std::to_string(max_priority) + "]");
  }
  if (c.idle_wait <= std::chrono::milliseconds::zero()) {
    throw std::invalid_argument("StageThread '" + c.name + "': idle_wait must be positive");
  }
}

// Runs on the new thread, before the stage, so the stage never runs with the wrong settings.
StageThreadApplied apply_to_this_thread(const StageThreadConfig& c) {
  StageThreadApplied a;
  const pthread_t self = pthread_self();
  const std::string name = c.name.substr(0, kMaxNameLength);
  (void)pthread_setname_np(self, name.c_str());
  char kernel_name[kMaxNameLength + 1] = {};
  if (pthread_getname_np(self, kernel_name, sizeof kernel_name) == 0) {
    a.name = kernel_name;
  }
  if (c.core >= 0) {
    if (c.core >= CPU_SETSIZE) {
      a.pin_error = EINVAL;
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(c.core, &set);
      a.pin_error = pthread_setaffinity_np(self, sizeof set, &set);
      a.core = a.pin_error == 0 ? c.core : -1;
    }
  }
  if (c.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = c.fifo_priority;
    a.fifo_error = pthread_setschedparam(self, SCHED_FIFO, &param);
    a.fifo_priority = a.fifo_error == 0 ? c.fifo_priority : 0;
  }
  return a;
}

void log_refusals(const StageThreadConfig& c, const StageThreadApplied& a) {
  if (a.pin_error != 0) {
    spdlog::warn("stage thread '{}': cannot pin to core {} ({}); it runs unpinned", c.name,
                 c.core, std::strerror(a.pin_error));
  }
  if (a.fifo_error == EPERM) {
    if (!g_fifo_refused.exchange(true)) {
      spdlog::warn(
          "stage threads run at normal priority: SCHED_FIFO needs CAP_SYS_NICE or an "
          "RLIMIT_RTPRIO of at least the configured priority (first refused: '{}', "
          "priority {}); said once per process",
          c.name, c.fifo_priority);
    }
  } else if (a.fifo_error != 0) {
    spdlog::warn("stage thread '{}': SCHED_FIFO priority {} refused ({}); normal priority",
                 c.name, c.fifo_priority, std::strerror(a.fifo_error));
  }
}

}  // namespace

bool fifo_refused_in_process() noexcept { return g_fifo_refused.load(); }

StageThread::StageThread(StageThreadConfig config, Doorbell& wake, Step step)
    : config_(std::move(config)), wake_(&wake) {
  validate(config_);
  const std::chrono::nanoseconds idle = config_.idle_wait;
  start([&wake, idle, step = std::move(step)](std::stop_token stop) {
    while (!stop.stop_requested()) {
      // Token before looking for work: a ring between the look and the wait is not lost.
      const std::uint32_t token = wake.token();
      if (!step() && !stop.stop_requested()) {
        wake.wait(token, idle);
      }
    }
  });
}

StageThread::StageThread(StageThreadConfig config, Body body) : config_(std::move(config)) {
  validate(config_);
  start(std::move(body));
}

void StageThread::start(Body body) {
  thread_ = std::jthread([this, body = std::move(body)](std::stop_token stop) {
    applied_ = apply_to_this_thread(config_);
    ready_.store(true, std::memory_order_release);
    ready_.notify_one();
    body(std::move(stop));
    finished_.store(true, std::memory_order_release);
  });
  ready_.wait(false, std::memory_order_acquire);
  log_refusals(config_, applied_);
}

StageThread::~StageThread() { stop(); }

void StageThread::request_stop() noexcept {
  thread_.request_stop();
  if (wake_ != nullptr) {
    wake_->ring();
  }
}

void StageThread::join() {
  if (thread_.joinable()) {
    thread_.join();
  }
}

void StageThread::stop() {
  request_stop();
  join();
}

}  // namespace topex::rt
