#pragma once
// The signing tests' keys, known-answer frames and helpers, shared by the signing test files.

#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hex.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/signing.hpp"

namespace topex::mavlink::signing_test {

using test::fromHex;
using test::toHex;

inline SigningKey keyFromHex(const std::string& hex) { return parseSigningKeyHex(hex, "test"); }

// 00 01 .. 1f
inline const std::string kKeyHex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
inline const SigningKey kKey = keyFromHex(kKeyHex);
inline const SigningKey kOtherKey =
    keyFromHex("ff0102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f");

// The HEARTBEAT test vector of mavlink-testvectors.json, and the same frame signed with kKey on
// link 3 at timestamp 0x0123456789ab (Python: flag set, CRC recomputed with crc_extra 50, then
// hashlib.sha256(key + frame + link + ts)[:6]; node-mavlink's MavLinkPacketSignature agrees).
inline const std::string kHeartbeatHex = "fd09000000010100000000000600020c990403abb7";
inline const std::string kHeartbeatSignedHex =
    "fd09010000010100000000000600020c9904034c4f03ab8967452301507f05cd20f3";
inline constexpr std::uint64_t kKatTimestamp = 0x0123456789ab;

inline std::vector<std::uint8_t> bytesOf(const FrameBuffer& buf, std::size_t n) {
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

inline FrameBuffer bufferOf(const std::string& hex) {
  const auto bytes = fromHex(hex);
  FrameBuffer buf{};
  std::copy(bytes.begin(), bytes.end(), buf.begin());
  return buf;
}

inline Frame decodeOne(std::span<const std::uint8_t> bytes) {
  Frame f;
  const DecodeResult r = decodeFrame(bytes, f, &findKnownMessage);
  EXPECT_FALSE(r.reject) << toString(*r.reject);
  EXPECT_EQ(r.consumed, bytes.size());
  return f;
}

inline Heartbeat heartbeat(std::uint32_t custom_mode = 393216) {
  return Heartbeat{custom_mode, kMavTypeOnboardController, kMavAutopilotInvalid, 0,
                   kMavStateActive, 3};
}

// A signed frame from (sysid, compid) on `link` at `timestamp`, decoded.
inline Frame signedFrame(const SigningKey& key, std::uint8_t sysid, std::uint8_t compid,
                  std::uint8_t link, std::uint64_t timestamp, std::uint32_t custom_mode = 7) {
  FrameBuffer buf{};
  const std::size_t n = encodeMessage(heartbeat(custom_mode), FrameSource{sysid, compid, 0}, buf);
  const std::size_t s = signFrame(buf, n, Heartbeat::kCrcExtra, key, link, timestamp);
  EXPECT_EQ(s, n + kSignatureLen);
  return decodeOne(std::span(buf).first(s));
}

}  // namespace topex::mavlink::signing_test
