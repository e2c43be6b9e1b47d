// libFuzzer target: VLP-16 packets through decodeVlp16, and a record stream through
// Vlp16Assembler. The whole input is first decoded as one packet; then it is read as
//   byte 0: assembler parameters (capacity, pose history, de-skew, time offset; see params())
//   records: tag byte, then by tag % 4
//     0 packet:   u16 length (LE), that many bytes (fewer if the input ends), decoded and added
//     1 pose:     f64 stamp, 3 × f32 position, 4 × f32 quaternion (w x y z)
//     2 takeScan
//     3 poseAt:   f64 stamp
// so hour wraps, time resets, packet gaps, capacity overflow and the pose ring's wrap are all
// reachable. Beyond the sanitizers it checks the decoder's promises (points in range, never more
// than 384) and the assembler's (a scan is finite and within capacity, stats add up).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "topex/sensors/vlp16_assembler.hpp"
#include "topex/sensors/vlp16_packet.hpp"

namespace sen = topex::sensors;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

// Reads little-endian values off the front of the input; past the end everything reads zero.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool done() const { return at_ >= bytes_.size(); }
  std::uint8_t u8() { return at_ < bytes_.size() ? bytes_[at_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  template <class T>
  T raw() {
    std::uint8_t b[sizeof(T)]{};
    for (std::uint8_t& x : b) x = u8();
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    const std::size_t k = std::min(n, bytes_.size() - std::min(at_, bytes_.size()));
    const auto out = bytes_.subspan(std::min(at_, bytes_.size()), k);
    at_ += k;
    return out;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

void checkPacket(const sen::Vlp16Packet& p, const sen::Vlp16Params& params) {
  require(p.point_count <= sen::kVlp16MaxPoints);
  require(p.timestamp_us < sen::kMicrosPerHour);
  for (const std::uint16_t a : p.block_azimuth) require(a < sen::kVlp16AzimuthLimit);
  std::size_t last_block = 0;
  for (const sen::Vlp16Point& q : p.returns()) {
    require(q.xyz.allFinite());
    require(q.block < sen::kVlp16Blocks && q.laser < sen::kVlp16Lasers);
    require(q.block >= last_block);  // firing order, which the assembler relies on
    last_block = q.block;
    require(q.azimuth_deg >= 0.0f && q.azimuth_deg < 360.0f);
    require(q.distance_m > 0.0f && q.distance_m <= params.max_range_m + 1e-3);
    require(q.time_offset_us >= 0.0f && q.time_offset_us < 1400.0f);
  }
}

sen::Vlp16AssemblerParams params(std::uint8_t b) {
  sen::Vlp16AssemblerParams p;
  // Not the default 60,000: a rotation of the seeds holds about 12,000, and the buffers are
  // filled at construction, once per input.
  constexpr std::size_t kCapacity[4] = {16000, 2000, 384, 0};
  constexpr std::size_t kHistory[4] = {512, 16, 2, 0};
  p.max_points_per_rotation = kCapacity[b & 3];
  p.pose_history_size = kHistory[(b >> 2) & 3];
  p.deskew = (b & 0x10) == 0;
  p.time_offset_s = (b & 0x20) != 0 ? 0.5 : 0.0;
  if ((b & 0x40) != 0) p.max_packet_gap_s = 0.0;
  if ((b & 0x80) != 0) p.sensor_to_body.translation() << 0.1, 0.0, -0.05;
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const sen::Vlp16Params decode_params;
  if (const auto whole = sen::decodeVlp16(bytes, decode_params)) checkPacket(*whole, decode_params);

  Reader in(bytes);
  const sen::Vlp16AssemblerParams ap = params(in.u8());
  sen::Vlp16Assembler assembler(ap);
  topex::Scan scan;
  std::uint64_t packets = 0;
  std::uint64_t scans = 0;
  while (!in.done()) {
    switch (in.u8() % 4) {
      case 0: {
        const auto packet_bytes = in.take(in.u16());
        const auto packet = sen::decodeVlp16(packet_bytes, decode_params);
        if (!packet) break;
        checkPacket(*packet, decode_params);
        assembler.addPacket(*packet);
        ++packets;
        break;
      }
      case 1: {
        sen::PoseSample pose;
        pose.stamp_s = in.raw<double>();
        for (int k = 0; k < 3; ++k) pose.position[k] = in.raw<float>();
        const float w = in.raw<float>(), x = in.raw<float>(), y = in.raw<float>(),
                    z = in.raw<float>();
        pose.orientation = Eigen::Quaterniond(w, x, y, z);
        assembler.addPose(pose);
        break;
      }
      case 2:
        if (assembler.takeScan(scan)) {
          ++scans;
          require(scan.points.size() <= ap.max_points_per_rotation);
          require(std::isfinite(scan.stamp) && scan.origin.allFinite());
          for (const Eigen::Vector3d& p : scan.points) require(p.allFinite());
        }
        break;
      case 3:
        if (const auto pose = assembler.poseAt(in.raw<double>())) {
          require(std::isfinite(pose->stamp_s) && pose->position.allFinite());
          require(std::abs(pose->orientation.norm() - 1.0) < 1e-6);
        }
        break;
    }
  }
  const sen::Vlp16AssemblerStats& s = assembler.stats();
  require(s.packets == packets && s.scans == scans);
  return 0;
}
