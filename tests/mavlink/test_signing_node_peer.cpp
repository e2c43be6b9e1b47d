// MAVLink 2 signing cross-checked with node-mavlink (tools/mavlink_peer/sign.js) both ways: it
// signs the same bytes we do and accepts ours, and each side catches the other's tampering.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "node_script.hpp"
#include "signing_fixtures.hpp"
#include "topex/mavlink/datagram_parser.hpp"

namespace topex::mavlink {
namespace {

using namespace signing_test;

// ---------------------------------------------------------------------------------------------
// Cross-check with node-mavlink (tools/mavlink_peer/sign.js); skips without node or node_modules.

class NodeSigning : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto why = node_script::missing()) GTEST_SKIP() << *why;
  }

  // Feeds lines to `node sign.js <mode> <key>` and returns its answer lines.
  static std::vector<std::string> runSign(const std::string& mode,
                                          const std::vector<std::string>& lines) {
    return node_script::run("sign.js", mode + " " + kKeyHex, lines);
  }
};

// Unsigned frames of several types and lengths, from several streams.
std::vector<std::vector<std::uint8_t>> unsignedFrames() {
  std::vector<std::vector<std::uint8_t>> out;
  auto add = [&](const auto& msg, FrameSource src) {
    FrameBuffer buf{};
    const std::size_t n = encodeMessage(msg, src, buf);
    out.push_back(bytesOf(buf, n));
  };
  add(heartbeat(), FrameSource{1, 1, 0});
  add(Attitude{123456, -0.1f, 0.2f, -3.14159f, 1e-7f, -2e3f, 0.5f}, FrameSource{1, 1, 1});
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 99;
  sp.x = 10.5f;
  sp.z = -2;
  sp.type_mask = kTypeMaskPositionYaw;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.coordinate_frame = kMavFrameLocalNed;
  add(sp, FrameSource{7, kMavCompIdOnboardComputer, 200});
  StatusText st;
  st.severity = kSeverityWarning;
  st.setText("signed hello");
  add(st, FrameSource{7, kMavCompIdOnboardComputer, 201});
  Odometry od;
  od.time_usec = 18446744073709551000ull;
  od.x = 1;
  od.q = {1, 0, 0, 0};
  od.quality = -1;
  add(od, FrameSource{1, 1, 2});
  add(CommandAck{400, 4, 50, -123456, 7, 191}, FrameSource{1, 1, 3});
  return out;
}

TEST_F(NodeSigning, NodeSignsTheSameBytesAndWeAcceptThem) {
  const auto frames = unsignedFrames();
  std::vector<std::string> lines;
  std::vector<std::uint64_t> stamps;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // Over 2^32, to catch 32-bit arithmetic on either side.
    stamps.push_back(0x01234567890ull + 1000 * i);
    lines.push_back(nlohmann::json{{"hex", toHex(frames[i])},
                                   {"link_id", static_cast<int>(i % 3)},
                                   {"timestamp", stamps[i]}}
                        .dump());
  }
  const auto answers = runSign("sign", lines);
  ASSERT_EQ(answers.size(), frames.size());
  SignatureVerifier verifier(kKey);
  DatagramParser parser;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    ASSERT_EQ(answers[i].find("error"), std::string::npos) << answers[i];
    const auto theirs = fromHex(answers[i]);
    // Our signing of the same frame gives the same bytes.
    FrameBuffer buf{};
    std::copy(frames[i].begin(), frames[i].end(), buf.begin());
    const Frame plain = decodeOne(frames[i]);
    const std::uint8_t crc_extra = findKnownMessage(plain.header.msgid)->crc_extra;
    const std::size_t n = signFrame(buf, frames[i].size(), crc_extra, kKey,
                                    static_cast<std::uint8_t>(i % 3), stamps[i]);
    EXPECT_EQ(toHex(bytesOf(buf, n)), answers[i]);
    EXPECT_TRUE(signatureMatches(kKey, theirs));
    const auto parsed = parser.parse(theirs);
    ASSERT_EQ(parsed.frames.size(), 1u);
    EXPECT_EQ(verifier.verify(parsed.frames[0], 0), SignatureCheck::kAccepted);
    EXPECT_EQ(parsed.frames[0].signature->timestamp, stamps[i]);
  }
  // Replayed, they are rejected; tampered, they fail the signature.
  auto replay = parser.parse(fromHex(answers[0]));
  EXPECT_EQ(verifier.verify(replay.frames.at(0), 0), SignatureCheck::kReplay);
  SignatureVerifier wrong_key(kOtherKey);
  EXPECT_EQ(wrong_key.verify(replay.frames.at(0), 0), SignatureCheck::kBadSignature);
}

TEST_F(NodeSigning, NodeAcceptsOurSignedFramesAndCatchesTampering) {
  SigningSender a(1, kMavCompIdOnboardComputer, kKey, 4, 0x10000000000ull);
  std::vector<std::string> lines;
  std::vector<std::uint64_t> stamps;
  std::string together;
  for (std::uint32_t i = 0; i < 5; ++i) {
    FrameBuffer buf{};
    const std::size_t n = a.encode(heartbeat(i * 1000), buf, 0);
    ASSERT_GT(n, 0u);
    lines.push_back(toHex(bytesOf(buf, n)));
    together += lines.back();
    stamps.push_back(a.signer().lastTimestamp());
  }
  lines.push_back(together);
  auto tampered = fromHex(lines[0]);
  tampered[tampered.size() - 1] ^= 0x01;  // signature byte: CRC still valid, signature not
  lines.push_back(toHex(tampered));

  const auto answers = runSign("verify", lines);
  ASSERT_EQ(answers.size(), lines.size());
  for (std::size_t i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    const auto j = nlohmann::json::parse(answers[i]);
    ASSERT_FALSE(j.contains("error")) << j.dump();
    ASSERT_EQ(j.at("frames").size(), 1u) << j.dump();
    const auto& f = j.at("frames")[0];
    EXPECT_EQ(f.at("signed"), true);
    EXPECT_EQ(f.at("matches"), true);
    EXPECT_EQ(f.at("link_id"), 4);
    EXPECT_EQ(f.at("timestamp"), stamps[i]);
    EXPECT_EQ(f.at("sysid"), 1);
    EXPECT_EQ(f.at("compid"), kMavCompIdOnboardComputer);
  }
  const auto all = nlohmann::json::parse(answers[5]);
  ASSERT_EQ(all.at("frames").size(), 5u);
  for (const auto& f : all.at("frames")) EXPECT_EQ(f.at("matches"), true);
  const auto bad = nlohmann::json::parse(answers[6]);
  ASSERT_EQ(bad.at("frames").size(), 1u) << bad.dump();
  EXPECT_EQ(bad.at("frames")[0].at("matches"), false);
  SignatureVerifier v(kKey);
  EXPECT_EQ(v.verify(decodeOne(tampered), 0), SignatureCheck::kBadSignature);
}

}  // namespace
}  // namespace topex::mavlink
