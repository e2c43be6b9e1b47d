#pragma once
// Little-endian field access into payload buffers. Callers give fixed offsets from the wire
// layout; memcpy keeps it free of alignment and aliasing traps.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace topex::mavlink {

// Fields are copied as they lie in memory, which is the wire order only on little-endian targets.
static_assert(std::endian::native == std::endian::little, "big-endian targets need byte swaps");

template <class T>
void putLe(std::uint8_t* dst, std::size_t offset, T value) noexcept {
  static_assert(std::is_arithmetic_v<T>);
  std::memcpy(dst + offset, &value, sizeof(T));
}

template <class T>
T getLe(const std::uint8_t* src, std::size_t offset) noexcept {
  static_assert(std::is_arithmetic_v<T>);
  T value;
  std::memcpy(&value, src + offset, sizeof(T));
  return value;
}

}  // namespace topex::mavlink
