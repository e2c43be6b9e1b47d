#pragma once
// Garbage for the flood tests: a pool of random and near-valid datagrams for each protocol
// topexd reads, a paced UDP flooder, and a control-socket client that sends what it must refuse.

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace topex::daemon::test {

using Bytes = std::vector<std::uint8_t>;

enum class Port { kMavlink, kVlp16, kScan };

// What a flood sends to one port: half random bytes, half near-valid datagrams of its protocol.
std::vector<Bytes> garbagePool(Port port, std::size_t n, std::uint32_t seed);

// Sends the pool round and round to `port` with sendmmsg, paced to `rate` datagrams a second,
// until `limit` datagrams are sent or `duration` is over.
class Flooder {
 public:
  Flooder(int port, std::vector<Bytes> pool, double rate, std::uint64_t limit,
          std::chrono::milliseconds duration)
      : pool_(std::move(pool)) {
    thread_ = std::thread([this, port, rate, limit, duration] { run(port, rate, limit, duration); });
  }
  ~Flooder() { join(); }
  Flooder(const Flooder&) = delete;
  Flooder& operator=(const Flooder&) = delete;

  void join() {
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t sent() const { return sent_; }
  double seconds() const { return seconds_; }
  double rate() const { return seconds_ > 0 ? static_cast<double>(sent_) / seconds_ : 0.0; }

 private:
  void run(int port, double rate, std::uint64_t limit, std::chrono::milliseconds duration);

  std::vector<Bytes> pool_;
  std::uint64_t sent_ = 0;
  double seconds_ = 0.0;
  std::thread thread_;
};

// Connections that each send garbage lines then (every other one) an over-long line, and read the
// error answers; until `duration` is over.
struct ControlFlood {
  std::uint64_t connections = 0;
  std::uint64_t lines = 0;      // garbage lines sent
  std::uint64_t long_lines = 0; // over-long lines sent
  std::uint64_t answers = 0;    // error answers received
};

ControlFlood floodControlSocket(const std::string& path, std::chrono::milliseconds duration,
                                std::uint32_t seed);

// The daemon's `status` answer over the control socket, as a client would ask for it.
std::optional<nlohmann::json> ctlStatus(const std::string& path);

}  // namespace topex::daemon::test
