#include "topex/daemon/recording.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

namespace topex::daemon {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kFileHeader = 16;    // magic, sensor kind, 7 reserved
constexpr std::size_t kRecordHeader = 12;  // arrival_ns (i64), channel, reserved, size (u16)
constexpr std::uint8_t kKindVlp16 = 1;
constexpr std::uint8_t kKindScan = 2;

fs::path fileName(const fs::path& dir, std::uint64_t index) {
  return dir / fmt::format("{:06d}.tpxrec", index);
}

void putLe(std::uint8_t* out, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint64_t getLe(const std::uint8_t* in, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{in[i]} << (8 * i);
  return v;
}

}  // namespace

Recorder::Recorder(RecorderSettings settings, rt::TimePoint t0, std::shared_ptr<spdlog::logger> logger)
    : settings_(std::move(settings)), t0_(t0), logger_(std::move(logger)) {
  if (settings_.sensor != "vlp16" && settings_.sensor != "scan") {
    throw RecordingError("recording: only a network sensor (vlp16, scan) can be recorded, not '" +
                         settings_.sensor + "'");
  }
  std::error_code ec;
  fs::create_directories(settings_.dir, ec);
  if (ec) throw RecordingError(settings_.dir + ": cannot create the recording folder: " + ec.message());
  // Continue the numbering after what the folder already holds, so an earlier recording there
  // is never overwritten (the rotation deletes only this recording's own files).
  for (const auto& entry : fs::directory_iterator(settings_.dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == 13 && name.ends_with(".tpxrec")) {
      file_index_ = std::max<std::uint64_t>(file_index_, std::stoull(name.substr(0, 6)) + 1);
    }
  }
  for (auto& edge : edges_) {
    edge = std::make_unique<rt::PolicyRing<RecordedDatagram>>(settings_.edge_capacity,
                                                              rt::OverflowPolicy::Reject);
  }
  openNext();
  if (!file_) throw RecordingError(path_.string() + ": cannot write");
}

Recorder::~Recorder() { stop(); }

void Recorder::record(Channel channel, std::span<const std::uint8_t> bytes,
                      rt::TimePoint arrival) noexcept {
  const auto c = static_cast<std::size_t>(channel);
  if (bytes.size() > kMaxRecordedDatagram) ++cut_[c];
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(arrival - t0_).count();
  edges_[c]->emplace(static_cast<std::int64_t>(ns), channel, bytes);
}

void Recorder::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-record";
  thread_.emplace(tc, [this](std::stop_token stop) { run(std::move(stop)); });
}

void Recorder::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

void Recorder::run(std::stop_token stop) {
  while (!stop.stop_requested()) {
    if (drain() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  drain();
  file_.flush();
}

std::size_t Recorder::drain() {
  std::size_t n = 0;
  for (auto& edge : edges_) {
    while (edge->try_pop(scratch_)) {
      write(scratch_);
      ++n;
    }
  }
  if (n > 0) file_.flush();
  return n;
}

void Recorder::write(const RecordedDatagram& d) {
  if (file_bytes_ + kRecordHeader + d.size > settings_.max_file_bytes && file_bytes_ > kFileHeader) {
    openNext();
  }
  std::array<std::uint8_t, kRecordHeader> header{};
  putLe(header.data(), static_cast<std::uint64_t>(d.arrival_ns), 8);
  header[8] = static_cast<std::uint8_t>(d.channel);
  putLe(header.data() + 10, d.size, 2);
  file_.write(reinterpret_cast<const char*>(header.data()), header.size());
  file_.write(reinterpret_cast<const char*>(d.bytes.data()), d.size);
  if (!file_) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    if (!error_logged_) {
      logger_->error("recording: cannot write {} (disk full?): datagrams are no longer recorded",
                     path_.string());
      error_logged_ = true;
    }
    file_.clear();
    return;
  }
  file_bytes_ += kRecordHeader + d.size;
  recorded_.fetch_add(1, std::memory_order_relaxed);
  bytes_.fetch_add(kRecordHeader + d.size, std::memory_order_relaxed);
}

void Recorder::openNext() {
  if (file_.is_open()) file_.close();
  path_ = fileName(settings_.dir, file_index_++);
  file_.open(path_, std::ios::binary | std::ios::trunc);
  std::array<std::uint8_t, kFileHeader> header{};
  std::memcpy(header.data(), kRecordingMagic, sizeof kRecordingMagic);
  header[8] = settings_.sensor == "vlp16" ? kKindVlp16 : kKindScan;
  file_.write(reinterpret_cast<const char*>(header.data()), header.size());
  file_bytes_ = kFileHeader;
  files_.fetch_add(1, std::memory_order_relaxed);
  written_.push_back(path_);
  while (written_.size() > std::max<std::size_t>(settings_.max_files, 1)) {
    std::error_code ec;
    fs::remove(written_.front(), ec);
    written_.erase(written_.begin());
    deleted_.fetch_add(1, std::memory_order_relaxed);
  }
}

RecorderStats Recorder::stats() const {
  RecorderStats s;
  s.recorded = recorded_.load(std::memory_order_relaxed);
  for (const auto& edge : edges_) s.dropped += edge->dropped();
  if (stopped_.load() || !thread_) s.cut = cut_[0] + cut_[1];
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  s.files = files_.load(std::memory_order_relaxed);
  s.files_deleted = deleted_.load(std::memory_order_relaxed);
  s.bytes = bytes_.load(std::memory_order_relaxed);
  return s;
}

RecordingReader::RecordingReader(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == 13 && name.ends_with(".tpxrec")) files_.push_back(entry.path());
  }
  if (ec) throw RecordingError(dir.string() + ": cannot read the recording folder: " + ec.message());
  if (files_.empty()) throw RecordingError(dir.string() + ": no recording (*.tpxrec) in this folder");
  std::sort(files_.begin(), files_.end());
  if (!openFile(0)) throw RecordingError(files_[0].string() + ": cannot open");
}

bool RecordingReader::openFile(std::size_t index) {
  in_.close();
  in_.clear();
  in_.open(files_[index], std::ios::binary);
  if (!in_) return false;
  std::array<std::uint8_t, kFileHeader> header{};
  in_.read(reinterpret_cast<char*>(header.data()), header.size());
  if (!in_ || std::memcmp(header.data(), kRecordingMagic, sizeof kRecordingMagic) != 0) {
    throw RecordingError(files_[index].string() + ": not a topexd recording (bad header)");
  }
  const std::string kind = header[8] == kKindVlp16 ? "vlp16" : header[8] == kKindScan ? "scan" : "";
  if (kind.empty()) throw RecordingError(files_[index].string() + ": unknown sensor kind in the header");
  if (!sensor_.empty() && kind != sensor_) {
    throw RecordingError(files_[index].string() + ": sensor kind differs from the earlier files");
  }
  sensor_ = kind;
  current_ = index;
  return true;
}

bool RecordingReader::next(RecordedDatagram& out) {
  for (;;) {
    std::array<std::uint8_t, kRecordHeader> header{};
    in_.read(reinterpret_cast<char*>(header.data()), header.size());
    if (in_.gcount() == 0 && in_.eof()) {
      if (current_ + 1 >= files_.size()) return false;
      if (!openFile(current_ + 1)) throw RecordingError(files_[current_ + 1].string() + ": cannot open");
      continue;
    }
    if (!in_) return false;  // a record cut short: the end of a recording that was killed
    out.arrival_ns = static_cast<std::int64_t>(getLe(header.data(), 8));
    if (header[8] > 1) throw RecordingError(files_[current_].string() + ": corrupt record (channel)");
    out.channel = static_cast<Channel>(header[8]);
    out.size = static_cast<std::uint16_t>(getLe(header.data() + 10, 2));
    if (out.size > kMaxRecordedDatagram) {
      throw RecordingError(files_[current_].string() + ": corrupt record (size)");
    }
    in_.read(reinterpret_cast<char*>(out.bytes.data()), out.size);
    if (!in_) return false;
    return true;
  }
}

}  // namespace topex::daemon
