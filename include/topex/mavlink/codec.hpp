#pragma once
// Typed messages to and from frames: pack + frame encode on the way out, msgid check + unpack
// of the zero-filled payload on the way in.

#include "topex/mavlink/frame.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <span>

namespace topex::mavlink {

// Who sends a frame and its place in that sender's sequence.
struct FrameSource {
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint8_t seq = 0;
};

// Encodes `msg` as one MAVLink 2 frame into `out`; returns the frame size (never 0 for these
// messages). No allocation.
template <class Msg>
std::size_t encodeMessage(const Msg& msg, FrameSource source, FrameBuffer& out) noexcept {
  std::array<std::uint8_t, Msg::kPayloadLen> payload{};
  msg.pack(payload);
  FrameHeader header;
  header.seq = source.seq;
  header.sysid = source.sysid;
  header.compid = source.compid;
  header.msgid = Msg::kMsgId;
  return encodeFrame(header, Msg::kCrcExtra, payload, out);
}

// The message in `frame`, or nullopt if the frame carries another msgid.
template <class Msg>
std::optional<Msg> decodeMessage(const Frame& frame) noexcept {
  if (frame.header.msgid != Msg::kMsgId) return std::nullopt;
  return Msg::unpack(std::span<const std::uint8_t, Msg::kPayloadLen>(frame.payload.data(),
                                                                     Msg::kPayloadLen));
}

}  // namespace topex::mavlink
