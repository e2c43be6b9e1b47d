// HOST:PORT parsing and the UDP socket over loopback (127.0.0.1, ephemeral ports).

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "topex/fc/endpoint.hpp"
#include "topex/fc/fc_link.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/fc/udp_socket.hpp"

namespace topex::fc {
namespace {

TEST(Endpoint, ParsesHostAndPort) {
  const Endpoint e = parseEndpoint("127.0.0.1:14540");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 14540);
  EXPECT_EQ(parseEndpoint("*:14550").host, "0.0.0.0");
  EXPECT_EQ(parseEndpoint("localhost:0", true).port, 0);
}

void expectError(const std::string& text, const std::string& fragment, bool allow_zero = false) {
  try {
    parseEndpoint(text, allow_zero);
    ADD_FAILURE() << "no error for '" << text << "'";
  } catch (const EndpointError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'" + text + "'"), std::string::npos) << e.what();
  }
}

TEST(Endpoint, ClearErrors) {
  expectError("127.0.0.1", "expected HOST:PORT");
  expectError(":14540", "empty host");
  expectError("127.0.0.1:", "not a number");
  expectError("127.0.0.1:abc", "not a number");
  expectError("127.0.0.1:12x", "not a number");
  expectError("127.0.0.1:-1", "not a number");
  expectError("127.0.0.1:70000", "1..65535");
  expectError("127.0.0.1:0", "1..65535");
  expectError("[::1]:14540", "IPv6");
  expectError("::1:14540", "IPv6");
}

TEST(Udp, ResolveGivesHostOrderAddress) {
  const Ipv4Address a = resolve("127.0.0.1:14540");
  EXPECT_EQ(a.ip, 0x7F000001u);
  EXPECT_EQ(a.port, 14540);
  EXPECT_EQ(a.toString(), "127.0.0.1:14540");
}

RecvResult recvWithin(UdpSocket& s, std::span<std::uint8_t> buf) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  RecvResult r;
  while (std::chrono::steady_clock::now() < deadline) {
    r = s.tryRecv(buf);
    if (r.status != IoStatus::kWouldBlock) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return r;
}

TEST(Udp, LoopbackSendAndReceive) {
  UdpSocket a("127.0.0.1:0");
  UdpSocket b("127.0.0.1:0");
  EXPECT_NE(a.localAddress().port, 0);
  EXPECT_NE(a.localAddress().port, b.localAddress().port);

  std::vector<std::uint8_t> buf(2048);
  EXPECT_EQ(b.tryRecv(buf).status, IoStatus::kWouldBlock);  // nothing yet, and no blocking

  const std::vector<std::uint8_t> msg{0xFD, 1, 2, 3, 4, 5};
  const SendResult s = a.sendTo(msg, b.localAddress());
  ASSERT_EQ(s.status, IoStatus::kOk) << errorText(s.error);
  EXPECT_EQ(s.size, msg.size());

  const RecvResult r = recvWithin(b, buf);
  ASSERT_EQ(r.status, IoStatus::kOk) << errorText(r.error);
  EXPECT_EQ(r.size, msg.size());
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(std::vector(buf.begin(), buf.begin() + static_cast<long>(r.size)), msg);
  EXPECT_EQ(r.from, a.localAddress());

  // Reply to where it came from, as the daemon does with the autopilot.
  ASSERT_EQ(b.sendTo(msg, r.from).status, IoStatus::kOk);
  EXPECT_EQ(recvWithin(a, buf).size, msg.size());
}

TEST(Udp, OversizeDatagramIsReportedTruncated) {
  UdpSocket a("127.0.0.1:0");
  UdpSocket b("127.0.0.1:0");
  const std::vector<std::uint8_t> big(1000, 0xAB);
  ASSERT_EQ(a.sendTo(big, b.localAddress()).status, IoStatus::kOk);
  std::vector<std::uint8_t> small(100);
  const RecvResult r = recvWithin(b, small);
  ASSERT_EQ(r.status, IoStatus::kOk);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.size, small.size());
}

TEST(Udp, BindErrorNamesTheAddressAndReason) {
  UdpSocket a("127.0.0.1:0");
  const std::string taken = "127.0.0.1:" + std::to_string(a.localAddress().port);
  try {
    UdpSocket b(taken);
    ADD_FAILURE() << "second bind to " << taken << " succeeded";
  } catch (const UdpError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(taken), std::string::npos) << what;
    EXPECT_NE(what.find("in use"), std::string::npos) << what;
  }
  EXPECT_THROW(UdpSocket("127.0.0.1:x"), EndpointError);
}

TEST(Udp, MovedFromSocketIsEmpty) {
  UdpSocket a("127.0.0.1:0");
  const int fd = a.fd();
  UdpSocket b(std::move(a));
  EXPECT_EQ(b.fd(), fd);
  EXPECT_EQ(a.fd(), -1);  // NOLINT(bugprone-use-after-move): checking the moved-from state
}

// The loop the daemon runs, over loopback: an autopilot socket streams pose and heartbeat, the
// link answers to where they came from with its heartbeat and setpoints.
TEST(Udp, FcLinkOverLoopback) {
  namespace mav = topex::mavlink;
  UdpSocket autopilot("127.0.0.1:0");
  UdpSocket companion("127.0.0.1:0");
  FcLink link;
  mav::Sender fc(1, 1);
  mav::Odometry od;
  od.x = 1;
  od.y = 2;
  od.z = -3;
  od.q = {1, 0, 0, 0};
  od.frame_id = 1;
  mav::FrameBuffer buf{};
  std::size_t n = fc.encode(od, buf);
  ASSERT_EQ(autopilot.sendTo(std::span(buf).first(n), companion.localAddress()).status,
            IoStatus::kOk);
  n = fc.encode(mav::Heartbeat{0, 2, 12, 0, 4, 3}, buf);
  ASSERT_EQ(autopilot.sendTo(std::span(buf).first(n), companion.localAddress()).status,
            IoStatus::kOk);

  std::array<std::uint8_t, 2048> rx{};
  const TimePoint now = std::chrono::steady_clock::now();
  std::optional<Ipv4Address> peer;
  for (int got = 0; got < 2;) {
    const RecvResult r = recvWithin(companion, rx);
    ASSERT_EQ(r.status, IoStatus::kOk);
    link.onDatagram(std::span(rx).first(r.size), now);
    peer = r.from;
    ++got;
  }
  EXPECT_TRUE(link.fcAlive(now));
  ASSERT_TRUE(link.pose());
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(2, 1, 3));

  for (const OutgoingFrame& f : link.poll(now)) {
    ASSERT_EQ(companion.sendTo(f.view(), *peer).status, IoStatus::kOk);
  }
  mav::DatagramParser parser;
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 2; ++i) {
    const RecvResult r = recvWithin(autopilot, rx);
    ASSERT_EQ(r.status, IoStatus::kOk);
    for (const auto& f : parser.parse(std::span(rx).first(r.size)).frames) {
      ids.push_back(f.header.msgid);
      if (const auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) {
        EXPECT_EQ(sp->x, 1.0f);  // holding at the reported NED position
        EXPECT_EQ(sp->z, -3.0f);
      }
    }
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0, 84}));
}

}  // namespace
}  // namespace topex::fc
