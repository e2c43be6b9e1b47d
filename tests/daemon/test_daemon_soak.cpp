// Memory in steady state: topexd with the simulator, held before its start (the vehicle stays
// put, so the map stops growing within seconds) while every scan still goes through the whole
// pipeline, a plan is made each period, setpoints stream and a checkpoint is written every
// second. Resident memory must then stay flat: a leak per scan, period, setpoint or checkpoint
// shows within half a minute. The long mission with a growing map is bench/soak.sh.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "e2e_util.hpp"
#include "subprocess.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using test::Subprocess;
using test::count;
using test::since;
using test::procStatusKb;

constexpr int kRunS = 30;
constexpr double kSettleS = 10.0;            // world built, map saturated, first checkpoints out
constexpr std::uint64_t kMaxGrowthKb = 4096;  // over the last ~20 s: 20 kB per scan would break it

std::string tempPath(const std::string& name) { return test::tempPath("topex-soak", name); }

std::uint64_t median(std::vector<std::uint64_t> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(DaemonSoak, MemoryStaysFlatWhileScansFlowAndTheMapDoesNotGrow) {
  const std::string stats = tempPath("stats.json");
  const std::string log = tempPath("topexd.log");
  const std::string state = tempPath("state");
  fs::remove(stats);
  fs::remove_all(state);
  fs::create_directories(state);
  const std::string config = tempPath("config.yaml");
  std::ofstream(config) << "daemon:\n  checkpoint_period_s: 1\n";
  const Clock::time_point begin = Clock::now();
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--config", config, "--sensor", "sim", "--world", "cave",
                     "--wait-for-start", "--state-dir", state, "--fc-bind", "127.0.0.1:0",
                     "--fc-send", "127.0.0.1:9", "--control-socket", tempPath("ctl.sock"),
                     "--duration", std::to_string(kRunS), "--stats", stats},
                    log);
  std::vector<std::pair<double, std::uint64_t>> rss;  // after the settling time
  while (!daemon.wait(std::chrono::milliseconds(500))) {
    const double t = since(begin);
    if (t > kRunS + 20.0) break;
    if (t < kSettleS) continue;
    if (const std::uint64_t kb = procStatusKb(daemon.pid(), "VmRSS"); kb > 0) rss.emplace_back(t, kb);
  }
  ASSERT_EQ(daemon.wait(std::chrono::seconds(10)), 0) << test::readFile(log);

  std::ifstream in(stats);
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(s.is_discarded()) << test::readFile(log);
  // Work went on the whole time: scans planned at 10 Hz, checkpoints written every second.
  const nlohmann::json& ex = s["exploration"];
  EXPECT_GT(ex["scans_planned"].get<std::uint64_t>(), 200u);
  EXPECT_GT(s["checkpoint"]["written"].get<std::uint64_t>(), 15u);
  EXPECT_LT(ex["distance_m"].get<double>(), 0.5) << "held: the map must stop growing";

  ASSERT_GT(rss.size(), 30u) << "too few samples after " << kSettleS << " s";
  std::vector<std::uint64_t> first;
  std::vector<std::uint64_t> last;
  for (std::size_t i = 0; i < 8; ++i) {
    first.push_back(rss[i].second);
    last.push_back(rss[rss.size() - 1 - i].second);
  }
  const std::uint64_t a = median(first);
  const std::uint64_t b = median(last);
  std::printf("resident memory: %.1f MiB at %.0f s, %.1f MiB at %.0f s (%zu samples)\n",
              static_cast<double>(a) / 1024.0, rss.front().first, static_cast<double>(b) / 1024.0,
              rss.back().first, rss.size());
  EXPECT_LT(b, a + kMaxGrowthKb) << "resident memory grew by " << (b - a) << " kB in steady state";
  fs::remove_all(state);
  for (const char* name : {"stats.json", "topexd.log", "config.yaml"}) fs::remove(tempPath(name));
}

}  // namespace
}  // namespace topex::daemon
