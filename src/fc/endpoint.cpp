#include "topex/fc/endpoint.hpp"

#include <charconv>

namespace topex::fc {

namespace {

// Built with append: GCC 12 reports a false -Wrestrict on chained operator+ with literals.
[[noreturn]] void fail(std::string_view what, std::string_view text, std::string_view why) {
  std::string msg;
  msg.append(what).append(" '").append(text).append("': ").append(why);
  throw EndpointError(msg);
}

}  // namespace

Endpoint parseEndpoint(std::string_view text, bool allow_port_zero) {
  constexpr std::string_view kNoV6 = "IPv6 is not supported, use an IPv4 HOST:PORT";
  if (!text.empty() && text.front() == '[') fail("bad address", text, kNoV6);
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    fail("bad address", text, "expected HOST:PORT, e.g. 127.0.0.1:14540");
  }
  const std::string_view host = text.substr(0, colon);
  const std::string_view port_text = text.substr(colon + 1);
  if (host.empty()) fail("bad address", text, "empty host (use 0.0.0.0 for any)");
  if (host.find(':') != std::string_view::npos) fail("bad address", text, kNoV6);
  unsigned long port = 0;
  const char* const first = port_text.data();
  const char* const last = first + port_text.size();
  const auto [end, ec] = std::from_chars(first, last, port);
  if (port_text.empty() || ec != std::errc{} || end != last) {
    fail("bad port in", text, "the port is not a number");
  }
  if (port > 65535 || (port == 0 && !allow_port_zero)) {
    fail("bad port in", text, allow_port_zero ? "must be 0..65535" : "must be 1..65535");
  }
  return Endpoint{host == "*" ? std::string("0.0.0.0") : std::string(host),
                  static_cast<std::uint16_t>(port)};
}

}  // namespace topex::fc
