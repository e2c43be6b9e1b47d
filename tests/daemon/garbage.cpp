// Garbage for the flood tests: see garbage.hpp.

#include "garbage.hpp"

#include "e2e_util.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/sensors/scan_protocol.hpp"
#include "topex/sensors/vlp16_packet.hpp"

namespace topex::daemon::test {

namespace mav = topex::mavlink;
using Clock = std::chrono::steady_clock;

namespace {

void putLe32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Random bytes; mostly up to a little past an Ethernet MTU, sometimes a jumbo datagram longer
// than the sensor's receive buffer, sometimes empty.
Bytes randomDatagram(std::mt19937& rng) {
  const std::uint32_t pick = rng() % 100;
  const std::size_t n = pick < 2 ? 0 : pick < 4 ? 2049 + rng() % 7000 : rng() % 1601;
  Bytes b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  return b;
}

// A MAVLink 2 frame that looks right and is not: a bad checksum, a length past the datagram's
// end, an unknown msgid, unknown incompat flags, a MAVLink 1 frame, several bad frames in one
// datagram; and well-formed frames from a system that is not the autopilot (counted as foreign).
Bytes nearValidMavlink(std::mt19937& rng) {
  mav::Sender foreign(42, 1);
  mav::Sender autopilot(1, mav::kMavCompIdAutopilot1);
  mav::FrameBuffer f{};
  mav::Heartbeat hb{0, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 129, mav::kMavStateActive, 3};
  std::size_t n = autopilot.encode(hb, f);
  Bytes b(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n));
  switch (rng() % 7) {
    case 0: b[n - 1] ^= static_cast<std::uint8_t>(1 + rng() % 255); break;  // bad CRC
    case 1: b[1] = 255; break;                                               // runs past the end
    case 2: b[7] = 0xAB; b[8] = 0xCD; b[9] = 0x7E; break;                    // unknown msgid
    case 3: b[2] = static_cast<std::uint8_t>(0x02 << (rng() % 7)); break;    // incompat flags
    case 4: b[0] = mav::kMagicV1; break;                                     // MAVLink 1
    case 5: {  // three bad frames back to back
      b[n - 2] ^= 0x5A;
      const Bytes one = b;
      for (int i = 0; i < 2; ++i) b.insert(b.end(), one.begin(), one.end());
      break;
    }
    default: {  // well-formed, from sysid 42
      mav::LocalPositionNed p{1000, 100.0f, -50.0f, -3.0f, 0, 0, 0};
      n = rng() % 2 ? foreign.encode(hb, f) : foreign.encode(p, f);
      b.assign(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n));
      break;
    }
  }
  return b;
}

// A 1206-byte VLP-16 data packet with every block flag, azimuth, the timestamp and the factory
// bytes right but one; or one byte short or long.
Bytes nearValidVlp16(std::mt19937& rng) {
  namespace s = topex::sensors;
  Bytes b(s::kVlp16PacketSize);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  for (std::size_t k = 0; k < s::kVlp16Blocks; ++k) {
    const std::size_t at = k * s::kVlp16BlockSize;
    b[at] = s::kVlp16FlagByte0;
    b[at + 1] = s::kVlp16FlagByte1;
    const std::uint16_t az = static_cast<std::uint16_t>(rng() % s::kVlp16AzimuthLimit);
    b[at + 2] = static_cast<std::uint8_t>(az);
    b[at + 3] = static_cast<std::uint8_t>(az >> 8);
  }
  putLe32(b, s::kVlp16TimestampOffset, static_cast<std::uint32_t>(rng() % s::kMicrosPerHour));
  b[s::kVlp16ReturnModeOffset] = 0x37;
  b[s::kVlp16ProductIdOffset] = s::kVlp16ProductId;
  const std::size_t block = (rng() % s::kVlp16Blocks) * s::kVlp16BlockSize;
  switch (rng() % 7) {
    case 0: b[block + 1] = 0xEF; break;                                            // bad_block_flag
    case 1: b[block + 2] = 0xA0; b[block + 3] = 0x8C; break;                        // azimuth 36000
    case 2: putLe32(b, s::kVlp16TimestampOffset, s::kMicrosPerHour + rng() % 1000); break;
    case 3: b[s::kVlp16ReturnModeOffset] = 0x00; break;                             // old firmware
    case 4: b[s::kVlp16ProductIdOffset] = 0x28; break;                              // a VLP-32C
    case 5: b.pop_back(); break;                                                    // truncated
    default: b.push_back(0); break;                                                 // oversized
  }
  return b;
}

// A registered-scan chunk with its magic and version right and one thing wrong: the CRC, the
// version, the point count or the size; or a correct CRC over a header the receiver must refuse
// (flags, chunk index, a NaN stamp) — none of which may touch a scan in flight.
Bytes nearValidScan(std::mt19937& rng) {
  namespace s = topex::sensors;
  Scan scan;
  const std::size_t points = rng() % (s::kScanMaxPointsPerChunk + 1);
  for (std::size_t i = 0; i < points; ++i) {
    scan.points.emplace_back(static_cast<double>(rng() % 100), 1.0, 2.0);
  }
  scan.origin = Eigen::Vector3d(1, 2, 3);
  scan.stamp = 1.0;
  s::ScanDatagram d{};
  const std::size_t n = s::encodeScanChunk(scan, rng(), 0, d);
  Bytes b(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n));
  const auto recrc = [&b] {
    putLe32(b, s::kScanCrcOffset, 0);
    putLe32(b, s::kScanCrcOffset, s::crc32(b));
  };
  switch (rng() % 8) {
    case 0: b[s::kScanCrcOffset] ^= 0x01; break;
    case 1: b[4] = 2; break;                     // version
    case 2: b[14] = 120; b[15] = 0; break;       // 120 points in one chunk
    case 3: b.push_back(0); break;               // longer than its point count says
    case 4: b.resize(b.size() > 40 ? b.size() - 1 : 39); break;
    case 5: b[5] = 0x01; recrc(); break;         // undefined flag, CRC right
    case 6: b[12] = 0; b[13] = 0; recrc(); break;  // chunk_count 0, CRC right
    default: {                                   // NaN stamp, CRC right
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::memcpy(b.data() + 16, &nan, sizeof nan);
      recrc();
      break;
    }
  }
  return b;
}

int connectUnix(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool sendAll(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::send(fd, s.data() + done, s.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// Reads until `lines` newlines, end of stream or `timeout`; returns the lines read.
std::vector<std::string> readLines(int fd, std::size_t lines, std::chrono::milliseconds timeout) {
  std::vector<std::string> out;
  std::string buf;
  const auto deadline = Clock::now() + timeout;
  while (out.size() < lines && Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    char chunk[4096];
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n <= 0) break;
    buf.append(chunk, static_cast<std::size_t>(n));
    for (auto nl = buf.find('\n'); nl != std::string::npos; nl = buf.find('\n')) {
      out.push_back(buf.substr(0, nl));
      buf.erase(0, nl + 1);
    }
  }
  return out;
}

// One line the control socket must refuse: random bytes, JSON that is not a request, a request
// for a command that does not exist. Never empty or blank, never a newline inside.
std::string garbageLine(std::mt19937& rng) {
  static const char* const kJson[] = {
      "[1, 2, 3]", "null", "\"stop\"", "42", "{\"command\": 5}", "{\"command\": \"launch\"}",
      "{\"command\": \"status\", \"id\": {\"nested\": true}}", "{\"command\": [\"pause\"]}",
      "{\"id\": 3}", "{\"command\": \"stop\"", "{\"command\": \"\\u0000stop\"}"};
  if (rng() % 3 == 0) return kJson[rng() % std::size(kJson)];
  std::string s(1 + rng() % 300, 'x');
  for (auto& c : s) {
    do {
      c = static_cast<char>(rng());
    } while (c == '\n');
  }
  if (s[0] == ' ' || s[0] == '\t' || s[0] == '\r') s[0] = '#';
  if (s.back() == '\r') s.back() = '#';
  return s;
}

}  // namespace

// What a flood sends to one port: half random bytes, half near-valid datagrams of its protocol.
std::vector<Bytes> garbagePool(Port port, std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Bytes> pool;
  pool.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 2 == 0) {
      pool.push_back(randomDatagram(rng));
    } else if (port == Port::kMavlink) {
      pool.push_back(nearValidMavlink(rng));
    } else if (port == Port::kVlp16) {
      pool.push_back(nearValidVlp16(rng));
    } else {
      pool.push_back(nearValidScan(rng));
    }
  }
  return pool;
}

void Flooder::run(int port, double rate, std::uint64_t limit, std::chrono::milliseconds duration) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  constexpr std::size_t kBatch = 64;
  std::array<mmsghdr, kBatch> msgs{};
  std::array<iovec, kBatch> iov{};
  const Clock::time_point begin = Clock::now();
  const Clock::time_point end = begin + duration;
  std::size_t next = 0;
  while (sent_ < limit && Clock::now() < end) {
    const std::size_t batch = std::min<std::uint64_t>(kBatch, limit - sent_);
    for (std::size_t i = 0; i < batch; ++i) {
      Bytes& d = pool_[next++ % pool_.size()];
      iov[i] = iovec{d.data(), d.size()};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_name = &to;
      msgs[i].msg_hdr.msg_namelen = sizeof to;
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int n = ::sendmmsg(fd, msgs.data(), static_cast<unsigned>(batch), 0);
    if (n > 0) sent_ += static_cast<std::uint64_t>(n);
    // Paced, so that the flood is the stated rate rather than whatever the core allows.
    const auto due = begin + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(static_cast<double>(sent_) / rate));
    if (due > Clock::now()) std::this_thread::sleep_until(due);
  }
  seconds_ = since(begin);
  ::close(fd);
}

ControlFlood floodControlSocket(const std::string& path, std::chrono::milliseconds duration,
                                std::uint32_t seed) {
  ControlFlood f;
  std::mt19937 rng(seed);
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    const int fd = connectUnix(path);
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    ++f.connections;
    std::string request;
    const std::size_t n = 10 + rng() % 30;
    for (std::size_t i = 0; i < n; ++i) request += garbageLine(rng) + "\n";
    const bool too_long = f.connections % 2 == 0;
    if (too_long) request += std::string(4097 + rng() % 20000, 'A') + (rng() % 2 ? "\n" : "");
    if (sendAll(fd, request)) {
      f.lines += n;
      f.long_lines += too_long ? 1 : 0;
      ::shutdown(fd, SHUT_WR);
      f.answers += readLines(fd, n + (too_long ? 1 : 0), std::chrono::seconds(3)).size();
    }
    ::close(fd);
  }
  return f;
}

// The daemon's `status` answer over the control socket, as a client would ask for it.
std::optional<nlohmann::json> ctlStatus(const std::string& path) {
  const int fd = connectUnix(path);
  if (fd < 0) return std::nullopt;
  std::optional<nlohmann::json> status;
  if (sendAll(fd, "{\"command\": \"status\", \"id\": 1}\n")) {
    const auto lines = readLines(fd, 1, std::chrono::seconds(5));
    if (!lines.empty()) {
      const auto j = nlohmann::json::parse(lines[0], nullptr, false);
      if (!j.is_discarded() && j.value("ok", false) && j.contains("status")) status = j["status"];
    }
  }
  ::close(fd);
  return status;
}

}  // namespace topex::daemon::test
