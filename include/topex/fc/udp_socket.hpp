#pragma once
// A thin non-blocking IPv4 UDP socket for the flight-controller link. Setup (resolve, bind)
// throws UdpError naming the address and the system's reason; the hot path (sendTo, tryRecv)
// never throws and reports through return codes.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "topex/fc/endpoint.hpp"

namespace topex::fc {

// An IPv4 address and port, both in host byte order.
struct Ipv4Address {
  std::uint32_t ip = 0;
  std::uint16_t port = 0;

  std::string toString() const;  // "a.b.c.d:port"
  bool operator==(const Ipv4Address&) const = default;
};

// A socket setup failure; what() names the address and carries the errno / resolver text.
class UdpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Resolves host (dotted IPv4 or a name, IPv4 only) at setup time; throws UdpError.
Ipv4Address resolve(const Endpoint& endpoint);
// parseEndpoint + resolve; throws EndpointError or UdpError.
Ipv4Address resolve(std::string_view host_port, bool allow_port_zero = false);

enum class IoStatus : std::uint8_t { kOk, kWouldBlock, kError };

struct SendResult {
  IoStatus status = IoStatus::kError;
  std::size_t size = 0;  // bytes sent
  int error = 0;         // errno when status is kError
};

struct RecvResult {
  IoStatus status = IoStatus::kWouldBlock;
  std::size_t size = 0;    // bytes placed in the buffer
  bool truncated = false;  // the datagram was longer than the buffer; the rest is lost
  Ipv4Address from;
  int error = 0;  // errno when status is kError
};

// The system's text for an errno value, for log lines.
std::string errorText(int error);

// Owns one UDP socket descriptor; move-only.
class UdpSocket {
 public:
  // Binds a non-blocking socket to `local` (port 0: an ephemeral port). Throws UdpError.
  explicit UdpSocket(const Ipv4Address& local);
  // Same from "HOST:PORT" text (port 0 allowed). Throws EndpointError or UdpError.
  explicit UdpSocket(std::string_view local_host_port);
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // The bound address, with the port the system chose for port 0.
  const Ipv4Address& localAddress() const noexcept { return local_; }
  // For poll()/epoll in the caller's event loop.
  int fd() const noexcept { return fd_; }

  [[nodiscard]] SendResult sendTo(std::span<const std::uint8_t> bytes,
                                  const Ipv4Address& to) noexcept;
  // One datagram if one is waiting, else kWouldBlock at once.
  [[nodiscard]] RecvResult tryRecv(std::span<std::uint8_t> buffer) noexcept;

 private:
  int fd_ = -1;
  Ipv4Address local_;
};

}  // namespace topex::fc
