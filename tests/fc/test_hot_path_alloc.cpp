// The hot path allocates nothing: frame encode, datagram decode, and FcLink's onDatagram/poll
// once constructed. Counted by replacing the global operator new in this test binary only.

#include "topex/fc/fc_link.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/sender.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};  // test instrumentation: counts every operator new
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace topex::fc {
namespace {

namespace mav = topex::mavlink;
using namespace std::chrono_literals;

TEST(HotPath, EncodeDecodeAndLinkAllocateNothing) {
  mav::Sender fc(1, 1);
  mav::FrameBuffer buf{};
  mav::Odometry od;
  od.q = {1, 0, 0, 0};
  od.frame_id = 1;
  std::vector<std::uint8_t> datagram;
  const long counting = g_allocations.load();
  datagram.reserve(4096);
  ASSERT_GT(g_allocations.load(), counting) << "operator new is not being counted";
  FcLink link;
  mav::DatagramParser parser;
  const TimePoint t0 = TimePoint{} + 10s;
  ASSERT_TRUE(link.setGoal({1, 2, 3}, 0.5));
  link.poll(t0);  // first use

  const long before = g_allocations.load();
  std::size_t frames = 0;
  for (int i = 0; i < 1000; ++i) {
    datagram.clear();
    od.x = static_cast<float>(i);
    std::size_t n = fc.encode(od, buf);
    datagram.insert(datagram.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    n = fc.encode(mav::Heartbeat{0, 2, 12, 0, 4, 3}, buf);
    datagram.insert(datagram.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    datagram.push_back(0x55);  // and some garbage
    parser.parse(
        datagram, [&](const mav::Frame&) { ++frames; }, [](const mav::Rejection&) {});
    const TimePoint t = t0 + std::chrono::milliseconds(10 * (i + 1));
    link.onDatagram(datagram, t);
    link.sendStatus(6, "status line that is longer than fifty characters in all");
    for (const OutgoingFrame& f : link.poll(t)) frames += f.size > 0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(frames, 2000u);
  EXPECT_EQ(link.counters().poses, 1000u);
}

TEST(HotPath, SigningAndHoldTransitionsAllocateNothing) {
  mav::SigningKey key;
  key.bytes.fill(0x5a);
  mav::Sender fc(1, 1);
  mav::LinkSigner fc_signer(key, 2, 1'000'000);
  mav::Sender stranger(1, 1);  // the same ids, unsigned: rejected every time
  FcLinkConfig cfg;
  cfg.signing_key = key;
  cfg.signing_link_id = 3;
  cfg.signing_start_timestamp = 1'000'000;
  std::vector<std::uint8_t> datagram;
  datagram.reserve(4096);
  FcLink link(cfg);
  const TimePoint t0 = TimePoint{} + 10s;
  ASSERT_TRUE(link.setGoal({1, 2, 3}, 0.5));
  link.poll(t0);

  mav::FrameBuffer buf{};
  mav::Odometry od;
  od.q = {1, 0, 0, 0};
  od.frame_id = 1;
  const long before = g_allocations.load();
  std::size_t frames = 0;
  for (int i = 0; i < 3000; ++i) {
    const TimePoint t = t0 + std::chrono::milliseconds(10 * (i + 1));
    datagram.clear();
    // Poses stop for 1 s of every 4 and the heartbeat for 4 s of every 10: every hold
    // transition and its STATUSTEXT comes round several times.
    if (i % 400 < 300) {
      od.time_usec = static_cast<std::uint64_t>(i);
      std::size_t n = fc.encode(od, buf);
      n = fc_signer.sign(buf, n, mav::Odometry::kCrcExtra, 0);
      datagram.insert(datagram.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    }
    if (i % 1000 < 600 && i % 50 == 0) {
      std::size_t n = fc.encode(mav::Heartbeat{0, 2, 12, 0, 4, 3}, buf);
      n = fc_signer.sign(buf, n, mav::Heartbeat::kCrcExtra, 0);
      datagram.insert(datagram.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    }
    const std::size_t n = stranger.encode(mav::Heartbeat{0, 2, 12, 0, 4, 3}, buf);
    datagram.insert(datagram.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    link.onDatagram(datagram, t);
    for (const OutgoingFrame& f : link.poll(t)) frames += f.size > 0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  const FcLinkCounters c = link.counters();
  EXPECT_GE(c.pose_losses, 5u);
  EXPECT_GE(c.fc_losses, 2u);
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kUnsigned), 3000u);
  EXPECT_GT(c.status_out, 10u);
  EXPECT_GT(frames, 300u);
}

}  // namespace
}  // namespace topex::fc
