#pragma once
// The messages this codec knows, by msgid: what the receive path checks CRCs against.

#include "topex/mavlink/frame.hpp"
#include "topex/mavlink/messages.hpp"

#include <array>
#include <cstdint>

namespace topex::mavlink {

template <class Msg>
constexpr MessageInfo messageInfo() noexcept {
  static_assert(Msg::kPayloadLen <= kMaxPayloadLen);
  return MessageInfo{Msg::kMsgId, Msg::kCrcExtra, static_cast<std::uint8_t>(Msg::kPayloadLen),
                     Msg::kName};
}

inline constexpr std::array<MessageInfo, 9> kKnownMessages{
    messageInfo<Heartbeat>(),        messageInfo<SysStatus>(),
    messageInfo<Attitude>(),         messageInfo<LocalPositionNed>(),
    messageInfo<CommandLong>(),      messageInfo<CommandAck>(),
    messageInfo<SetPositionTargetLocalNed>(), messageInfo<StatusText>(),
    messageInfo<Odometry>(),
};

// nullptr for a msgid this codec does not know.
constexpr const MessageInfo* findKnownMessage(std::uint32_t msgid) noexcept {
  for (const MessageInfo& info : kKnownMessages) {
    if (info.msgid == msgid) return &info;
  }
  return nullptr;
}

}  // namespace topex::mavlink
