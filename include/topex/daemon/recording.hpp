#pragma once
// Recordings of what reached the daemon from the network: every inbound datagram, from the
// sensor and from the autopilot, with its arrival time, in rotated files of a folder
// (docs/recording.md). A Recorder writes them from its own thread, fed through one bounded
// edge per receiving thread, so no stage ever waits on the disk; a RecordingReader reads them
// back in order for replay.

#include "topex_rt/clock.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/stage_thread.hpp"

#include <spdlog/logger.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <vector>

namespace topex::daemon {

// Who sent a recorded datagram.
enum class Channel : std::uint8_t { Autopilot = 0, Sensor = 1 };

inline constexpr std::size_t kMaxRecordedDatagram = 2048;  // longer ones are cut (and counted)
inline constexpr char kRecordingMagic[8] = {'T', 'P', 'X', 'R', 'E', 'C', '0', '1'};

struct RecordedDatagram {
  RecordedDatagram() = default;
  // Copies at most kMaxRecordedDatagram bytes.
  RecordedDatagram(std::int64_t arrival, Channel from, std::span<const std::uint8_t> data) noexcept
      : arrival_ns(arrival),
        channel(from),
        size(static_cast<std::uint16_t>(std::min(data.size(), kMaxRecordedDatagram))) {
    std::copy_n(data.begin(), size, bytes.begin());
  }

  std::int64_t arrival_ns = 0;  // since the recording began
  Channel channel = Channel::Sensor;
  std::uint16_t size = 0;
  std::array<std::uint8_t, kMaxRecordedDatagram> bytes{};

  std::span<const std::uint8_t> view() const noexcept { return {bytes.data(), size}; }
};

// A recording folder that cannot be read or written; what() names the file.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecorderSettings {
  std::string dir;                    // created if missing
  std::string sensor;                 // "vlp16" | "scan": what the sensor channel carries
  std::size_t max_file_bytes = 256u << 20;  // a file this large is closed and the next begun
  std::size_t max_files = 8;          // the oldest files beyond this are deleted
  std::size_t edge_capacity = 4096;   // datagrams waiting per receiving thread
};

struct RecorderStats {
  std::uint64_t recorded = 0;
  std::uint64_t dropped = 0;    // an edge was full: the disk fell behind
  std::uint64_t cut = 0;        // longer than kMaxRecordedDatagram
  std::uint64_t write_errors = 0;
  std::uint64_t files = 0;      // begun
  std::uint64_t files_deleted = 0;
  std::uint64_t bytes = 0;
};

// Writes the recording. `tap(channel)` gives each receiving thread its edge (one producer per
// channel); Recorder's thread drains both to disk.
class Recorder {
 public:
  // Creates the folder and the first file now, so a bad path fails at start-up.
  Recorder(RecorderSettings settings, rt::TimePoint t0, std::shared_ptr<spdlog::logger> logger);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // From the channel's one receiving thread; never blocks. Counted as dropped when full.
  void record(Channel channel, std::span<const std::uint8_t> bytes, rt::TimePoint arrival) noexcept;

  void start();
  // Drains what is queued, closes the file and joins.
  void stop();
  RecorderStats stats() const;

 private:
  void run(std::stop_token stop);
  std::size_t drain();
  void write(const RecordedDatagram& d);
  void openNext();

  RecorderSettings settings_;
  rt::TimePoint t0_;
  std::shared_ptr<spdlog::logger> logger_;
  std::array<std::unique_ptr<rt::PolicyRing<RecordedDatagram>>, 2> edges_;
  std::array<std::uint64_t, 2> cut_{};  // per producer

  // Writer thread only (and the constructor).
  std::ofstream file_;
  std::filesystem::path path_;
  std::size_t file_bytes_ = 0;
  std::uint64_t file_index_ = 0;
  std::vector<std::filesystem::path> written_;
  RecordedDatagram scratch_;
  bool error_logged_ = false;

  std::atomic<std::uint64_t> recorded_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<std::uint64_t> files_{0};
  std::atomic<std::uint64_t> deleted_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<bool> stopped_{false};

  std::optional<rt::StageThread> thread_;
};

// Reads a recording folder's files in order.
class RecordingReader {
 public:
  // Throws RecordingError when the folder has no recording or a file's header is wrong.
  explicit RecordingReader(const std::filesystem::path& dir);

  // The sensor kind the recording was made with ("vlp16" or "scan").
  const std::string& sensor() const noexcept { return sensor_; }
  // The next datagram; false at the end. A truncated last record (the daemon was killed while
  // writing) ends the recording quietly; a corrupt record throws RecordingError.
  bool next(RecordedDatagram& out);

 private:
  bool openFile(std::size_t index);

  std::vector<std::filesystem::path> files_;
  std::size_t current_ = 0;
  std::ifstream in_;
  std::string sensor_;
};

}  // namespace topex::daemon
