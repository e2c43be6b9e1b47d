#include "topex/mavlink/frame.hpp"

#include "topex/mavlink/crc.hpp"

#include <algorithm>

namespace topex::mavlink {

const char* toString(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kBadMagic: return "bad_magic";
    case RejectReason::kMavlink1: return "mavlink1";
    case RejectReason::kTruncated: return "truncated";
    case RejectReason::kBadCrc: return "bad_crc";
    case RejectReason::kUnknownMessage: return "unknown_message";
    case RejectReason::kIncompatFlags: return "incompat_flags";
    case RejectReason::kBadLength: return "bad_length";
  }
  return "unknown_reason";
}

std::size_t encodeFrame(const FrameHeader& header, std::uint8_t crc_extra,
                        std::span<const std::uint8_t> payload, FrameBuffer& out) noexcept {
  if (payload.size() > kMaxPayloadLen || header.msgid > kMaxMsgId || header.incompat_flags != 0) {
    return 0;
  }
  // Zero truncation keeps at least one byte, like the C reference's _mav_trim_payload.
  std::size_t len = payload.size();
  while (len > 1 && payload[len - 1] == 0) --len;

  out[0] = kMagicV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;
  out[3] = header.compat_flags;
  out[4] = header.seq;
  out[5] = header.sysid;
  out[6] = header.compid;
  out[7] = static_cast<std::uint8_t>(header.msgid & 0xFF);
  out[8] = static_cast<std::uint8_t>((header.msgid >> 8) & 0xFF);
  out[9] = static_cast<std::uint8_t>((header.msgid >> 16) & 0xFF);
  std::copy_n(payload.begin(), len, out.begin() + kHeaderLen);

  std::uint16_t crc = crcAccumulate(kCrcInit, std::span(out).subspan(1, kHeaderLen - 1 + len));
  crc = crcAccumulate(crc, crc_extra);
  out[kHeaderLen + len] = static_cast<std::uint8_t>(crc & 0xFF);
  out[kHeaderLen + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderLen + len + kChecksumLen;
}

namespace {

bool isMagic(std::uint8_t b) noexcept { return b == kMagicV2 || b == kMagicV1; }

DecodeResult rejected(RejectReason reason, std::size_t consumed) noexcept {
  return DecodeResult{reason, consumed};
}

}  // namespace

DecodeResult decodeFrame(std::span<const std::uint8_t> bytes, Frame& frame,
                         const MessageInfo* (*lookup)(std::uint32_t) noexcept) noexcept {
  const std::size_t size = bytes.size();
  if (size == 0) return rejected(RejectReason::kTruncated, 0);

  if (!isMagic(bytes[0])) {
    // Garbage counts once per run, not per byte: skip to the next byte that could start a frame.
    const auto next = std::find_if(bytes.begin() + 1, bytes.end(), isMagic);
    return rejected(RejectReason::kBadMagic, static_cast<std::size_t>(next - bytes.begin()));
  }

  if (bytes[0] == kMagicV1) {
    // Skipped whole, so a v2 frame behind it in the same datagram is still read.
    if (size < kV1HeaderLen) return rejected(RejectReason::kTruncated, size);
    const std::size_t total = kV1HeaderLen + bytes[1] + kChecksumLen;
    if (size < total) return rejected(RejectReason::kTruncated, size);
    return rejected(RejectReason::kMavlink1, total);
  }

  if (size < kHeaderLen) return rejected(RejectReason::kTruncated, size);
  const std::uint8_t len = bytes[1];
  const std::uint8_t incompat = bytes[2];
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = kHeaderLen + len + kChecksumLen + (is_signed ? kSignatureLen : 0);
  if (size < total) return rejected(RejectReason::kTruncated, size);
  if ((incompat & ~kIncompatSigned) != 0) return rejected(RejectReason::kIncompatFlags, total);

  const std::uint32_t msgid = static_cast<std::uint32_t>(bytes[7]) |
                              (static_cast<std::uint32_t>(bytes[8]) << 8) |
                              (static_cast<std::uint32_t>(bytes[9]) << 16);
  const MessageInfo* info = lookup != nullptr ? lookup(msgid) : nullptr;
  if (info == nullptr) return rejected(RejectReason::kUnknownMessage, total);

  std::uint16_t crc = crcAccumulate(kCrcInit, bytes.subspan(1, kHeaderLen - 1 + len));
  crc = crcAccumulate(crc, info->crc_extra);
  const std::size_t crc_at = kHeaderLen + len;
  const auto wire_crc = static_cast<std::uint16_t>(bytes[crc_at] | (bytes[crc_at + 1] << 8));
  if (crc != wire_crc) return rejected(RejectReason::kBadCrc, total);

  frame.header = FrameHeader{len, incompat, bytes[3], bytes[4], bytes[5], bytes[6], msgid};
  // Zero-fill: the sender dropped trailing zero bytes, extensions included.
  const auto payload = bytes.subspan(kHeaderLen, len);
  std::copy(payload.begin(), payload.end(), frame.payload.begin());
  std::fill(frame.payload.begin() + len, frame.payload.end(), std::uint8_t{0});

  frame.signature.reset();
  if (is_signed) {
    const auto sig = bytes.subspan(crc_at + kChecksumLen, kSignatureLen);
    Signature s;
    s.link_id = sig[0];
    for (std::size_t i = 0; i < 6; ++i) {
      s.timestamp |= static_cast<std::uint64_t>(sig[1 + i]) << (8 * i);
    }
    std::copy_n(sig.begin() + 7, 6, s.signature.begin());
    frame.signature = s;
  }
  return DecodeResult{std::nullopt, total};
}

}  // namespace topex::mavlink
