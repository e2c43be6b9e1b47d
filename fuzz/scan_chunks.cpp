// libFuzzer target: registered-scan datagrams through decodeScanChunk, and a datagram stream
// through ScanReassembler. The whole input is first decoded as one datagram; then it is read as
//   byte 0: reassembler limits (slots, points, chunks, timeout, restart window; see params())
//   records: tag byte, then by tag % 4
//     0, 1 datagram: u16 length (LE), u16 milliseconds to advance the receive clock, the bytes;
//                    with tag bit 0x80 the CRC is rewritten first, so mutations reach past it
//     2    expire:   u16 milliseconds to advance the clock
//     3    the same datagram again (a duplicate), or nothing before the first
// Beyond the sanitizers it checks the reassembler's promises: every datagram is accepted or
// rejected under exactly one reason, a completed scan is finite and within the point limit, and
// never more scans are in flight than slots.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <span>
#include <vector>

#include "topex/sensors/scan_protocol.hpp"
#include "topex/sensors/scan_reassembler.hpp"

namespace sen = topex::sensors;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

std::uint16_t u16(std::span<const std::uint8_t> bytes, std::size_t& at) {
  std::uint16_t v = 0;
  for (int k = 0; k < 2; ++k, ++at) {
    if (at < bytes.size()) v = static_cast<std::uint16_t>(v | (bytes[at] << (8 * k)));
  }
  return v;
}

// The CRC as the sender computes it: over the datagram with its own four bytes zero.
void rewriteCrc(std::vector<std::uint8_t>& d) {
  if (d.size() < sen::kScanHeaderSize) return;
  std::fill_n(d.begin() + sen::kScanCrcOffset, 4, std::uint8_t{0});
  const std::uint32_t crc = sen::crc32(d);
  for (int k = 0; k < 4; ++k) d[sen::kScanCrcOffset + k] = static_cast<std::uint8_t>(crc >> (8 * k));
}

sen::ScanReassemblerParams params(std::uint8_t b) {
  sen::ScanReassemblerParams p;
  constexpr std::size_t kSlots[4] = {4, 1, 2, 0};
  // Smaller than the defaults (65,536 points, 1,024 chunks): the slots are filled at
  // construction, once per input, and the seeds' scans hold at most 1,100 points.
  constexpr std::size_t kPoints[4] = {4096, 300, 119, 0};
  constexpr std::size_t kChunks[4] = {64, 8, 2, 0};
  p.max_scans_in_flight = kSlots[b & 3];
  p.max_points_per_scan = kPoints[(b >> 2) & 3];
  p.max_chunks_per_scan = kChunks[(b >> 4) & 3];
  if ((b & 0x40) != 0) p.timeout_s = 0.01;
  if ((b & 0x80) != 0) p.restart_window = 2;
  return p;
}

void checkScan(const topex::Scan& scan, const sen::ScanReassemblerParams& p) {
  require(scan.points.size() <= p.max_points_per_scan);
  require(std::isfinite(scan.stamp) && scan.origin.allFinite());
  for (const Eigen::Vector3d& q : scan.points) require(q.allFinite());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  if (const auto chunk = sen::decodeScanChunk(bytes)) {
    require(chunk->header.point_count <= sen::kScanMaxPointsPerChunk);
    require(chunk->header.chunk_index < chunk->header.chunk_count);
    require(chunk->points.size() == chunk->header.point_count * sen::kScanPointSize);
    require(std::isfinite(chunk->header.stamp) && chunk->header.origin.allFinite());
  }
  if (size == 0) return 0;

  const sen::ScanReassemblerParams p = params(bytes[0]);
  sen::ScanReassembler reassembler(p);
  topex::Scan scan;
  std::vector<std::uint8_t> last;
  bool have_last = false;
  double now_s = 0.0;
  std::uint64_t datagrams = 0;
  std::uint64_t completed = 0;
  std::size_t at = 1;
  const auto feed = [&](const std::vector<std::uint8_t>& d) {
    ++datagrams;
    const sen::ReassemblyResult r = reassembler.addDatagram(d, now_s, scan);
    require(!(r.reject && r.completed));
    if (r.completed) {
      ++completed;
      checkScan(scan, p);
    }
  };
  while (at < size) {
    const std::uint8_t tag = bytes[at++];
    switch (tag % 4) {
      case 0:
      case 1: {
        const std::size_t length = u16(bytes, at);
        now_s += u16(bytes, at) * 1e-3;
        const std::size_t n = std::min(length, size - std::min(at, size));
        last.assign(bytes.begin() + static_cast<std::ptrdiff_t>(std::min(at, size)),
                    bytes.begin() + static_cast<std::ptrdiff_t>(std::min(at, size) + n));
        at += n;
        if ((tag & 0x80) != 0) rewriteCrc(last);
        have_last = true;
        feed(last);
        break;
      }
      case 2:
        now_s += u16(bytes, at) * 1e-3;
        reassembler.expire(now_s);
        break;
      case 3:
        if (have_last) feed(last);
        break;
    }
    require(reassembler.inFlight() <= std::max<std::size_t>(1, p.max_scans_in_flight));
  }
  const sen::ScanReassemblerStats& s = reassembler.stats();
  const std::uint64_t rejected = std::accumulate(s.rejected.begin(), s.rejected.end(), std::uint64_t{0});
  require(s.datagrams == datagrams && s.scans_completed == completed);
  require(s.chunks_accepted + rejected == datagrams);
  return 0;
}
