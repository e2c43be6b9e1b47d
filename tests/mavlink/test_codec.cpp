// CRC, frame encode/decode, zero truncation both ways, length-0 payloads, signatures, and the
// crc_extra of every message recomputed from its field list.

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "hex.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/crc.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/message_table.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::mavlink {
namespace {

using test::fromHex;
using test::toHex;

std::span<const std::uint8_t> bytesOf(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc, CheckValueOfMcrf4xx) {
  EXPECT_EQ(crc16(bytesOf("123456789")), 0x6F91);
  static_assert(crc16(std::span<const std::uint8_t>{}) == 0xFFFF);
}

// crc_extra from the field list exactly as §4 of the notes defines it: "NAME " then "type name "
// per non-extension field in wire order, arrays adding one raw length byte.
struct FieldDef {
  std::string type;
  std::string name;
  int array_len = 0;
};

std::uint8_t crcExtraOf(const std::string& msg, const std::vector<FieldDef>& fields) {
  std::uint16_t c = crc16(bytesOf(msg + " "));
  for (const FieldDef& f : fields) {
    c = crcAccumulate(c, bytesOf(f.type + " "));
    c = crcAccumulate(c, bytesOf(f.name + " "));
    if (f.array_len > 0) c = crcAccumulate(c, static_cast<std::uint8_t>(f.array_len));
  }
  return static_cast<std::uint8_t>((c & 0xFF) ^ (c >> 8));
}

TEST(MessageTable, CrcExtraRecomputedFromFieldLists) {
  const std::vector<FieldDef> f_ned{{"uint32_t", "time_boot_ms"},
                                    {"float", "x"},
                                    {"float", "y"},
                                    {"float", "z"},
                                    {"float", "vx"},
                                    {"float", "vy"},
                                    {"float", "vz"}};
  EXPECT_EQ(crcExtraOf("LOCAL_POSITION_NED", f_ned), LocalPositionNed::kCrcExtra);
  EXPECT_EQ(crcExtraOf("HEARTBEAT", {{"uint32_t", "custom_mode"},
                                     {"uint8_t", "type"},
                                     {"uint8_t", "autopilot"},
                                     {"uint8_t", "base_mode"},
                                     {"uint8_t", "system_status"},
                                     {"uint8_t", "mavlink_version"}}),
            Heartbeat::kCrcExtra);
  EXPECT_EQ(crcExtraOf("SYS_STATUS", {{"uint32_t", "onboard_control_sensors_present"},
                                      {"uint32_t", "onboard_control_sensors_enabled"},
                                      {"uint32_t", "onboard_control_sensors_health"},
                                      {"uint16_t", "load"},
                                      {"uint16_t", "voltage_battery"},
                                      {"int16_t", "current_battery"},
                                      {"uint16_t", "drop_rate_comm"},
                                      {"uint16_t", "errors_comm"},
                                      {"uint16_t", "errors_count1"},
                                      {"uint16_t", "errors_count2"},
                                      {"uint16_t", "errors_count3"},
                                      {"uint16_t", "errors_count4"},
                                      {"int8_t", "battery_remaining"}}),
            SysStatus::kCrcExtra);
  EXPECT_EQ(crcExtraOf("ATTITUDE", {{"uint32_t", "time_boot_ms"},
                                    {"float", "roll"},
                                    {"float", "pitch"},
                                    {"float", "yaw"},
                                    {"float", "rollspeed"},
                                    {"float", "pitchspeed"},
                                    {"float", "yawspeed"}}),
            Attitude::kCrcExtra);
  EXPECT_EQ(crcExtraOf("COMMAND_LONG", {{"float", "param1"},
                                        {"float", "param2"},
                                        {"float", "param3"},
                                        {"float", "param4"},
                                        {"float", "param5"},
                                        {"float", "param6"},
                                        {"float", "param7"},
                                        {"uint16_t", "command"},
                                        {"uint8_t", "target_system"},
                                        {"uint8_t", "target_component"},
                                        {"uint8_t", "confirmation"}}),
            CommandLong::kCrcExtra);
  EXPECT_EQ(crcExtraOf("COMMAND_ACK", {{"uint16_t", "command"}, {"uint8_t", "result"}}),
            CommandAck::kCrcExtra);
  EXPECT_EQ(crcExtraOf("SET_POSITION_TARGET_LOCAL_NED", {{"uint32_t", "time_boot_ms"},
                                                         {"float", "x"},
                                                         {"float", "y"},
                                                         {"float", "z"},
                                                         {"float", "vx"},
                                                         {"float", "vy"},
                                                         {"float", "vz"},
                                                         {"float", "afx"},
                                                         {"float", "afy"},
                                                         {"float", "afz"},
                                                         {"float", "yaw"},
                                                         {"float", "yaw_rate"},
                                                         {"uint16_t", "type_mask"},
                                                         {"uint8_t", "target_system"},
                                                         {"uint8_t", "target_component"},
                                                         {"uint8_t", "coordinate_frame"}}),
            SetPositionTargetLocalNed::kCrcExtra);
  EXPECT_EQ(crcExtraOf("STATUSTEXT", {{"uint8_t", "severity"}, {"char", "text", 50}}),
            StatusText::kCrcExtra);
  EXPECT_EQ(crcExtraOf("ODOMETRY", {{"uint64_t", "time_usec"},
                                    {"float", "x"},
                                    {"float", "y"},
                                    {"float", "z"},
                                    {"float", "q", 4},
                                    {"float", "vx"},
                                    {"float", "vy"},
                                    {"float", "vz"},
                                    {"float", "rollspeed"},
                                    {"float", "pitchspeed"},
                                    {"float", "yawspeed"},
                                    {"float", "pose_covariance", 21},
                                    {"float", "velocity_covariance", 21},
                                    {"uint8_t", "frame_id"},
                                    {"uint8_t", "child_frame_id"}}),
            Odometry::kCrcExtra);
}

TEST(MessageTable, FindsEveryKnownMessageAndNothingElse) {
  for (const MessageInfo& info : kKnownMessages) {
    ASSERT_NE(findKnownMessage(info.msgid), nullptr) << info.name;
    EXPECT_EQ(findKnownMessage(info.msgid)->crc_extra, info.crc_extra);
  }
  EXPECT_EQ(findKnownMessage(85), nullptr);
  EXPECT_EQ(findKnownMessage(0xFFFFFF), nullptr);
  static_assert(findKnownMessage(331)->payload_len == 233);
  static_assert(findKnownMessage(77)->payload_len == 10);
}

Frame decodeOne(std::span<const std::uint8_t> bytes) {
  Frame f;
  const DecodeResult r = decodeFrame(bytes, f, &findKnownMessage);
  EXPECT_FALSE(r.reject.has_value()) << (r.reject ? toString(*r.reject) : "");
  EXPECT_EQ(r.consumed, bytes.size());
  return f;
}

TEST(Frame, ZeroTruncationOnSendKeepsOneByte) {
  FrameBuffer buf{};
  Heartbeat zero;
  zero.mavlink_version = 0;
  const std::size_t n = encodeMessage(zero, FrameSource{1, 1, 7}, buf);
  ASSERT_EQ(n, kMinFrameLen + 1);
  EXPECT_EQ(buf[1], 1);  // len 1, as the C reference sends, not node-mavlink's 0
  EXPECT_EQ(buf[10], 0);

  StatusText st;
  st.severity = kSeverityInfo;
  st.setText("hello");
  const std::size_t m = encodeMessage(st, FrameSource{1, 191, 3}, buf);
  EXPECT_EQ(buf[1], 6);  // notes §3: 6 of 54
  EXPECT_EQ(m, kMinFrameLen + 6);
}

TEST(Frame, ZeroFillOnReceiveRestoresTruncatedFields) {
  CommandLong c;
  c.param1 = 1;
  c.command = kMavCmdComponentArmDisarm;
  c.target_system = 1;
  c.target_component = 1;
  FrameBuffer buf{};
  const std::size_t n = encodeMessage(c, FrameSource{1, 191, 2}, buf);
  EXPECT_EQ(buf[1], 32);  // confirmation = 0 is truncated
  const Frame f = decodeOne(std::span(buf).first(n));
  EXPECT_EQ(f.header.len, 32);
  const auto back = decodeMessage<CommandLong>(f);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, c);
  EXPECT_FALSE(decodeMessage<CommandAck>(f).has_value());
}

TEST(Frame, LengthZeroPayloadDecodesToZeroFields) {
  // node-mavlink's all-zero HEARTBEAT (len 0), from the test vectors.
  const auto bytes = fromHex("fd0000000701010000006146");
  const Frame f = decodeOne(bytes);
  EXPECT_EQ(f.header.len, 0);
  const auto hb = decodeMessage<Heartbeat>(f);
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->custom_mode, 0u);
  EXPECT_EQ(hb->mavlink_version, 0);
}

TEST(Frame, LongerPayloadThanKnownIgnoresTheExtraBytes) {
  // A newer COMMAND_ACK definition could add extensions: 12 bytes where we know 10.
  std::array<std::uint8_t, 12> payload{};
  payload[0] = 0x90;  // command 400
  payload[1] = 0x01;
  payload[11] = 0x5A;
  FrameHeader h;
  h.msgid = CommandAck::kMsgId;
  FrameBuffer buf{};
  const std::size_t n = encodeFrame(h, CommandAck::kCrcExtra, payload, buf);
  const Frame f = decodeOne(std::span(buf).first(n));
  const auto ack = decodeMessage<CommandAck>(f);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->command, 400);
}

TEST(Frame, EncodeRefusesWhatItCannotSend) {
  FrameBuffer buf{};
  std::array<std::uint8_t, 256> too_long{};
  EXPECT_EQ(encodeFrame(FrameHeader{}, 0, too_long, buf), 0u);
  FrameHeader signed_header;
  signed_header.incompat_flags = kIncompatSigned;
  EXPECT_EQ(encodeFrame(signed_header, 0, std::span(too_long).first(4), buf), 0u);
  FrameHeader big_id;
  big_id.msgid = 0x1000000;
  EXPECT_EQ(encodeFrame(big_id, 0, std::span(too_long).first(4), buf), 0u);
}

TEST(Frame, MsgIdIs24BitLittleEndian) {
  Odometry o;
  o.quality = 100;
  FrameBuffer buf{};
  const std::size_t n = encodeMessage(o, FrameSource{1, 1, 0}, buf);
  EXPECT_EQ(buf[7], 0x4B);
  EXPECT_EQ(buf[8], 0x01);
  EXPECT_EQ(buf[9], 0x00);
  EXPECT_EQ(decodeOne(std::span(buf).first(n)).header.msgid, 331u);
}

TEST(Frame, SignedFrameExposesTheSignatureBlock) {
  // The HEARTBEAT test vector with the signed flag and 13 signature bytes appended. The CRC does
  // not cover the signature but does cover incompat_flags, so it is recomputed here.
  auto bytes = fromHex("fd09000000010100000000000600020c990403abb7");
  bytes[2] = kIncompatSigned;
  std::uint16_t crc = crcAccumulate(kCrcInit, std::span(bytes).subspan(1, 9 + 9));
  crc = crcAccumulate(crc, Heartbeat::kCrcExtra);
  bytes[19] = static_cast<std::uint8_t>(crc & 0xFF);
  bytes[20] = static_cast<std::uint8_t>(crc >> 8);
  const auto sig = fromHex(
      "07"
      "060504030201"
      "a1a2a3a4a5a6");
  bytes.insert(bytes.end(), sig.begin(), sig.end());

  const Frame f = decodeOne(bytes);
  ASSERT_TRUE(f.signature);
  EXPECT_EQ(f.signature->link_id, 7);
  EXPECT_EQ(f.signature->timestamp, 0x010203040506u);
  EXPECT_EQ(toHex(f.signature->signature), "a1a2a3a4a5a6");
  EXPECT_EQ(decodeMessage<Heartbeat>(f)->custom_mode, 393216u);

  // Without its signature bytes the same frame is truncated, not misread.
  Frame g;
  const DecodeResult r =
      decodeFrame(std::span(bytes).first(bytes.size() - 1), g, &findKnownMessage);
  ASSERT_TRUE(r.reject);
  EXPECT_EQ(*r.reject, RejectReason::kTruncated);
}

TEST(Frame, UnknownIncompatFlagsAreDropped) {
  auto bytes = fromHex("fd09000000010100000000000600020c990403abb7");
  bytes[2] = 0x02;
  Frame f;
  const DecodeResult r = decodeFrame(bytes, f, &findKnownMessage);
  ASSERT_TRUE(r.reject);
  EXPECT_EQ(*r.reject, RejectReason::kIncompatFlags);
  EXPECT_EQ(r.consumed, bytes.size());
}

TEST(Messages, EveryTypeRoundTripsThroughAFrame) {
  Sender sender(42, kMavCompIdOnboardComputer);
  FrameBuffer buf{};
  auto roundTrip = [&](const auto& msg) {
    using Msg = std::decay_t<decltype(msg)>;
    const std::uint8_t seq = sender.nextSeq();
    const std::size_t n = sender.encode(msg, buf);
    const Frame f = decodeOne(std::span(buf).first(n));
    EXPECT_EQ(f.header.seq, seq);
    EXPECT_EQ(f.header.sysid, 42);
    EXPECT_EQ(f.header.compid, 191);
    const auto back = decodeMessage<Msg>(f);
    ASSERT_TRUE(back) << Msg::kName;
    EXPECT_EQ(*back, msg) << Msg::kName;
  };
  roundTrip(Heartbeat{393216, 2, 12, 153, 4, 3});
  SysStatus ss;
  ss.onboard_control_sensors_present = 0xDEADBEEF;
  ss.current_battery = -1;
  ss.battery_remaining = -1;
  ss.onboard_control_sensors_health_extended = 5;
  roundTrip(ss);
  roundTrip(Attitude{1, 0.1f, -0.2f, 3.0f, 0.01f, 0.02f, -0.03f});
  roundTrip(LocalPositionNed{5000, 1, 2, -3, 0.5f, 0, -0.25f});
  roundTrip(CommandLong{1, 2, 3, 4, 5, 6, 7, 400, 1, 1, 1});
  roundTrip(CommandAck{400, 0, 100, -7, 42, 191});
  SetPositionTargetLocalNed sp;
  sp.x = 1;
  sp.yaw = -1.5f;
  sp.type_mask = kTypeMaskPositionYaw;
  sp.coordinate_frame = kMavFrameLocalNed;
  roundTrip(sp);
  StatusText st;
  st.setText(std::string(50, 'x'));
  st.id = 513;
  st.chunk_seq = 2;
  roundTrip(st);
  Odometry od;
  od.time_usec = 0x0123456789ABCDEFull;
  od.q = {0.5f, 0.5f, -0.5f, 0.5f};
  od.velocity_covariance[20] = 9;
  od.quality = -1;
  roundTrip(od);
}

TEST(Messages, StatusTextTruncatesAtFiftyCharacters) {
  StatusText st;
  st.setText(std::string(60, 'a') + "tail");
  EXPECT_EQ(st.textView(), std::string(50, 'a'));
  st.setText("short");
  EXPECT_EQ(st.textView(), "short");
  EXPECT_EQ(st.text[5], '\0');
}

TEST(Sender, SequenceWrapsPerComponent) {
  Sender a(1, 191);
  Sender b(1, 192);
  FrameBuffer buf{};
  for (int i = 0; i < 256; ++i) a.encode(Heartbeat{}, buf);
  EXPECT_EQ(a.nextSeq(), 0);  // wrapped
  a.encode(Heartbeat{}, buf);
  EXPECT_EQ(buf[4], 0);
  EXPECT_EQ(a.nextSeq(), 1);
  b.encode(Heartbeat{}, buf);
  EXPECT_EQ(buf[4], 0);  // b counts on its own
}

}  // namespace
}  // namespace topex::mavlink
