#pragma once
// Checkpoint and resume (docs/checkpoint.md). The pipelines' planning thread hands a snapshot
// of the explorer's state every checkpoint period to a CheckpointWriter through a keep-latest
// edge and goes on; the writer's own thread serialises it, writes it to a temporary file,
// fsyncs it and renames it over the last checkpoint, so a checkpoint is never half-written and
// no stage ever waits on the disk. At start-up loadCheckpoint reads the last one back, or moves
// a bad one aside.

#include "topex/planning/explorer_state.hpp"
#include "topex_rt/doorbell.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/stage_thread.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace topex::daemon {

inline constexpr const char* kCheckpointName = "checkpoint.tpxstate";

// A state folder that cannot be used; what() names the path and the reason.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a pipeline's planning thread offers its snapshots: from that one thread, never blocks.
class StateSink {
 public:
  virtual ~StateSink() = default;
  virtual void offer(std::shared_ptr<const ExplorerState> state) noexcept = 0;
};

// A pipeline whose state can be checkpointed and resumed.
class CheckpointedPipeline {
 public:
  virtual ~CheckpointedPipeline() = default;
  // Before start(): continue from `state`; the vehicle is at state.pose.
  virtual void restore(const ExplorerState& state) = 0;
  // Before start(): the planning thread offers `sink` a snapshot every
  // DaemonConfig::checkpoint_period_s of sensor time. `sink` outlives the threads.
  virtual void setCheckpointSink(StateSink* sink) = 0;
  // After stop(): the whole state, for the last checkpoint of a clean stop; nullopt when the
  // pipeline neither planned a scan nor was restored (there is nothing to keep).
  virtual std::optional<ExplorerState> finalState() = 0;
};

// Throws CheckpointError naming `dir` unless it is a folder we can create files in.
void checkStateDir(const std::filesystem::path& dir);

struct CheckpointStats {
  std::uint64_t offered = 0;
  std::uint64_t superseded = 0;  // a newer snapshot came before the writer took this one
  std::uint64_t written = 0;
  std::uint64_t failed = 0;
  std::uint64_t last_bytes = 0;
  double last_write_ms = 0.0;    // serialise, write, fsync, rename and fsync the folder
  double max_write_ms = 0.0;
  double mean_write_ms = 0.0;
  int last_graph_nodes = 0;      // of the last checkpoint written
  bool final_written = false;    // the last one, at a clean stop
};

class CheckpointWriter final : public StateSink {
 public:
  // `dir` must pass checkStateDir; `label` says what wrote the checkpoints (checked at resume).
  CheckpointWriter(std::filesystem::path dir, std::string label,
                   std::shared_ptr<spdlog::logger> logger);
  ~CheckpointWriter() override;
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  // From one producer thread: the newest snapshot replaces one still waiting.
  void offer(std::shared_ptr<const ExplorerState> state) noexcept override;
  void start();
  // Finishes the write in progress and joins; a snapshot still waiting is dropped, as the
  // clean stop's writeNow supersedes it.
  void stop();
  // After stop(), from the thread that stopped it: writes `state` now. False when it failed
  // (logged and counted).
  bool writeNow(const ExplorerState& state);

  CheckpointStats stats() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  bool step();
  bool write(const ExplorerState& state);

  std::filesystem::path dir_;
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::string label_;
  std::shared_ptr<spdlog::logger> logger_;
  rt::PolicyRing<std::shared_ptr<const ExplorerState>> edge_{2, rt::OverflowPolicy::KeepLatest};
  rt::Doorbell bell_;

  // Writer thread only (then the stopping thread).
  std::shared_ptr<const ExplorerState> current_;
  bool failing_ = false;  // the last write failed: log the next success

  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> failed_{0};
  std::atomic<std::uint64_t> last_bytes_{0};
  std::atomic<double> last_write_ms_{0.0};
  std::atomic<double> max_write_ms_{0.0};
  std::atomic<double> total_write_ms_{0.0};
  std::atomic<int> last_graph_nodes_{0};
  std::atomic<bool> final_written_{false};
  std::atomic<bool> stopped_{false};

  std::optional<rt::StageThread> thread_;  // last: joined before the state above goes
};

// What start-up found in the state folder.
struct ResumeResult {
  std::optional<StateFile> loaded;  // the checkpoint, when there was a valid one
  std::uint64_t bytes = 0;
  double load_ms = 0.0;             // reading and checking it
  double age_s = 0.0;               // since it was written (wall clock)
  std::string error;                // why the file there was not a valid checkpoint
  std::string moved_to;             // where that file went
  bool removed_tmp = false;         // a temporary file of a write cut short was removed
};

// Reads DIR/checkpoint.tpxstate if there is one. A file that is not a valid checkpoint is
// renamed to checkpoint.tpxstate.bad-<UTC time> (never deleted) and reported in `error`; a
// leftover temporary file (a write that was cut short) is removed. Throws CheckpointError
// when the bad file cannot be moved aside, since the next checkpoint would overwrite it.
ResumeResult loadCheckpoint(const std::filesystem::path& dir, const ExplorerParams& params,
                            std::int64_t now_unix_ms);

// The wall clock, ms since the epoch (for the checkpoints' age).
std::int64_t unixMillis();

}  // namespace topex::daemon
