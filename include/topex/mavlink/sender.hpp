#pragma once
// One sending component (sysid, compid) and its frame sequence counter, which MAVLink keeps
// per component and lets wrap at 255 so receivers can count lost frames.

#include "topex/mavlink/codec.hpp"

#include <cstdint>

namespace topex::mavlink {

// Encodes frames as one component, numbering them.
class Sender {
 public:
  Sender(std::uint8_t sysid, std::uint8_t compid) noexcept : sysid_(sysid), compid_(compid) {}

  // Encodes `msg` with the next sequence number; returns the frame size.
  template <class Msg>
  std::size_t encode(const Msg& msg, FrameBuffer& out) noexcept {
    const std::size_t n = encodeMessage(msg, FrameSource{sysid_, compid_, seq_}, out);
    if (n > 0) ++seq_;  // uint8_t: wraps 255 -> 0
    return n;
  }

  std::uint8_t sysid() const noexcept { return sysid_; }
  std::uint8_t compid() const noexcept { return compid_; }
  std::uint8_t nextSeq() const noexcept { return seq_; }

 private:
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
};

}  // namespace topex::mavlink
