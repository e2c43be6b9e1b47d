// FcLinkThread in-process on loopback: takePose hands on each accepted pose in order and never
// one the link refused (NaN, back in time, a jump, another system's, unsigned on a signed link).

#include <gtest/gtest.h>

#include <spdlog/logger.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>
#include <vector>

#include "topex/daemon/fc_link_thread.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/mavlink/signing.hpp"

namespace topex::daemon {
namespace {

namespace mav = topex::mavlink;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The pipeline edge the link reads plans from, here with no plan ever.
class NoPlans final : public Pipeline {
 public:
  void start() override {}
  void stop() override {}
  bool pushScan(ScanMessage&&) override { return false; }
  void requestHome(const std::optional<Eigen::Vector3d>&) override {}
  bool latestPlan(PlanReader, PlanMessage&) override { return false; }
  PipelineStats stats() const override { return {}; }
};

struct Rig {
  explicit Rig(const DaemonConfig& c)
      : config(c),
        monitor(clock, rt::DeadlineMonitorConfig{{{"fc_link", std::chrono::milliseconds(2)}}}),
        link(config, clock, monitor, pipeline, std::make_shared<spdlog::logger>("fc-test")) {}
  DaemonConfig config;
  rt::SteadyClock clock;
  rt::DeadlineMonitor monitor;
  NoPlans pipeline;
  FcLinkThread link;
};

// Takes poses until `n` arrived or a second passed.
std::vector<fc::VehiclePose> take(FcLinkThread& link, std::size_t n) {
  std::vector<fc::VehiclePose> got;
  const auto end = std::chrono::steady_clock::now() + 1s;
  fc::VehiclePose p;
  while (got.size() < n && std::chrono::steady_clock::now() < end) {
    if (link.takePose(p)) {
      got.push_back(p);
    } else {
      std::this_thread::sleep_for(1ms);
    }
  }
  std::this_thread::sleep_for(50ms);
  while (link.takePose(p)) got.push_back(p);  // nothing more may come
  return got;
}

TEST(DaemonFcLinkThread, TakePoseGetsTheAcceptedPosesOnly) {
  fc::UdpSocket autopilot("127.0.0.1:0");
  DaemonConfig config;
  config.fc.bind = "127.0.0.1:0";
  config.fc.send = "127.0.0.1:" + std::to_string(autopilot.localAddress().port);
  Rig rig(config);
  rig.link.start();
  const fc::Ipv4Address to = rig.link.localAddress();

  mav::Sender fc(1, mav::kMavCompIdAutopilot1);
  mav::Sender other(2, mav::kMavCompIdAutopilot1);
  auto send = [&](mav::Sender& s, const auto& msg) {
    mav::FrameBuffer frame{};
    const std::size_t n = s.encode(msg, frame);
    ASSERT_EQ(autopilot.sendTo(std::span<const std::uint8_t>(frame.data(), n), to).status,
              fc::IoStatus::kOk);
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  send(fc, mav::LocalPositionNed{100, 1, 0, 0, 0, 0, 0});
  send(fc, mav::LocalPositionNed{101, nan, 0, 0, 0, 0, 0});    // NaN
  send(fc, mav::LocalPositionNed{90, 1.5f, 0, 0, 0, 0, 0});    // back in time
  send(fc, mav::LocalPositionNed{102, 500, 0, 0, 0, 0, 0});    // a 499 m jump
  send(other, mav::LocalPositionNed{103, 1.2f, 0, 0, 0, 0, 0});  // another vehicle
  send(fc, mav::LocalPositionNed{104, 1.1f, 0, 0, 0, 0, 0});
  const std::vector<fc::VehiclePose> got = take(rig.link, 2);
  rig.link.stop();
  ASSERT_EQ(got.size(), 2u);
  // NED x is ENU y.
  EXPECT_FLOAT_EQ(static_cast<float>(got[0].position_enu.y()), 1.0f);
  EXPECT_EQ(got[0].fc_time_us, 100'000u);
  EXPECT_FLOAT_EQ(static_cast<float>(got[1].position_enu.y()), 1.1f);
  EXPECT_EQ(got[1].fc_time_us, 104'000u);
  const FcThreadStats s = rig.link.stats();
  ASSERT_TRUE(s.link);
  EXPECT_EQ(s.link->poses, 2u);
  EXPECT_EQ(s.link->poses_rejected_nonfinite, 1u);
  EXPECT_EQ(s.link->poses_rejected_time, 1u);
  EXPECT_EQ(s.link->poses_rejected_jump, 1u);
  EXPECT_EQ(s.link->foreign_frames, 1u);
}

TEST(DaemonFcLinkThread, OnASignedLinkOnlySignedPosesArePublished) {
  const std::string key_hex(64, 'a');
  const std::string key_path =
      (fs::temp_directory_path() / ("topexd-thread-key-" + std::to_string(getpid()))).string();
  std::ofstream(key_path) << key_hex;
  ::chmod(key_path.c_str(), 0600);
  fc::UdpSocket autopilot("127.0.0.1:0");
  DaemonConfig config;
  config.fc.bind = "127.0.0.1:0";
  config.fc.send = "127.0.0.1:" + std::to_string(autopilot.localAddress().port);
  config.fc.signing_key = key_path;
  config.fc.signing_link_id = 4;
  Rig rig(config);
  fs::remove(key_path);  // read at construction
  rig.link.start();
  const fc::Ipv4Address to = rig.link.localAddress();

  const mav::SigningKey key = mav::parseSigningKeyHex(key_hex, "test");
  const auto unix_us = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  mav::SigningSender fc(1, mav::kMavCompIdAutopilot1, key, 2,
                        mav::signingTimestampFromUnixMicros(unix_us.count()));
  mav::Sender plain(1, mav::kMavCompIdAutopilot1);
  auto sendSigned = [&](const auto& msg) {
    mav::FrameBuffer frame{};
    const std::size_t n = fc.encode(msg, frame, 0);
    ASSERT_GT(n, 0u);
    (void)autopilot.sendTo(std::span<const std::uint8_t>(frame.data(), n), to);
  };
  auto sendPlain = [&](const auto& msg) {
    mav::FrameBuffer frame{};
    const std::size_t n = plain.encode(msg, frame);
    (void)autopilot.sendTo(std::span<const std::uint8_t>(frame.data(), n), to);
  };
  sendPlain(mav::LocalPositionNed{100, 7, 0, 0, 0, 0, 0});
  sendSigned(mav::LocalPositionNed{101, 1, 0, 0, 0, 0, 0});
  sendPlain(mav::LocalPositionNed{102, 1.2f, 0, 0, 0, 0, 0});
  sendSigned(mav::LocalPositionNed{103, 1.1f, 0, 0, 0, 0, 0});
  const std::vector<fc::VehiclePose> got = take(rig.link, 2);

  // And what the thread sends is signed with the key on link 4.
  std::vector<std::uint8_t> buf(mav::kMaxDatagramLen);
  bool saw_signed = false;
  const auto end = std::chrono::steady_clock::now() + 2s;
  while (!saw_signed && std::chrono::steady_clock::now() < end) {
    const fc::RecvResult r = autopilot.tryRecv(buf);
    if (r.status != fc::IoStatus::kOk) {
      std::this_thread::sleep_for(1ms);
      continue;
    }
    const auto bytes = std::span<const std::uint8_t>(buf.data(), r.size);
    EXPECT_TRUE(mav::signatureMatches(key, bytes));
    EXPECT_EQ(bytes[r.size - mav::kSignatureLen], 4);  // the link id
    saw_signed = true;
  }
  rig.link.stop();
  EXPECT_TRUE(saw_signed);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_FLOAT_EQ(static_cast<float>(got[0].position_enu.y()), 1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(got[1].position_enu.y()), 1.1f);
  const FcThreadStats s = rig.link.stats();
  ASSERT_TRUE(s.link);
  EXPECT_TRUE(s.signing);
  EXPECT_EQ(s.link->signing.count(mav::SignatureCheck::kUnsigned), 2u);
  EXPECT_EQ(s.link->signing.count(mav::SignatureCheck::kAccepted), 2u);
}

}  // namespace
}  // namespace topex::daemon
