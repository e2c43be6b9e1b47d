// Cross-check against node-mavlink (tools/mavlink_peer): every message type encoded here is
// decoded there to the same fields, and encoded there is decoded here to the same fields and,
// but for node's len-0 all-zero payloads, to the same bytes. Skips without node or node_modules.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hex.hpp"
#include "message_json.hpp"
#include "node_script.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::mavlink {
namespace {

using test::fieldsOf;
using test::fromHex;
using test::toHex;


// One message as both sides should see it.
struct Case {
  std::string label;
  std::string name;
  nlohmann::json fields;
  FrameHeader header;                                  // ours, as encoded
  std::vector<std::uint8_t> ours;                      // our frame
  std::function<nlohmann::json(const Frame&)> decode;  // our decoder's view of a frame
  bool all_zero = false;
};

template <class Msg>
Case makeCase(std::string label, const Msg& msg, Sender& sender) {
  Case c;
  c.label = std::move(label);
  c.name = Msg::kName;
  c.fields = fieldsOf(msg);
  FrameBuffer buf{};
  c.header.seq = sender.nextSeq();
  const std::size_t n = sender.encode(msg, buf);
  c.ours.assign(buf.begin(), buf.begin() + static_cast<long>(n));
  c.header.len = buf[1];
  c.header.sysid = sender.sysid();
  c.header.compid = sender.compid();
  c.header.msgid = Msg::kMsgId;
  c.decode = [](const Frame& f) -> nlohmann::json {
    const auto m = decodeMessage<Msg>(f);
    return m ? fieldsOf(*m) : nlohmann::json();
  };
  std::array<std::uint8_t, Msg::kPayloadLen> payload{};
  msg.pack(payload);
  c.all_zero = std::all_of(payload.begin(), payload.end(), [](std::uint8_t b) { return b == 0; });
  return c;
}

std::vector<Case> allCases() {
  Sender s(7, kMavCompIdOnboardComputer);
  std::vector<Case> cases;
  cases.push_back(makeCase(
      "heartbeat",
      Heartbeat{393216, kMavTypeOnboardController, kMavAutopilotInvalid, 0, kMavStateActive, 3},
      s));
  cases.push_back(makeCase("heartbeat all zero", Heartbeat{0, 0, 0, 0, 0, 0}, s));
  SysStatus ss{0x1234567, 0xFFFFFFFF, 3, 500, 12600, -1, 10000, 1, 2, 3, 4, 65535, -1, 1, 2, 3};
  cases.push_back(makeCase("sys_status full", ss, s));
  ss.onboard_control_sensors_health_extended = 0;
  ss.onboard_control_sensors_enabled_extended = 0;
  cases.push_back(makeCase("sys_status truncated", ss, s));
  cases.push_back(
      makeCase("attitude", Attitude{123456, -0.1f, 0.2f, -3.14159f, 1e-7f, -2e3f, 0.5f}, s));
  cases.push_back(makeCase("local_position_ned",
                           LocalPositionNed{4000000000u, 1.5f, -2.25f, -30.125f, 0.1f, 0.2f, 0},
                           s));
  cases.push_back(makeCase(
      "command_long",
      CommandLong{1, -2, 3.5f, std::numeric_limits<float>::quiet_NaN(), 5, 6, -7, 400, 1, 1, 3},
      s));
  cases.push_back(makeCase("command_ack full", CommandAck{400, 4, 50, -123456, 7, 191}, s));
  cases.push_back(makeCase("command_ack short", CommandAck{176, 0, 0, 0, 0, 0}, s));
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 99;
  sp.x = 10.5f;
  sp.y = -4;
  sp.z = -2;
  sp.yaw = 1.25f;
  sp.yaw_rate = -0.5f;
  sp.vx = std::numeric_limits<float>::infinity();
  sp.afz = -std::numeric_limits<float>::infinity();
  sp.type_mask = kTypeMaskPositionYaw;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.coordinate_frame = kMavFrameLocalNed;
  cases.push_back(makeCase("set_position_target_local_ned", sp, s));
  StatusText st;
  st.severity = kSeverityWarning;
  st.setText("topex: 50 characters of status text, exactly 50 ch");
  st.id = 300;
  st.chunk_seq = 1;
  cases.push_back(makeCase("statustext full", st, s));
  StatusText hi;
  hi.severity = kSeverityInfo;
  hi.setText("exploring");
  cases.push_back(makeCase("statustext short", hi, s));
  Odometry od;
  od.time_usec = 18446744073709551000ull;  // beyond 2^53: node must use BigInt
  od.x = 1;
  od.y = -2;
  od.z = 3;
  od.q = {0.70710677f, 0, 0, 0.70710677f};
  od.vx = 0.25f;
  od.yawspeed = -0.125f;
  for (std::size_t i = 0; i < 21; ++i) od.pose_covariance[i] = static_cast<float>(i) * 0.01f;
  od.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  od.frame_id = kMavFrameLocalFrd;
  od.child_frame_id = kMavFrameBodyFrd;
  od.reset_counter = 3;
  od.estimator_type = 6;
  od.quality = -1;
  cases.push_back(makeCase("odometry full", od, s));
  od.quality = 0;
  od.estimator_type = 0;
  od.reset_counter = 0;
  cases.push_back(makeCase("odometry truncated", od, s));
  return cases;
}

class NodePeer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto why = node_script::missing()) GTEST_SKIP() << *why;
  }

  // Feeds lines to `node peer.js <mode>` and returns its answer lines.
  static std::vector<std::string> runPeer(const std::string& mode,
                                          const std::vector<std::string>& lines) {
    return node_script::run("peer.js", mode, lines);
  }
};

TEST_F(NodePeer, OurFramesDecodeThereToTheSameFields) {
  const std::vector<Case> cases = allCases();
  std::vector<std::string> lines;
  for (const Case& c : cases) lines.push_back(toHex(c.ours));
  // All of them again in one datagram, and one with a corrupted CRC.
  std::string all;
  for (const Case& c : cases) all += toHex(c.ours);
  lines.push_back(all);
  auto bad = cases.front().ours;
  bad.back() ^= 0xFF;
  lines.push_back(toHex(bad));

  const auto answers = runPeer("decode", lines);
  ASSERT_EQ(answers.size(), lines.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.label);
    const auto a = nlohmann::json::parse(answers[i]);
    ASSERT_FALSE(a.contains("error")) << a.dump();
    ASSERT_EQ(a.at("frames").size(), 1u) << a.dump();
    const auto& f = a.at("frames")[0];
    EXPECT_EQ(f.at("name"), c.name);
    EXPECT_EQ(f.at("msgid"), c.header.msgid);
    EXPECT_EQ(f.at("seq"), c.header.seq);
    EXPECT_EQ(f.at("sysid"), c.header.sysid);
    EXPECT_EQ(f.at("compid"), c.header.compid);
    EXPECT_EQ(f.at("len"), c.header.len);
    EXPECT_EQ(f.at("fields"), c.fields)
        << "node: " << f.at("fields").dump() << "\nours: " << c.fields.dump();
  }
  const auto together = nlohmann::json::parse(answers[cases.size()]);
  EXPECT_EQ(together.at("frames").size(), cases.size());
  EXPECT_EQ(together.at("valid"), cases.size());
  const auto corrupted = nlohmann::json::parse(answers[cases.size() + 1]);
  EXPECT_TRUE(corrupted.at("frames").empty());
  EXPECT_EQ(corrupted.at("invalid"), 1);
  DatagramParser parser;
  EXPECT_TRUE(parser.parse(bad).frames.empty());
  EXPECT_EQ(parser.counters().rejectedBy(RejectReason::kBadCrc), 1u);
}

TEST_F(NodePeer, TheirFramesDecodeHereToTheSameFieldsAndBytes) {
  const std::vector<Case> cases = allCases();
  std::vector<std::string> lines;
  for (const Case& c : cases) {
    const nlohmann::json spec{{"name", c.name},
                              {"sysid", c.header.sysid},
                              {"compid", c.header.compid},
                              {"seq", c.header.seq},
                              {"fields", c.fields}};
    lines.push_back(spec.dump());
  }
  const auto answers = runPeer("encode", lines);
  ASSERT_EQ(answers.size(), cases.size());
  DatagramParser parser;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.label);
    ASSERT_EQ(answers[i].find("error"), std::string::npos) << answers[i];
    const auto bytes = fromHex(answers[i]);
    const auto parsed = parser.parse(bytes);
    ASSERT_TRUE(parsed.rejections.empty()) << toString(parsed.rejections.front().reason);
    ASSERT_EQ(parsed.frames.size(), 1u);
    const Frame& f = parsed.frames.front();
    EXPECT_EQ(f.header.msgid, c.header.msgid);
    EXPECT_EQ(f.header.seq, c.header.seq);
    EXPECT_EQ(f.header.sysid, c.header.sysid);
    EXPECT_EQ(f.header.compid, c.header.compid);
    EXPECT_EQ(c.decode(f), c.fields);
    if (c.all_zero) {
      EXPECT_EQ(f.header.len, 0);  // node sends nothing; we send one zero byte
      EXPECT_EQ(c.header.len, 1);
    } else {
      EXPECT_EQ(answers[i], toHex(c.ours)) << "the two encoders disagree";
    }
  }
  EXPECT_EQ(parser.counters().frames, cases.size());
}

}  // namespace
}  // namespace topex::mavlink
