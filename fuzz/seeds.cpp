// Writes the seed corpora of the sensor and world-file targets: real-shaped inputs built with
// the encoders (encodeVlp16, encodeScan) and small world files of every format the loader
// reads. The files are committed; re-run after a format change:
//   build-fuzz/fuzz_seed_writer fuzz/corpus
// Regression seeds (regression_*) are not written here; they are inputs a fuzzer found.

#include <octomap/OcTree.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "topex/sensors/scan_protocol.hpp"
#include "topex/sensors/vlp16_packet.hpp"

namespace fs = std::filesystem;
namespace sen = topex::sensors;
using Bytes = std::vector<std::uint8_t>;

namespace {

fs::path g_root;

void save(const std::string& target, const std::string& name, const Bytes& bytes) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
void save(const std::string& target, const std::string& name, const std::string& text) {
  save(target, name, Bytes(text.begin(), text.end()));
}

template <class T>
void put(Bytes& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

// ---- VLP-16 record streams (the record format is in vlp16.cpp) ----

// A room-like return pattern: laser l at ~ (4 + 0.3 l) m, every 7th firing without a return.
sen::Vlp16Firings firings(std::uint32_t t_us, double azimuth_deg, double step_deg,
                          sen::Vlp16ReturnMode mode) {
  sen::Vlp16Firings f;
  f.timestamp_us = t_us;
  f.mode = mode;
  const bool dual = mode == sen::Vlp16ReturnMode::kDual;
  for (std::size_t b = 0; b < sen::kVlp16Blocks; ++b) {
    const std::size_t step = dual ? b / 2 : b;
    f.blocks[b].azimuth_deg = std::fmod(azimuth_deg + static_cast<double>(step) * step_deg, 360.0);
    for (std::size_t c = 0; c < sen::kVlp16ReturnsPerBlock; ++c) {
      const std::size_t laser = c % sen::kVlp16Lasers;
      const bool none = (b * 32 + c) % 7 == 3;
      const double echo = dual && b % 2 == 1 && c % 3 == 0 ? 0.8 : 0.0;  // a nearer strongest echo
      f.blocks[b].returns[c] = {none ? 0.0 : 4.0 + 0.3 * static_cast<double>(laser) - echo,
                                static_cast<std::uint8_t>(20 + laser * 5)};
    }
  }
  return f;
}

void packetRecord(Bytes& out, const sen::Vlp16Firings& f) {
  sen::Vlp16Buffer packet;
  sen::encodeVlp16(f, packet);
  out.push_back(0);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(packet.size()));
  out.insert(out.end(), packet.begin(), packet.end());
}

void poseRecord(Bytes& out, double stamp_s, double x) {
  out.push_back(1);
  put<double>(out, stamp_s);
  put<float>(out, static_cast<float>(x));
  put<float>(out, 0.5f);
  put<float>(out, 1.2f);
  const float yaw = static_cast<float>(0.1 * x);
  put<float>(out, std::cos(yaw / 2));
  put<float>(out, 0.0f);
  put<float>(out, 0.0f);
  put<float>(out, std::sin(yaw / 2));
}

// `packets` packets from `t0_s` (sensor clock; the packets carry it modulo one hour) at `rpm`,
// poses every 10 ms around them, a takeScan after every packet.
void rotationStream(Bytes& out, double t0_s, int packets, double rpm, sen::Vlp16ReturnMode mode,
                    double azimuth0 = 350.0) {
  const bool dual = mode == sen::Vlp16ReturnMode::kDual;
  const double packet_s = (dual ? 6 : 12) * 2 * sen::kVlp16FiringPeriodUs * 1e-6;
  const double block_step = rpm / 60.0 * 360.0 * 2 * sen::kVlp16FiringPeriodUs * 1e-6;
  double next_pose = std::floor(t0_s * 100.0) / 100.0 - 0.02;
  for (int i = 0; i < packets; ++i) {
    const double t = t0_s + i * packet_s;
    while (next_pose <= t + 0.02) {
      poseRecord(out, next_pose, next_pose * 0.5);
      next_pose += 0.01;
    }
    const auto us = static_cast<std::uint64_t>(std::llround(t * 1e6)) % sen::kMicrosPerHour;
    packetRecord(out, firings(static_cast<std::uint32_t>(us),
                              azimuth0 + i * block_step * (dual ? 6 : 12), block_step, mode));
    out.push_back(2);
  }
}

void vlp16Seeds() {
  const std::string t = "fuzz_vlp16";
  {  // one bare packet: the whole-input decode path
    sen::Vlp16Buffer packet;
    sen::encodeVlp16(firings(1'234'567, 12.5, 0.4, sen::Vlp16ReturnMode::kStrongest), packet);
    save(t, "00_single_packet_strongest", Bytes(packet.begin(), packet.end()));
    sen::encodeVlp16(firings(2'000'000, 200.0, 0.4, sen::Vlp16ReturnMode::kDual), packet);
    save(t, "01_single_packet_dual", Bytes(packet.begin(), packet.end()));
  }
  {  // a full rotation and a bit at 1200 rpm, the fastest setting: 38 packets per turn
    Bytes s{0x00};
    rotationStream(s, 10.0, 42, 1200, sen::Vlp16ReturnMode::kStrongest);
    save(t, "10_full_rotation_1200rpm", s);
  }
  {  // dual returns: half the azimuth per packet (spun faster than the sensor can, to stay short)
    Bytes s{0x00};
    rotationStream(s, 20.0, 34, 3000, sen::Vlp16ReturnMode::kDual, 340.0);
    save(t, "11_dual_mode_wrap", s);
  }
  {  // the hour wrap: timestamps pass 3,600,000,000 µs back to 0 during a rotation
    Bytes s{0x00};
    rotationStream(s, 3599.99, 34, 3000, sen::Vlp16ReturnMode::kLast, 300.0);
    save(t, "12_hour_wrap", s);
  }
  {  // a time reset and a gap: the clock jumps back 2 s, then forward 1 s
    Bytes s{0x01};  // small capacity: points over capacity as well
    rotationStream(s, 100.0, 8, 1200, sen::Vlp16ReturnMode::kStrongest, 355.0);
    rotationStream(s, 98.0, 8, 1200, sen::Vlp16ReturnMode::kStrongest, 355.0);
    rotationStream(s, 99.5, 8, 1200, sen::Vlp16ReturnMode::kStrongest, 355.0);
    save(t, "13_time_reset_and_gap", s);
  }
  {  // no de-skew, 2-pose history, a pose query
    Bytes s{0x18};
    rotationStream(s, 50.0, 24, 3000, sen::Vlp16ReturnMode::kStrongest, 300.0);
    s.push_back(3);
    put<double>(s, 50.005);
    save(t, "14_no_deskew_short_history", s);
  }
}

// ---- registered-scan datagram streams (the record format is in scan_chunks.cpp) ----

topex::Scan roomScan(double stamp, std::size_t n, std::uint32_t salt) {
  topex::Scan scan;
  scan.stamp = stamp;
  scan.origin = {1.0, 2.0, 1.5};
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.01 * static_cast<double>(i + salt);
    scan.points.emplace_back(1.0 + 4.0 * std::cos(a), 2.0 + 3.0 * std::sin(a),
                             0.2 * static_cast<double>(i % 12));
  }
  return scan;
}

std::vector<Bytes> datagrams(const topex::Scan& scan, std::uint32_t sequence) {
  std::vector<Bytes> out;
  sen::encodeScan(scan, sequence, [&](std::span<const std::uint8_t> d) {
    out.emplace_back(d.begin(), d.end());
  });
  return out;
}

void datagramRecord(Bytes& out, const Bytes& d, std::uint16_t advance_ms) {
  out.push_back(0);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(d.size()));
  put<std::uint16_t>(out, advance_ms);
  out.insert(out.end(), d.begin(), d.end());
}

void scanSeeds() {
  const std::string t = "fuzz_scan_chunks";
  save(t, "00_single_datagram", datagrams(roomScan(5.0, 40, 0), 7).front());
  save(t, "01_empty_scan_datagram", datagrams(roomScan(5.1, 0, 0), 8).front());
  {  // three scans in order, 3 chunks each, 100 ms apart
    Bytes s{0x00};
    for (std::uint32_t seq = 1; seq <= 3; ++seq) {
      for (const Bytes& d : datagrams(roomScan(seq * 0.1, 300, seq), seq)) datagramRecord(s, d, 1);
      s.push_back(2);
      put<std::uint16_t>(s, 100);
    }
    save(t, "10_in_order", s);
  }
  {  // reordered and duplicated: chunks 2, 0, 0 (again), 1; then a stale chunk of scan 1
    Bytes s{0x00};
    const auto a = datagrams(roomScan(0.1, 300, 1), 1);
    const auto b = datagrams(roomScan(0.2, 300, 2), 2);
    datagramRecord(s, b[2], 1);
    datagramRecord(s, a[0], 1);
    datagramRecord(s, b[0], 1);
    s.push_back(3);  // b[0] again
    datagramRecord(s, a[1], 1);
    datagramRecord(s, b[1], 1);  // completes scan 2; scan 1 is lost
    datagramRecord(s, a[2], 1);  // stale
    save(t, "11_reordered_duplicated", s);
  }
  {  // a lost chunk and a timeout, interleaved scans, then the sender restarts at sequence 0
    Bytes s{0x00};
    const auto a = datagrams(roomScan(1.1, 500, 3), 5001);  // chunk 2 lost: it times out
    const auto b = datagrams(roomScan(1.0, 250, 4), 5000);
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (i != 2) datagramRecord(s, a[i], 2);
      if (i < b.size()) datagramRecord(s, b[i], 2);
    }
    s.push_back(2);
    put<std::uint16_t>(s, 600);  // scan 5000 times out
    for (const Bytes& d : datagrams(roomScan(0.0, 130, 5), 0)) datagramRecord(s, d, 1);
    save(t, "12_lost_timeout_restart", s);
  }
  {  // small limits: a scan over the point limit, one over the chunk limit, NaN points
    Bytes s{0x15};  // 2 slots, 300 points, 8 chunks
    for (const Bytes& d : datagrams(roomScan(2.0, 400, 6), 10)) datagramRecord(s, d, 1);
    for (const Bytes& d : datagrams(roomScan(2.1, 1100, 7), 11)) datagramRecord(s, d, 1);
    topex::Scan nan_scan = roomScan(2.2, 50, 8);
    nan_scan.points[3].x() = std::numeric_limits<double>::quiet_NaN();
    nan_scan.points[9].z() = std::numeric_limits<double>::infinity();
    for (const Bytes& d : datagrams(nan_scan, 12)) datagramRecord(s, d, 1);
    save(t, "13_limits_and_non_finite", s);
  }
}

// ---- world files ----

struct Box {
  double lo[3], hi[3];
};
const Box kRoom{{0, 0, 0}, {4, 3, 2.4}};

std::vector<std::array<double, 3>> corners(const Box& b) {
  std::vector<std::array<double, 3>> v;
  for (int i = 0; i < 8; ++i) {
    v.push_back({(i & 1) ? b.hi[0] : b.lo[0], (i & 2) ? b.hi[1] : b.lo[1], (i & 4) ? b.hi[2] : b.lo[2]});
  }
  return v;
}
constexpr int kQuads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                              {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
std::vector<std::array<int, 3>> triangles() {
  std::vector<std::array<int, 3>> t;
  for (const auto& q : kQuads) {
    t.push_back({q[0], q[1], q[2]});
    t.push_back({q[0], q[2], q[3]});
  }
  return t;
}

std::string objRoom() {
  std::ostringstream s;
  s << "# a 4 x 3 x 2.4 m room\no room\n";
  for (const auto& c : corners(kRoom)) s << "v " << c[0] << ' ' << c[1] << ' ' << c[2] << '\n';
  for (const auto& t : triangles()) s << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  return s.str();
}

std::string plyRoomAscii() {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
       "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& c : corners(kRoom)) s << c[0] << ' ' << c[1] << ' ' << c[2] << '\n';
  for (const auto& t : triangles()) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  return s.str();
}

Bytes plyCloudBinary() {  // vertices only: a point cloud through the mesh path
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 64\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  Bytes b(header.begin(), header.end());
  for (int i = 0; i < 64; ++i) {
    const double a = i * 0.098;
    put<float>(b, static_cast<float>(2.0 + 2.0 * std::cos(a)));
    put<float>(b, static_cast<float>(1.5 + 1.5 * std::sin(a)));
    put<float>(b, static_cast<float>((i % 4) * 0.8));
  }
  return b;
}

std::string stlRoomAscii() {
  std::ostringstream s;
  const auto v = corners(kRoom);
  s << "solid room\n";
  for (const auto& t : triangles()) {
    s << " facet normal 0 0 0\n  outer loop\n";
    for (int k : t) s << "   vertex " << v[k][0] << ' ' << v[k][1] << ' ' << v[k][2] << '\n';
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid room\n";
  return s.str();
}

Bytes stlRoomBinary() {
  Bytes b(80, ' ');
  const auto v = corners(kRoom);
  const auto tris = triangles();
  put<std::uint32_t>(b, static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put<float>(b, 0.0f);
    for (int k : t)
      for (int a = 0; a < 3; ++a) put<float>(b, static_cast<float>(v[k][a]));
    put<std::uint16_t>(b, 0);
  }
  return b;
}

std::string daeRoom() {
  std::ostringstream pos, idx;
  for (const auto& c : corners(kRoom)) pos << c[0] << ' ' << c[1] << ' ' << c[2] << ' ';
  for (const auto& t : triangles()) idx << t[0] << ' ' << t[1] << ' ' << t[2] << ' ';
  std::ostringstream s;
  s << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="room-mesh" name="room">
      <mesh>
        <source id="room-pos">
          <float_array id="room-pos-array" count="24">)" << pos.str() << R"(</float_array>
          <technique_common>
            <accessor source="#room-pos-array" count="8" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="room-vtx"><input semantic="POSITION" source="#room-pos"/></vertices>
        <triangles count="12">
          <input semantic="VERTEX" source="#room-vtx" offset="0"/>
          <p>)" << idx.str() << R"(</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="room-node" name="room">
        <matrix>1 0 0 0.5 0 1 0 0 0 0 1 0 0 0 0 1</matrix>
        <instance_geometry url="#room-mesh"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  return s.str();
}

std::vector<std::array<float, 3>> wallPoints(double step) {
  std::vector<std::array<float, 3>> p;
  for (double x = 0; x <= 4 + 1e-9; x += step)
    for (double y = 0; y <= 3 + 1e-9; y += step)
      for (double z = 0; z <= 2.4 + 1e-9; z += step) {
        const bool wall = x < 1e-9 || x > 4 - 1e-9 || y < 1e-9 || y > 3 - 1e-9 || z < 1e-9 ||
                          z > 2.4 - 1e-9;
        if (wall) p.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
      }
  return p;
}

std::string pcdHeader(std::size_t n, const std::string& data, const std::string& fields = "x y z",
                      const std::string& size = "4 4 4", const std::string& type = "F F F",
                      const std::string& count = "1 1 1") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

void worldSeeds() {
  save("fuzz_world_mesh", "00_room.obj", objRoom());
  save("fuzz_world_mesh", "01_room_ascii.ply", plyRoomAscii());
  save("fuzz_world_mesh", "02_cloud_binary.ply", plyCloudBinary());
  save("fuzz_world_mesh", "03_room_ascii.stl", stlRoomAscii());
  save("fuzz_world_mesh", "04_room_binary.stl", stlRoomBinary());
  save("fuzz_world_mesh", "05_room.dae", daeRoom());
  {  // two named objects, one a line and a point: the degenerate faces
    std::string s = objRoom();
    s += "o props\nv 1 1 1\nv 2 1 1\nv 1.5 1.5 1\nl 9 10\np 11\n";
    save("fuzz_world_mesh", "06_room_with_line_and_point.obj", s);
  }

  const auto walls = wallPoints(0.25);
  {
    std::string s = pcdHeader(walls.size(), "ascii");
    for (const auto& p : walls) s += std::to_string(p[0]) + ' ' + std::to_string(p[1]) + ' ' + std::to_string(p[2]) + '\n';
    save("fuzz_world_pcd", "00_room_ascii.pcd", s);
  }
  {
    const std::string h = pcdHeader(walls.size(), "binary");
    Bytes b(h.begin(), h.end());
    for (const auto& p : walls)
      for (float v : p) put<float>(b, v);
    save("fuzz_world_pcd", "01_room_binary.pcd", b);
  }
  {  // x y z plus intensity, a NaN point
    std::string s = pcdHeader(5, "ascii", "x y z intensity", "4 4 4 4", "F F F F", "1 1 1 1");
    s += "0 0 0 1\n4 3 2.4 1\nnan nan nan 0\n2 0 1 5\n0 3 1 7\n";
    save("fuzz_world_pcd", "02_intensity_and_nan.pcd", s);
  }

  {  // the same room as an OctoMap: free inside, occupied walls, the rest unknown
    octomap::OcTree tree(0.2);
    for (double x = 0.1; x < 3; x += 0.2)
      for (double y = 0.1; y < 3; y += 0.2)
        for (double z = 0.1; z < 2; z += 0.2) tree.updateNode(x, y, z, false);
    for (double y = 0.1; y < 3; y += 0.2)
      for (double z = 0.1; z < 2; z += 0.2) {
        tree.updateNode(-0.1, y, z, true);
        tree.updateNode(3.1, y, z, true);
      }
    std::ostringstream s;
    tree.writeBinary(s);
    save("fuzz_world_octomap", "00_room.bt", s.str());
    octomap::OcTree small(0.5);
    small.updateNode(0.25, 0.25, 0.25, false);
    small.updateNode(1.25, 0.25, 0.25, true);
    std::ostringstream t;
    small.writeBinary(t);
    save("fuzz_world_octomap", "01_two_leaves.bt", t.str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (fuzz/corpus)\n", argv[0]);
    return 2;
  }
  g_root = argv[1];
  vlp16Seeds();
  scanSeeds();
  worldSeeds();
  return 0;
}
