#pragma once
// Walks a UDP datagram that may hold several MAVLink frames, decodes the good ones and counts
// every bad one by reason. Never throws on bad input and never reads outside the datagram.
//
// Resync policy: UDP delivers a datagram whole or not at all, so frame boundaries inside it are
// trusted. A frame that fails its check (bad CRC, unknown msgid, unknown incompat flags, v1) is
// skipped by its declared length; bytes that do not start with a magic byte are skipped up to
// the next one and counted once; a frame running past the end ends the walk.

#include "topex/mavlink/frame.hpp"
#include "topex/mavlink/message_table.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace topex::mavlink {

// The largest UDP payload over IPv4; anything longer did not come off a socket intact.
inline constexpr std::size_t kMaxDatagramLen = 65507;

// What a parser has seen since construction (or resetCounters()).
struct ParseCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t frames = 0;         // decoded, signed ones included
  std::uint64_t signed_frames = 0;  // decoded with a signature block (not verified)
  std::array<std::uint64_t, kRejectReasonCount> rejected{};

  std::uint64_t rejectedBy(RejectReason reason) const noexcept {
    return rejected[static_cast<std::size_t>(reason)];
  }
  std::uint64_t rejectedTotal() const noexcept {
    std::uint64_t total = 0;
    for (std::uint64_t n : rejected) total += n;
    return total;
  }
};

// One malformed stretch of a datagram: why, and where it started.
struct Rejection {
  RejectReason reason = RejectReason::kBadMagic;
  std::size_t offset = 0;
};

// Everything found in one datagram, for callers that prefer values to callbacks.
struct ParsedDatagram {
  std::vector<Frame> frames;
  std::vector<Rejection> rejections;
};

// Decodes datagrams into frames for one link; its only state is the counters.
class DatagramParser {
 public:
  using Lookup = const MessageInfo* (*)(std::uint32_t) noexcept;

  explicit DatagramParser(Lookup lookup = &findKnownMessage) noexcept : lookup_(lookup) {}

  // Calls on_frame(const Frame&) for each decoded frame and on_reject(const Rejection&) for
  // each rejected stretch, in datagram order. The Frame reference is valid only during the
  // call. Allocates nothing.
  template <class OnFrame, class OnReject>
  void parse(std::span<const std::uint8_t> datagram, OnFrame&& on_frame, OnReject&& on_reject) {
    ++counters_.datagrams;
    if (datagram.size() > kMaxDatagramLen) {
      reject(Rejection{RejectReason::kBadLength, 0}, on_reject);
      return;
    }
    if (datagram.empty()) {
      reject(Rejection{RejectReason::kTruncated, 0}, on_reject);
      return;
    }
    std::size_t offset = 0;
    while (offset < datagram.size()) {
      const DecodeResult r = decodeFrame(datagram.subspan(offset), scratch_, lookup_);
      if (r.reject) {
        reject(Rejection{*r.reject, offset}, on_reject);
      } else {
        ++counters_.frames;
        if (scratch_.signature) ++counters_.signed_frames;
        on_frame(static_cast<const Frame&>(scratch_));
      }
      offset += r.consumed > 0 ? r.consumed : datagram.size() - offset;
    }
  }

  // The same walk, collecting into vectors (allocates; for tests and tools).
  ParsedDatagram parse(std::span<const std::uint8_t> datagram) {
    ParsedDatagram out;
    parse(
        datagram, [&](const Frame& f) { out.frames.push_back(f); },
        [&](const Rejection& r) { out.rejections.push_back(r); });
    return out;
  }

  const ParseCounters& counters() const noexcept { return counters_; }
  void resetCounters() noexcept { counters_ = ParseCounters{}; }

 private:
  template <class OnReject>
  void reject(const Rejection& r, OnReject& on_reject) {
    ++counters_.rejected[static_cast<std::size_t>(r.reason)];
    on_reject(r);
  }

  Lookup lookup_;
  ParseCounters counters_;
  Frame scratch_;  // reused so the hot path does not build a 300-byte value per frame
};

}  // namespace topex::mavlink
