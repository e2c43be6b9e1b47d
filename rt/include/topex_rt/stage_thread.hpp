// One thread per pipeline stage, named, optionally pinned to a core and given SCHED_FIFO
// priority (DESIGN.md, "The real-time pipeline": "Threads can be pinned to cores and given
// real-time priority when the process has the right; without it they still run, and say so
// once").
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <stop_token>
#include <string>
#include <thread>

#include "topex_rt/doorbell.hpp"

namespace topex::rt {

/// How to run a stage thread. Plain values, filled from the daemon's config.
struct StageThreadConfig {
  std::string name;                         // thread name; the kernel keeps 15 characters
  int core = -1;                            // CPU to pin to; -1 = not pinned
  int fifo_priority = 0;                    // SCHED_FIFO priority 1..99; 0 = normal
  std::chrono::milliseconds idle_wait{20};  // longest doorbell sleep of an idle step loop
};

/// What the thread actually got, for the daemon's stats.
struct StageThreadApplied {
  std::string name;       // as the kernel reports it (pthread_getname_np)
  int core = -1;          // core the thread is pinned to; -1 = not pinned
  int pin_error = 0;      // errno of a refused pin (EINVAL: no such core in our cpuset)
  int fifo_priority = 0;  // SCHED_FIFO priority in effect; 0 = normal scheduling
  int fifo_error = 0;     // errno of a refused priority (EPERM: the process lacks the right)

  [[nodiscard]] bool pinned() const noexcept { return core >= 0; }
  [[nodiscard]] bool fifo() const noexcept { return fifo_priority > 0; }
};

/// A stage's thread: applies StageThreadConfig on itself, then runs the stage until stopped.
///
/// Two shapes of stage:
///  - Step: `bool step()` is called in a loop; when it returns false (no work) the thread
///    sleeps on the given Doorbell, at most config.idle_wait, so that an idle stage costs no
///    CPU and the producer only has to ring() (never blocks). The loop ends when a stop is
///    requested; request_stop() rings the doorbell, so a sleeping stage sees it at once.
///  - Body: `void body(std::stop_token)` runs once and must return soon after a stop is
///    requested (for stages that wait on something else, e.g. a socket with a timeout).
///
/// The constructor returns once the settings are applied, so applied() is final. A refused
/// pin is logged (warn, default spdlog logger) every time; a refused SCHED_FIFO (EPERM) only
/// for the first thread of the process. Those lines come from the constructing thread, never
/// from the stage thread. An exception escaping step or body terminates the process, as for
/// any std::thread. The destructor requests a stop and joins: no thread outlives its object.
class StageThread {
 public:
  using Step = std::function<bool()>;
  using Body = std::function<void(std::stop_token)>;

  /// Throws std::invalid_argument on an empty name, core < -1, a priority outside
  /// [0, sched_get_priority_max(SCHED_FIFO)] or a non-positive idle_wait. wake must outlive
  /// the StageThread.
  StageThread(StageThreadConfig config, Doorbell& wake, Step step);
  StageThread(StageThreadConfig config, Body body);
  ~StageThread();

  StageThread(const StageThread&) = delete;
  StageThread& operator=(const StageThread&) = delete;
  StageThread(StageThread&&) = delete;
  StageThread& operator=(StageThread&&) = delete;

  /// Asks the stage to stop and wakes it; does not wait. Safe to call more than once.
  void request_stop() noexcept;
  /// Waits for the thread to end. Call after request_stop(), or when the body ends by itself.
  void join();
  /// request_stop() then join().
  void stop();

  [[nodiscard]] const StageThreadConfig& config() const noexcept { return config_; }
  [[nodiscard]] const StageThreadApplied& applied() const noexcept { return applied_; }
  /// The stage's step loop or body has returned.
  [[nodiscard]] bool finished() const noexcept {
    return finished_.load(std::memory_order_acquire);
  }

 private:
  void start(Body body);

  StageThreadConfig config_;
  Doorbell* wake_ = nullptr;  // rung by request_stop() in the Step shape
  StageThreadApplied applied_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> finished_{false};
  std::jthread thread_;  // last: started after, and joined before, everything above
};

/// True once any stage thread of this process was refused SCHED_FIFO for lack of the right
/// (the condition the once-per-process warning reports).
[[nodiscard]] bool fifo_refused_in_process() noexcept;

}  // namespace topex::rt
