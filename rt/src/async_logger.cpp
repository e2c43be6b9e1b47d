#include "topex_rt/async_logger.hpp"

#include <pthread.h>

#include <utility>

namespace topex::rt {

AsyncLogger make_async_logger(const AsyncLoggerConfig& config,
                              std::vector<spdlog::sink_ptr> sinks) {
  AsyncLogger out;
  const std::string thread_name = config.thread_name.substr(0, 15);
  out.pool = std::make_shared<spdlog::details::thread_pool>(
      config.queue_size, 1,
      [thread_name] { (void)pthread_setname_np(pthread_self(), thread_name.c_str()); });
  out.logger = std::make_shared<spdlog::async_logger>(
      config.name, sinks.begin(), sinks.end(), out.pool,
      spdlog::async_overflow_policy::overrun_oldest);
  return out;
}

}  // namespace topex::rt
