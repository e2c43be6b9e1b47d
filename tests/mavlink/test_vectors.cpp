// Every frame in /work/shared/mavlink-testvectors.json (node-mavlink's output, CRCs re-checked
// independently) decodes to the fields its description names and re-encodes byte for byte.

#include "hex.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/message_table.hpp"
#include "topex/mavlink/messages.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <utility>

namespace topex::mavlink {
namespace {

using test::fromHex;
using test::toHex;

const char* const kVectorsPath = TOPEX_SOURCE_DIR "/../shared/mavlink-testvectors.json";

// Checks one vector: the decoded frame matches, and our encoding of the expected message is the
// vector's bytes.
template <class Msg>
void checkVector(const nlohmann::json& v, const Msg& expected,
                 const std::function<void(const Msg&)>& check_fields) {
  const auto bytes = fromHex(v.at("hex").get<std::string>());
  DatagramParser parser;
  const ParsedDatagram parsed = parser.parse(bytes);
  ASSERT_TRUE(parsed.rejections.empty()) << toString(parsed.rejections.front().reason);
  ASSERT_EQ(parsed.frames.size(), 1u);
  const Frame& f = parsed.frames.front();
  EXPECT_EQ(f.header.sysid, v.at("sysid").get<int>());
  EXPECT_EQ(f.header.compid, v.at("compid").get<int>());
  EXPECT_EQ(f.header.seq, v.at("seq").get<int>());
  EXPECT_EQ(f.header.len, v.at("wire_payload_len").get<int>());
  const auto decoded = decodeMessage<Msg>(f);
  ASSERT_TRUE(decoded);
  check_fields(*decoded);

  FrameBuffer buf{};
  const auto source = FrameSource{f.header.sysid, f.header.compid, f.header.seq};
  const std::size_t n = encodeMessage(expected, source, buf);
  if (v.at("wire_payload_len").get<int>() == 0) {
    // node-mavlink truncates an all-zero payload to nothing; the C reference (and we) keep one
    // byte. Both decode to the same message; the frames differ in len and CRC only.
    EXPECT_EQ(buf[1], 1);
    EXPECT_EQ(n, kMinFrameLen + 1);
    const auto again = DatagramParser{}.parse(std::span(buf).first(n));
    ASSERT_EQ(again.frames.size(), 1u);
    EXPECT_EQ(again.frames.front().payload, f.payload);
  } else {
    EXPECT_EQ(toHex(std::span(buf).first(n)), v.at("hex").get<std::string>());
  }
}

TEST(TestVectors, EveryVectorDecodesAndEncodesByteExact) {
  if (!std::filesystem::exists(kVectorsPath)) {
    GTEST_SKIP() << "no test vectors at " << kVectorsPath
                 << " (the shared reference folder sits beside the repository)";
  }
  std::ifstream in(kVectorsPath);
  const nlohmann::json vectors = nlohmann::json::parse(in);
  ASSERT_TRUE(vectors.is_array());
  ASSERT_FALSE(vectors.empty());

  int checked = 0;
  for (const nlohmann::json& v : vectors) {
    const std::string desc = v.at("desc").get<std::string>();
    SCOPED_TRACE(desc);
    const auto msgid = v.at("msgid").get<std::uint32_t>();
    const MessageInfo* info = findKnownMessage(msgid);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->crc_extra, v.at("crc_extra").get<int>());
    EXPECT_EQ(info->payload_len, v.at("full_payload_len").get<int>());
    EXPECT_EQ(std::string(info->name), v.at("name").get<std::string>());
    const int seq = v.at("seq").get<int>();

    switch (msgid) {
      case Heartbeat::kMsgId: {
        const Heartbeat e = seq == 0 ? Heartbeat{393216, kMavTypeQuadrotor, kMavAutopilotPx4, 153,
                                                 kMavStateActive, 3}
                                     : Heartbeat{0, 0, 0, 0, 0, 0};
        checkVector<Heartbeat>(v, e, [&](const Heartbeat& m) { EXPECT_EQ(m, e); });
        break;
      }
      case SetPositionTargetLocalNed::kMsgId: {
        SetPositionTargetLocalNed e;
        e.time_boot_ms = 1000;
        e.x = 1;
        e.y = 2;
        e.z = -3;
        e.yaw = seq == 0 ? 0.5f : 0.0f;
        e.type_mask = seq == 0 ? kTypeMaskPositionYaw : kTypeMaskPositionOnly;
        e.target_system = 1;
        e.target_component = 1;
        e.coordinate_frame = kMavFrameLocalNed;
        checkVector<SetPositionTargetLocalNed>(v, e, [&](const SetPositionTargetLocalNed& m) {
          EXPECT_EQ(m, e);
          EXPECT_EQ(m.type_mask, seq == 0 ? 0x09F8 : 0x0DF8);
        });
        break;
      }
      case CommandLong::kMsgId: {
        CommandLong e;
        e.param1 = 1;
        e.command = kMavCmdComponentArmDisarm;
        e.target_system = 1;
        e.target_component = 1;
        checkVector<CommandLong>(v, e, [&](const CommandLong& m) { EXPECT_EQ(m, e); });
        break;
      }
      case StatusText::kMsgId: {
        StatusText e;
        e.severity = kSeverityInfo;
        e.setText("hello");
        checkVector<StatusText>(v, e, [&](const StatusText& m) {
          EXPECT_EQ(m, e);
          EXPECT_EQ(m.textView(), "hello");
        });
        break;
      }
      case LocalPositionNed::kMsgId: {
        const LocalPositionNed e{5000, 1, 2, -3, 0.5f, 0, -0.25f};
        checkVector<LocalPositionNed>(v, e, [&](const LocalPositionNed& m) { EXPECT_EQ(m, e); });
        break;
      }
      case Attitude::kMsgId: {
        const Attitude e{5000, 0, 0, 0.5f, 0, 0, 0.1f};
        checkVector<Attitude>(v, e, [&](const Attitude& m) { EXPECT_EQ(m, e); });
        break;
      }
      case Odometry::kMsgId: {
        Odometry e;
        e.time_usec = 5'000'000;
        e.x = 1;
        e.y = 2;
        e.z = -3;
        e.q = {1, 0, 0, 0};
        e.pose_covariance[0] = std::nanf("");
        e.velocity_covariance[0] = std::nanf("");
        e.frame_id = kMavFrameLocalNed;
        e.child_frame_id = kMavFrameBodyFrd;
        e.estimator_type = 8;
        e.quality = 100;
        checkVector<Odometry>(v, e, [&](const Odometry& m) {
          EXPECT_EQ(m.time_usec, 5'000'000u);
          EXPECT_EQ(m.x, 1.0f);
          EXPECT_EQ(m.y, 2.0f);
          EXPECT_EQ(m.z, -3.0f);
          EXPECT_EQ(m.q, e.q);
          EXPECT_TRUE(std::isnan(m.pose_covariance[0]));
          EXPECT_TRUE(std::isnan(m.velocity_covariance[0]));
          for (std::size_t i = 1; i < 21; ++i) {
            EXPECT_EQ(m.pose_covariance[i], 0.0f);
            EXPECT_EQ(m.velocity_covariance[i], 0.0f);
          }
          EXPECT_EQ(m.frame_id, 1);
          EXPECT_EQ(m.child_frame_id, 12);
          EXPECT_EQ(m.reset_counter, 0);
          EXPECT_EQ(m.estimator_type, 8);
          EXPECT_EQ(m.quality, 100);
        });
        break;
      }
      default:
        ADD_FAILURE() << "a test vector without expected fields here: " << desc;
        continue;
    }
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(vectors.size()));
}

TEST(TestVectors, AllVectorsInOneDatagramDecodeInOrder) {
  if (!std::filesystem::exists(kVectorsPath)) GTEST_SKIP() << "no test vectors at " << kVectorsPath;
  std::ifstream in(kVectorsPath);
  const nlohmann::json vectors = nlohmann::json::parse(in);
  std::vector<std::uint8_t> datagram;
  for (const auto& v : vectors) {
    const auto b = fromHex(v.at("hex").get<std::string>());
    datagram.insert(datagram.end(), b.begin(), b.end());
  }
  DatagramParser parser;
  const ParsedDatagram parsed = parser.parse(datagram);
  EXPECT_TRUE(parsed.rejections.empty());
  ASSERT_EQ(parsed.frames.size(), vectors.size());
  for (std::size_t i = 0; i < vectors.size(); ++i) {
    EXPECT_EQ(parsed.frames[i].header.msgid, vectors[i].at("msgid").get<std::uint32_t>());
  }
  EXPECT_EQ(parser.counters().frames, vectors.size());
  EXPECT_EQ(parser.counters().rejectedTotal(), 0u);
}

}  // namespace
}  // namespace topex::mavlink
