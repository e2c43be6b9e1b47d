#include "topex/daemon/checkpoint.hpp"

#include "topex/graph/topological_graph.hpp"

#include <fmt/core.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string_view>

namespace topex::daemon {

namespace fs = std::filesystem;

namespace {

using Millis = std::chrono::duration<double, std::milli>;

std::string errnoText(int error) { return std::strerror(error); }

// Writes `bytes` to `tmp`, makes them durable, renames the file to `path` and makes the rename
// durable too: after a crash at any point, `path` holds either the old checkpoint or the new,
// whole. Throws CheckpointError naming the file and the failed call.
void writeDurably(const fs::path& dir, const fs::path& tmp, const fs::path& path,
                  std::string_view bytes) {
  auto fail = [&](const fs::path& file, const char* what, int error) {
    throw CheckpointError(fmt::format("{}: {}: {}", file.string(), what, errnoText(error)));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(tmp, "cannot create", errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(tmp, "cannot write", error);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(tmp, "fsync failed", error);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(tmp.c_str());
    fail(tmp, "close failed", error);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(tmp.c_str());
    fail(path, "cannot rename the new checkpoint into place", error);
  }
  // The rename lives in the folder: without this a power cut can still lose it.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) fail(dir, "cannot open the folder to fsync it", errno);
  const int rc = ::fsync(dir_fd);
  const int error = errno;
  ::close(dir_fd);
  if (rc != 0) fail(dir, "fsync of the folder failed", error);
}

std::string utcStamp(std::int64_t unix_ms) {
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

}  // namespace

std::int64_t unixMillis() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void checkStateDir(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (status.type() == fs::file_type::not_found) {
    throw CheckpointError(dir.string() + ": the state folder does not exist (create it first)");
  }
  if (ec) throw CheckpointError(dir.string() + ": cannot use the state folder: " + ec.message());
  if (!fs::is_directory(status)) throw CheckpointError(dir.string() + ": not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw CheckpointError(dir.string() + ": cannot write in the state folder: " +
                          errnoText(errno));
  }
}

CheckpointWriter::CheckpointWriter(fs::path dir, std::string label,
                                   std::shared_ptr<spdlog::logger> logger)
    : dir_(std::move(dir)),
      path_(dir_ / kCheckpointName),
      tmp_(dir_ / (std::string(kCheckpointName) + ".tmp")),
      label_(std::move(label)),
      logger_(std::move(logger)) {}

CheckpointWriter::~CheckpointWriter() { stop(); }

void CheckpointWriter::offer(std::shared_ptr<const ExplorerState> state) noexcept {
  edge_.push(std::move(state));
  bell_.ring();
}

void CheckpointWriter::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-ckpt";
  thread_.emplace(tc, bell_, [this] { return step(); });
}

void CheckpointWriter::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

bool CheckpointWriter::step() {
  if (!edge_.try_pop(current_)) return false;
  write(*current_);
  current_.reset();  // the snapshot's memory goes here, on this thread, not on a stage's
  return true;
}

bool CheckpointWriter::writeNow(const ExplorerState& state) {
  const bool ok = write(state);
  final_written_.store(ok);
  return ok;
}

bool CheckpointWriter::write(const ExplorerState& state) {
  const auto begin = std::chrono::steady_clock::now();
  std::size_t bytes = 0;
  try {
    std::ostringstream out;
    writeExplorerState(out, state, StateMeta{unixMillis(), label_});
    const std::string data = std::move(out).str();
    bytes = data.size();
    writeDurably(dir_, tmp_, path_, data);
  } catch (const std::exception& e) {
    failed_.fetch_add(1, std::memory_order_relaxed);
    if (!failing_) {
      logger_->error("checkpoint: {}; the last good checkpoint stays in place", e.what());
      failing_ = true;
    }
    return false;
  }
  const double ms = Millis(std::chrono::steady_clock::now() - begin).count();
  const int nodes = static_cast<int>(state.graph.graph->nodes().size());
  if (written_.fetch_add(1, std::memory_order_relaxed) == 0 || failing_) {
    logger_->info("checkpoint: {} written ({} graph nodes, {:.1f} MB in {:.0f} ms){}",
                  path_.string(), nodes, static_cast<double>(bytes) / 1e6, ms,
                  failing_ ? " after earlier failures" : "");
  }
  failing_ = false;
  last_bytes_.store(bytes, std::memory_order_relaxed);
  last_write_ms_.store(ms, std::memory_order_relaxed);
  total_write_ms_.store(total_write_ms_.load(std::memory_order_relaxed) + ms,
                        std::memory_order_relaxed);  // this thread's only writer
  if (ms > max_write_ms_.load(std::memory_order_relaxed)) {
    max_write_ms_.store(ms, std::memory_order_relaxed);
  }
  last_graph_nodes_.store(nodes, std::memory_order_relaxed);
  return true;
}

CheckpointStats CheckpointWriter::stats() const {
  CheckpointStats s;
  s.offered = edge_.pushed();
  s.superseded = edge_.dropped();
  s.written = written_.load(std::memory_order_relaxed);
  s.failed = failed_.load(std::memory_order_relaxed);
  s.last_bytes = last_bytes_.load(std::memory_order_relaxed);
  s.last_write_ms = last_write_ms_.load(std::memory_order_relaxed);
  s.max_write_ms = max_write_ms_.load(std::memory_order_relaxed);
  if (s.written > 0) {
    s.mean_write_ms = total_write_ms_.load(std::memory_order_relaxed) / static_cast<double>(s.written);
  }
  s.last_graph_nodes = last_graph_nodes_.load(std::memory_order_relaxed);
  s.final_written = final_written_.load();
  return s;
}

ResumeResult loadCheckpoint(const fs::path& dir, const ExplorerParams& params,
                            std::int64_t now_unix_ms) {
  ResumeResult r;
  const fs::path path = dir / kCheckpointName;
  const fs::path tmp = dir / (std::string(kCheckpointName) + ".tmp");
  std::error_code ec;
  // Never renamed into place, so never trusted: the write was cut short or not made durable.
  if (fs::exists(tmp, ec)) r.removed_tmp = fs::remove(tmp, ec);
  if (!fs::exists(path, ec)) return r;

  const auto begin = std::chrono::steady_clock::now();
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw StateError("cannot open: " + errnoText(errno));
    StateFile file = readExplorerState(in, params);
    r.bytes = static_cast<std::uint64_t>(fs::file_size(path, ec));
    r.age_s = static_cast<double>(now_unix_ms - file.meta.saved_unix_ms) / 1000.0;
    r.loaded = std::move(file);
  } catch (const StateError& e) {
    r.error = e.what();
  }
  r.load_ms = Millis(std::chrono::steady_clock::now() - begin).count();
  if (r.loaded) return r;

  // Keep the bad file for whoever wants to look at it: the next checkpoint would replace it.
  fs::path aside = dir / (std::string(kCheckpointName) + ".bad-" + utcStamp(now_unix_ms));
  for (int k = 1; fs::exists(aside, ec); ++k) {
    aside = dir / (std::string(kCheckpointName) + ".bad-" + utcStamp(now_unix_ms) + "-" +
                   std::to_string(k));
  }
  fs::rename(path, aside, ec);
  if (ec) {
    throw CheckpointError(fmt::format("{}: not a valid checkpoint ({}), and it cannot be moved "
                                      "aside to {}: {}",
                                      path.string(), r.error, aside.string(), ec.message()));
  }
  r.moved_to = aside.string();
  return r;
}

}  // namespace topex::daemon
