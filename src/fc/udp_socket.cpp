#include "topex/fc/udp_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace topex::fc {

namespace {

sockaddr_in toSockaddr(const Ipv4Address& a) noexcept {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(a.ip);
  sa.sin_port = htons(a.port);
  return sa;
}

Ipv4Address fromSockaddr(const sockaddr_in& sa) noexcept {
  return Ipv4Address{ntohl(sa.sin_addr.s_addr), ntohs(sa.sin_port)};
}

}  // namespace

std::string Ipv4Address::toString() const {
  return std::to_string((ip >> 24) & 0xFF) + "." + std::to_string((ip >> 16) & 0xFF) + "." +
         std::to_string((ip >> 8) & 0xFF) + "." + std::to_string(ip & 0xFF) + ":" +
         std::to_string(port);
}

std::string errorText(int error) {
  char buf[256];
  // GNU strerror_r returns the message, which may or may not be in buf.
  const char* text = strerror_r(error, buf, sizeof(buf));
  return std::string(text) + " (errno " + std::to_string(error) + ")";
}

Ipv4Address resolve(const Endpoint& endpoint) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(endpoint.host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) {
    throw UdpError("cannot resolve '" + endpoint.host + "' (for port " +
                   std::to_string(endpoint.port) + ") to an IPv4 address: " + gai_strerror(rc));
  }
  sockaddr_in sa{};
  std::memcpy(&sa, found->ai_addr, sizeof(sa));
  ::freeaddrinfo(found);
  return Ipv4Address{ntohl(sa.sin_addr.s_addr), endpoint.port};
}

Ipv4Address resolve(std::string_view host_port, bool allow_port_zero) {
  return resolve(parseEndpoint(host_port, allow_port_zero));
}

UdpSocket::UdpSocket(const Ipv4Address& local) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    throw UdpError("cannot create a UDP socket for " + local.toString() + ": " + errorText(errno));
  }
  const sockaddr_in sa = toSockaddr(local);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw UdpError("cannot bind UDP " + local.toString() + ": " + errorText(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw UdpError("cannot read the bound address of UDP " + local.toString() + ": " +
                   errorText(err));
  }
  local_ = fromSockaddr(bound);
}

UdpSocket::UdpSocket(std::string_view local_host_port)
    : UdpSocket(resolve(local_host_port, /*allow_port_zero=*/true)) {}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), local_(other.local_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    local_ = other.local_;
  }
  return *this;
}

SendResult UdpSocket::sendTo(std::span<const std::uint8_t> bytes, const Ipv4Address& to) noexcept {
  const sockaddr_in sa = toSockaddr(to);
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&sa), sizeof(sa));
  if (n >= 0) return SendResult{IoStatus::kOk, static_cast<std::size_t>(n), 0};
  const int err = errno;
  if (err == EAGAIN || err == EWOULDBLOCK) return SendResult{IoStatus::kWouldBlock, 0, err};
  return SendResult{IoStatus::kError, 0, err};
}

RecvResult UdpSocket::tryRecv(std::span<std::uint8_t> buffer) noexcept {
  sockaddr_in sa{};
  socklen_t len = sizeof(sa);
  // MSG_TRUNC makes Linux return the datagram's real length, so truncation is visible.
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&sa), &len);
  RecvResult r;
  if (n < 0) {
    const int err = errno;
    r.status = (err == EAGAIN || err == EWOULDBLOCK) ? IoStatus::kWouldBlock : IoStatus::kError;
    r.error = err;
    return r;
  }
  r.status = IoStatus::kOk;
  r.truncated = static_cast<std::size_t>(n) > buffer.size();
  r.size = r.truncated ? buffer.size() : static_cast<std::size_t>(n);
  r.from = fromSockaddr(sa);
  return r;
}

}  // namespace topex::fc
