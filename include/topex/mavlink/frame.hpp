#pragma once
// MAVLink 2 frames: the wire layout, encoding into a caller's buffer and decoding one frame from
// the front of a byte span. Pure functions; nothing here allocates or throws.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace topex::mavlink {

inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::size_t kHeaderLen = 10;    // magic .. msgid
inline constexpr std::size_t kChecksumLen = 2;
inline constexpr std::size_t kSignatureLen = 13;  // link id + 48-bit timestamp + 48-bit signature
inline constexpr std::size_t kMaxPayloadLen = 255;
inline constexpr std::size_t kMinFrameLen = kHeaderLen + kChecksumLen;
inline constexpr std::size_t kMaxFrameLen =
    kHeaderLen + kMaxPayloadLen + kChecksumLen + kSignatureLen;  // 280
inline constexpr std::size_t kV1HeaderLen = 6;    // magic, len, seq, sysid, compid, msgid
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::uint32_t kMaxMsgId = 0xFFFFFF;

// Room for the largest frame; the encode path writes here and never allocates.
using FrameBuffer = std::array<std::uint8_t, kMaxFrameLen>;

struct FrameHeader {
  std::uint8_t len = 0;  // payload bytes on the wire, after the sender's zero truncation
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;  // 24 bits
};

// The 13 trailing bytes of a signed frame, kept for a later signing feature (not verified here).
struct Signature {
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  // 48 bits, 10 µs units since 2015-01-01
  std::array<std::uint8_t, 6> signature{};
};

// A checked frame. The payload is zero-filled past header.len, so any message up to 255 bytes
// unpacks from it without bounds checks.
struct Frame {
  FrameHeader header;
  std::array<std::uint8_t, kMaxPayloadLen> payload{};
  std::optional<Signature> signature;
};

// Why a frame was not decoded. Every rejection is counted under one of these.
enum class RejectReason : std::uint8_t {
  kBadMagic,        // bytes that do not start a frame (skipped up to the next magic byte)
  kMavlink1,        // a well-formed MAVLink 1 frame: this link speaks v2 only
  kTruncated,       // header, payload, checksum or signature runs past the end of the data
  kBadCrc,          // checksum mismatch for a known message
  kUnknownMessage,  // msgid without a known crc_extra, so it cannot be checked
  kIncompatFlags,   // incompat flags this decoder does not understand: must be dropped
  kBadLength,       // a datagram larger than any UDP payload, rejected whole
};
inline constexpr std::size_t kRejectReasonCount = 7;

// Stable snake_case names for logs and status output ("bad_crc", "mavlink1", ...).
const char* toString(RejectReason reason) noexcept;

// What a receiver needs to know about a msgid to check and unpack it.
struct MessageInfo {
  std::uint32_t msgid = 0;
  std::uint8_t crc_extra = 0;
  std::uint8_t payload_len = 0;  // full length, extensions included
  const char* name = "";
};

// Result of decodeFrame: either a frame or a reason; `consumed` bytes may be skipped either way
// (for kTruncated it is the rest of the input).
struct DecodeResult {
  std::optional<RejectReason> reject;
  std::size_t consumed = 0;
};

// Writes magic, header (len computed), the zero-truncated payload (at least 1 byte kept, as the C
// reference does) and checksum into `out`. Returns the frame size, or 0 if the payload is longer
// than 255 bytes, msgid exceeds 24 bits, or incompat_flags is not 0 (signing is not supported).
std::size_t encodeFrame(const FrameHeader& header, std::uint8_t crc_extra,
                        std::span<const std::uint8_t> payload, FrameBuffer& out) noexcept;

// Decodes the frame at the front of `bytes` into `frame` using `lookup(msgid) -> const
// MessageInfo*` (nullptr = unknown) for the crc_extra. Reads only inside `bytes`.
DecodeResult decodeFrame(std::span<const std::uint8_t> bytes, Frame& frame,
                         const MessageInfo* (*lookup)(std::uint32_t) noexcept) noexcept;

}  // namespace topex::mavlink
