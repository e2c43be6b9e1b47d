#pragma once
// "HOST:PORT" text from configs and the command line, parsed once at setup with errors that say
// what was wrong.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace topex::fc {

struct Endpoint {
  std::string host;  // dotted IPv4, a host name, or "0.0.0.0" / "*" for any local address
  std::uint16_t port = 0;
};

// A malformed "HOST:PORT"; what() quotes the text and says why.
class EndpointError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Parses "HOST:PORT". Port 0 (let the system choose) is accepted only with allow_port_zero,
// which makes sense for a local bind, never for a destination. IPv6 ("[::1]:14540") is refused
// with a clear message: MAVLink links here are IPv4.
Endpoint parseEndpoint(std::string_view text, bool allow_port_zero = false);

}  // namespace topex::fc
