// The datagram walk: several frames per datagram, every malformed stretch counted by reason and
// never decoded, and thousands of random datagrams without a crash or a miscount.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "hex.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::mavlink {
namespace {

using test::fromHex;

const std::vector<std::uint8_t> kHeartbeat = fromHex("fd09000000010100000000000600020c990403abb7");
const std::vector<std::uint8_t> kStatusHello = fromHex("fd0600000301bffd00000668656c6c6fb9d3");

std::vector<std::uint8_t> cat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(DatagramParser, SeveralFramesInOneDatagram) {
  DatagramParser parser;
  const auto parsed = parser.parse(cat({kHeartbeat, kStatusHello, kHeartbeat}));
  ASSERT_EQ(parsed.frames.size(), 3u);
  EXPECT_TRUE(parsed.rejections.empty());
  EXPECT_EQ(parsed.frames[1].header.msgid, StatusText::kMsgId);
  EXPECT_EQ(decodeMessage<StatusText>(parsed.frames[1])->textView(), "hello");
  EXPECT_EQ(parser.counters().datagrams, 1u);
  EXPECT_EQ(parser.counters().frames, 3u);
}

TEST(DatagramParser, CorruptedCrcIsCountedAndTheNextFrameStillRead) {
  auto bad = kHeartbeat;
  bad.back() ^= 0x01;
  DatagramParser parser;
  const auto parsed = parser.parse(cat({bad, kStatusHello}));
  ASSERT_EQ(parsed.frames.size(), 1u);
  EXPECT_EQ(parsed.frames[0].header.msgid, StatusText::kMsgId);
  ASSERT_EQ(parsed.rejections.size(), 1u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kBadCrc);
  EXPECT_EQ(parsed.rejections[0].offset, 0u);
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kBadCrc), 1u);

  // A flipped payload bit is a CRC failure too.
  auto flipped = kStatusHello;
  flipped[12] ^= 0x20;
  EXPECT_TRUE(parser.parse(flipped).frames.empty());
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kBadCrc), 2u);
}

TEST(DatagramParser, TruncatedFramesAreCountedAtEveryCut) {
  DatagramParser parser;
  for (std::size_t cut = 1; cut < kHeartbeat.size(); ++cut) {
    const auto parsed = parser.parse(std::span(kHeartbeat).first(cut));
    EXPECT_TRUE(parsed.frames.empty()) << cut;
    ASSERT_EQ(parsed.rejections.size(), 1u) << cut;
    EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kTruncated) << cut;
  }
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kTruncated), kHeartbeat.size() - 1);
  // A good frame followed by a cut one: the first survives.
  const auto parsed =
      parser.parse(cat({kHeartbeat, std::vector(kHeartbeat.begin(), kHeartbeat.end() - 3)}));
  EXPECT_EQ(parsed.frames.size(), 1u);
  EXPECT_EQ(parsed.rejections.size(), 1u);
}

TEST(DatagramParser, OversizeDatagramIsRejectedWhole) {
  std::vector<std::uint8_t> huge;
  while (huge.size() <= kMaxDatagramLen)
    huge.insert(huge.end(), kHeartbeat.begin(), kHeartbeat.end());
  DatagramParser parser;
  const auto parsed = parser.parse(huge);
  EXPECT_TRUE(parsed.frames.empty());
  ASSERT_EQ(parsed.rejections.size(), 1u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kBadLength);
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kBadLength), 1u);
}

TEST(DatagramParser, GarbageIsOneBadMagicPerRun) {
  DatagramParser parser;
  const auto parsed = parser.parse(cat({fromHex("00112233445566"), kHeartbeat, fromHex("0102")}));
  EXPECT_EQ(parsed.frames.size(), 1u);
  ASSERT_EQ(parsed.rejections.size(), 2u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kBadMagic);
  EXPECT_EQ(parsed.rejections[0].offset, 0u);
  EXPECT_EQ(parsed.rejections[1].reason, RejectReason::kBadMagic);
  EXPECT_EQ(parsed.rejections[1].offset, 7u + kHeartbeat.size());
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kBadMagic), 2u);
}

TEST(DatagramParser, EmptyDatagramIsCounted) {
  DatagramParser parser;
  const auto parsed = parser.parse(std::span<const std::uint8_t>{});
  ASSERT_EQ(parsed.rejections.size(), 1u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kTruncated);
}

TEST(DatagramParser, UnknownMessageIsSkippedByItsLength) {
  // POSITION_TARGET_LOCAL_NED (85) is not in this codec's table.
  std::array<std::uint8_t, 51> payload{};
  payload[0] = 1;
  FrameHeader h;
  h.msgid = 85;
  FrameBuffer buf{};
  const std::size_t n = encodeFrame(h, 140, payload, buf);
  DatagramParser parser;
  const auto parsed =
      parser.parse(cat({std::vector(buf.begin(), buf.begin() + static_cast<long>(n)), kHeartbeat}));
  EXPECT_EQ(parsed.frames.size(), 1u);
  ASSERT_EQ(parsed.rejections.size(), 1u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kUnknownMessage);
}

TEST(DatagramParser, MavlinkOneFramesAreRejectedAndSkipped) {
  // HEARTBEAT as v1: FE len seq sys comp msgid payload crc (CRC value irrelevant: v1 is not read).
  const auto v1 = fromHex("fe0900010100" "00000600020c990403" "0000");
  ASSERT_EQ(v1.size(), 6u + 9u + 2u);
  DatagramParser parser;
  const auto parsed = parser.parse(cat({v1, kHeartbeat}));
  EXPECT_EQ(parsed.frames.size(), 1u);
  ASSERT_EQ(parsed.rejections.size(), 1u);
  EXPECT_EQ(parsed.rejections[0].reason, RejectReason::kMavlink1);
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kMavlink1), 1u);
}

TEST(DatagramParser, UnknownIncompatFlagsCounted) {
  auto odd = kHeartbeat;
  odd[2] = 0x80;
  DatagramParser parser;
  EXPECT_TRUE(parser.parse(odd).frames.empty());
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kIncompatFlags), 1u);
}

TEST(DatagramParser, RandomDatagramsNeverCrashAndEveryStretchIsCounted) {
  std::mt19937 rng(20240531);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> size(0, 600);
  std::uniform_int_distribution<int> coin(0, 3);
  DatagramParser parser;
  Sender sender(1, 1);
  std::uint64_t callbacks = 0;
  std::uint64_t planted = 0;
  constexpr int kDatagrams = 20000;
  for (int i = 0; i < kDatagrams; ++i) {
    std::vector<std::uint8_t> d(static_cast<std::size_t>(size(rng)));
    for (auto& b : d) b = static_cast<std::uint8_t>(byte(rng));
    // Magic bytes are rare in uniform noise; plant some so the header paths get exercised, and
    // now and then a valid frame so resync after garbage is exercised too.
    for (auto& b : d) {
      if (coin(rng) == 0 && byte(rng) < 16) b = kMagicV2;
    }
    if (coin(rng) == 0) {
      FrameBuffer buf{};
      LocalPositionNed lp;
      lp.x = static_cast<float>(i);
      const std::size_t n = sender.encode(lp, buf);
      const auto at =
          d.begin() +
          static_cast<long>(d.empty() ? 0 : static_cast<std::size_t>(byte(rng)) % d.size());
      d.insert(at, buf.begin(), buf.begin() + static_cast<long>(n));
      ++planted;
    }
    parser.parse(
        d,
        [&](const Frame& f) {
          ++callbacks;
          ASSERT_LE(f.header.len, kMaxPayloadLen);
        },
        [&](const Rejection& r) {
          ++callbacks;
          ASSERT_LE(r.offset, d.size());
        });
  }
  const ParseCounters& c = parser.counters();
  EXPECT_EQ(c.datagrams, static_cast<std::uint64_t>(kDatagrams));
  EXPECT_EQ(c.frames + c.rejectedTotal(), callbacks);
  EXPECT_GT(c.rejectedBy(RejectReason::kBadMagic), 0u);
  EXPECT_GT(c.rejectedBy(RejectReason::kTruncated), 0u);
  EXPECT_GT(c.rejectedBy(RejectReason::kUnknownMessage), 0u);
  // A planted frame is lost only when a random magic byte before it claims it as payload;
  // random data passing a CRC is rare (2^-16 per known-msgid header).
  EXPECT_GT(c.frames, planted / 4);
  EXPECT_LT(c.frames, planted + 20);
}

}  // namespace
}  // namespace topex::mavlink
