// An spdlog logger whose calls only enqueue: formatting and I/O run on a logging thread of
// its own (STYLE.md: "log asynchronously, rate-limited"). A full queue overwrites its oldest
// message instead of blocking the caller.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/async_logger.h>
#include <spdlog/details/thread_pool.h>

namespace topex::rt {

/// Settings of make_async_logger().
struct AsyncLoggerConfig {
  std::string name = "topex";             // spdlog logger name
  std::size_t queue_size = 8192;          // messages; the oldest is overwritten when full
  std::string thread_name = "topex-log";  // name of the logging thread (15 characters kept)
};

/// The logger and the thread pool that runs it. spdlog's async logger only holds a weak
/// reference to its pool: keep this object alive as long as anyone logs through `logger`.
/// Destroying it writes out every queued message, then joins the logging thread.
struct AsyncLogger {
  std::shared_ptr<spdlog::details::thread_pool> pool;
  std::shared_ptr<spdlog::async_logger> logger;
};

/// Builds an asynchronous logger over sinks (not registered with spdlog's registry).
[[nodiscard]] AsyncLogger make_async_logger(const AsyncLoggerConfig& config,
                                            std::vector<spdlog::sink_ptr> sinks);

}  // namespace topex::rt
