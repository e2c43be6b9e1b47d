#pragma once
// CRC-16/MCRF4XX, the "X.25" checksum every MAVLink frame carries (init 0xFFFF, reflected 0x1021,
// no final XOR). Check value: crc16("123456789") == 0x6F91.

#include <cstdint>
#include <span>

namespace topex::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

// One byte into the accumulator, exactly the C reference's crc_accumulate.
constexpr std::uint16_t crcAccumulate(std::uint16_t crc, std::uint8_t byte) noexcept {
  auto t = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  t = static_cast<std::uint8_t>(t ^ (t << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
}

constexpr std::uint16_t crcAccumulate(std::uint16_t crc,
                                      std::span<const std::uint8_t> bytes) noexcept {
  for (std::uint8_t b : bytes) crc = crcAccumulate(crc, b);
  return crc;
}

constexpr std::uint16_t crc16(std::span<const std::uint8_t> bytes) noexcept {
  return crcAccumulate(kCrcInit, bytes);
}

}  // namespace topex::mavlink
