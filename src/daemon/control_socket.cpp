#include "topex/daemon/control_socket.hpp"

#include <fmt/format.h>

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace topex::daemon {

namespace {

using Json = nlohmann::json;

// Answers may echo what a client sent (its id, an unknown command's name): invalid UTF-8 is
// replaced rather than thrown on.
std::string dumpLine(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string errnoText(int e) { return std::strerror(e); }

sockaddr_un unixAddress(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);  // length checked by the callers
  return addr;
}

void checkPathLength(const std::string& path, const char* who) {
  if (path.empty()) throw std::invalid_argument(fmt::format("{}: empty socket path", who));
  if (path.size() >= sizeof(sockaddr_un::sun_path)) {
    throw std::invalid_argument(fmt::format("{}: socket path {} is longer than {} bytes", who, path,
                                            sizeof(sockaddr_un::sun_path) - 1));
  }
}

// 0: connected (someone listens), else the errno of connect().
int probe(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return errno;
  const sockaddr_un addr = unixAddress(path);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  const int e = rc == 0 ? 0 : errno;
  ::close(fd);
  return e;
}

Json vec(const std::optional<Eigen::Vector3d>& v) {
  if (!v) return nullptr;
  return Json::array({v->x(), v->y(), v->z()});
}

template <class T>
std::optional<T> optionalField(const Json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->template get<T>();
}

std::optional<Eigen::Vector3d> optionalVec(const Json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  if (!it->is_array() || it->size() != 3) {
    throw std::invalid_argument(fmt::format("status.{}: expected [x, y, z] or null", key));
  }
  return Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
}

}  // namespace

std::string defaultControlSocketPath(const char* xdg_runtime_dir) {
  if (xdg_runtime_dir != nullptr && xdg_runtime_dir[0] == '/') {
    return std::string(xdg_runtime_dir) + "/topexd.sock";
  }
  return "/run/topexd/control.sock";
}

std::string defaultControlSocketPath() {
  return defaultControlSocketPath(std::getenv("XDG_RUNTIME_DIR"));  // NOLINT(concurrency-mt-unsafe)
}

void validate(const ControlSocketParams& p) {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  if (p.max_clients == 0) fail("max_clients must be at least 1");
  if (p.max_request_bytes < 64) fail("max_request_bytes must be at least 64");
  if (p.max_reply_bytes < 1024) fail("max_reply_bytes must be at least 1024");
  if (!std::isfinite(p.idle_timeout_s) || p.idle_timeout_s <= 0.0) {
    fail("idle_timeout_s must be finite and > 0");
  }
}

bool peerAllowed(const PeerCredentials& peer, const AccessPolicy& policy) noexcept {
  if (peer.uid == 0 || peer.uid == policy.owner_uid) return true;
  if (!policy.group) return false;
  if (peer.gid == *policy.group) return true;
  return std::find(peer.groups.begin(), peer.groups.end(), *policy.group) != peer.groups.end();
}

// ---- Protocol ------------------------------------------------------------------------------

ParsedRequest parseRequest(std::string_view line) {
  ParsedRequest r;
  const Json j = Json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    r.error = "malformed request: not JSON";
    return r;
  }
  if (!j.is_object()) {
    r.error = "malformed request: expected a JSON object";
    return r;
  }
  if (auto id = j.find("id"); id != j.end()) {
    if (id->is_structured()) {
      r.error = "malformed request: id must be a string, a number or null";
      return r;
    }
    r.id = *id;
  }
  auto command = j.find("command");
  if (command == j.end() || !command->is_string()) {
    r.error = "malformed request: \"command\" must be a string";
    return r;
  }
  const std::string& name = command->get_ref<const std::string&>();
  r.command = parseOperatorCommand(name);
  if (!r.command) {
    r.error = fmt::format("unknown command \"{}\" (start, pause, resume, home, stop, status)",
                          name.substr(0, 32));
  }
  return r;
}

Json toJson(const OperatorStatus& s) {
  auto opt = [](const auto& v) { return v ? Json(*v) : Json(nullptr); };
  return Json{{"state", toString(s.state)},
              {"home_reason", toString(s.home_reason)},
              {"planner_status", s.planner_status},
              {"planner_mode", s.planner_mode},
              {"position", vec(s.position)},
              {"yaw", opt(s.yaw)},
              {"home", vec(s.home)},
              {"goal", vec(s.goal)},
              {"explored_volume_m3", s.explored_volume_m3},
              {"coverage", opt(s.coverage)},
              {"graph",
               {{"coverage_nodes", s.coverage_nodes},
                {"frontier_nodes", s.frontier_nodes},
                {"edges", s.graph_edges}}},
              {"mission_time_s", s.mission_time_s},
              {"budget_remaining_s", opt(s.budget_remaining_s)},
              {"battery_percent", opt(s.battery_percent)},
              {"fc_alive", s.fc_alive},
              {"deadline_misses", s.deadline_misses},
              {"drops", s.drops},
              {"shed", s.shed},
              {"uptime_s", s.uptime_s}};
}

OperatorStatus statusFromJson(const Json& j) {
  if (!j.is_object()) throw std::invalid_argument("status: expected a JSON object");
  const char* key = "";
  try {
    OperatorStatus s;
    key = "state";
    const auto state = parseOperatorState(j.at(key).get<std::string>());
    if (!state) throw std::invalid_argument("status.state: unknown state");
    s.state = *state;
    key = "home_reason";
    const std::string reason = j.value(key, std::string("none"));
    for (HomeReason r : {HomeReason::kNone, HomeReason::kOperator, HomeReason::kTimeBudget,
                         HomeReason::kBattery, HomeReason::kComplete}) {
      if (reason == toString(r)) s.home_reason = r;
    }
    key = "planner_status";
    s.planner_status = j.value(key, std::string());
    key = "planner_mode";
    s.planner_mode = j.value(key, std::string());
    key = "position";
    s.position = optionalVec(j, key);
    key = "yaw";
    s.yaw = optionalField<double>(j, key);
    key = "home";
    s.home = optionalVec(j, key);
    key = "goal";
    s.goal = optionalVec(j, key);
    key = "explored_volume_m3";
    s.explored_volume_m3 = j.at(key).get<double>();
    key = "coverage";
    s.coverage = optionalField<double>(j, key);
    key = "graph";
    const Json& g = j.at(key);
    s.coverage_nodes = g.at("coverage_nodes").get<int>();
    s.frontier_nodes = g.at("frontier_nodes").get<int>();
    s.graph_edges = g.value("edges", -1);
    key = "mission_time_s";
    s.mission_time_s = j.at(key).get<double>();
    key = "budget_remaining_s";
    s.budget_remaining_s = optionalField<double>(j, key);
    key = "battery_percent";
    s.battery_percent = optionalField<int>(j, key);
    key = "fc_alive";
    s.fc_alive = j.at(key).get<bool>();
    key = "deadline_misses";
    s.deadline_misses = j.at(key).get<std::uint64_t>();
    key = "drops";
    s.drops = j.at(key).get<std::uint64_t>();
    key = "shed";
    s.shed = j.at(key).get<std::uint64_t>();
    key = "uptime_s";
    s.uptime_s = j.at(key).get<double>();
    return s;
  } catch (const Json::exception& e) {
    throw std::invalid_argument(fmt::format("status.{}: {}", key, e.what()));
  }
}

Json makeReply(OperatorCommand command, const CommandResult& result, const OperatorStatus* status,
               const Json& id) {
  Json j{{"ok", true},
         {"command", toString(command)},
         {"accepted", result.accepted},
         {"result", result.mav_result},
         {"reason", result.reason},
         {"state", toString(result.state)}};
  if (status != nullptr) j["status"] = toJson(*status);
  if (!id.is_null()) j["id"] = id;
  return j;
}

Json makeErrorReply(std::string_view error, const Json& id) {
  Json j{{"ok", false}, {"error", std::string(error)}};
  if (!id.is_null()) j["id"] = id;
  return j;
}

// ---- Credentials ---------------------------------------------------------------------------

std::optional<PeerCredentials> readPeerCredentials(int fd, bool with_groups) {
  ucred cred{};
  socklen_t len = sizeof(cred);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0 || len != sizeof(cred)) {
    return std::nullopt;
  }
  PeerCredentials peer{cred.pid, cred.uid, cred.gid, {}};
  if (with_groups) {
    // SO_PEERGROUPS (Linux 4.13): the peer's supplementary groups as the kernel saw them at
    // connect(), not as /etc/group says now.
    std::vector<gid_t> groups(64);
    for (int attempt = 0; attempt < 4; ++attempt) {
      socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
      if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) == 0) {
        groups.resize(bytes / sizeof(gid_t));
        peer.groups = std::move(groups);
        break;
      }
      if (errno != ERANGE) break;  // no supplementary groups known: primary gid only
      groups.resize(bytes / sizeof(gid_t) + 1);
    }
  }
  return peer;
}

// ---- Server --------------------------------------------------------------------------------

ControlSocket::ControlSocket(const ControlSocketParams& params)
    : params_(params), read_credentials_(&readPeerCredentials) {
  validate(params_);
  path_ = params_.path.empty() ? defaultControlSocketPath() : params_.path;
  checkPathLength(path_, "control socket");
  policy_.owner_uid = ::geteuid();

  std::optional<gid_t> gid;
  if (!params_.group.empty()) {
    group buf{};
    group* found = nullptr;
    std::vector<char> scratch(16384);
    const int rc =
        ::getgrnam_r(params_.group.c_str(), &buf, scratch.data(), scratch.size(), &found);
    if (rc != 0 || found == nullptr) {
      throw ControlSocketError(
          fmt::format("control socket {}: unknown group {}", path_, params_.group));
    }
    gid = found->gr_gid;
    policy_.group = gid;
  }

  struct stat st{};
  if (::lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      throw ControlSocketError(
          fmt::format("control socket {}: the path exists and is not a socket", path_));
    }
    const int e = probe(path_);
    if (e == 0) {
      throw ControlSocketError(fmt::format(
          "control socket {}: another topexd is serving it (stop it, or set another path)", path_));
    }
    if (e != ECONNREFUSED) {
      throw ControlSocketError(
          fmt::format("control socket {}: cannot tell whether it is in use: {}", path_,
                      errnoText(e)));
    }
    // Nobody listens: left behind by a daemon that crashed.
    if (::unlink(path_.c_str()) != 0 && errno != ENOENT) {
      throw ControlSocketError(fmt::format("control socket {}: cannot remove the stale socket: {}",
                                           path_, errnoText(errno)));
    }
  }

  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) {
    throw ControlSocketError(
        fmt::format("control socket {}: socket(): {}", path_, errnoText(errno)));
  }
  auto fail = [&](const char* what) {
    const int e = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ControlSocketError(fmt::format("control socket {}: {}: {}", path_, what, errnoText(e)));
  };
  const sockaddr_un addr = unixAddress(path_);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    fail("bind");
  }
  // The file comes out of bind() with the umask's mode. Narrowing it just after leaves a short
  // window, which is why every connection's credentials are checked as well.
  auto unbind = [&](const char* what) {
    const int e = errno;
    ::unlink(path_.c_str());
    errno = e;
    fail(what);
  };
  if (gid && ::chown(path_.c_str(), static_cast<uid_t>(-1), *gid) != 0) unbind("chgrp");
  if (::chmod(path_.c_str(), gid ? 0660 : 0600) != 0) unbind("chmod");
  if (::listen(listen_fd_, 16) != 0) unbind("listen");
  if (::stat(path_.c_str(), &st) != 0) unbind("stat");
  inode_ = st.st_ino;
  device_ = st.st_dev;
}

ControlSocket::~ControlSocket() {
  for (Client& c : clients_) ::close(c.fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  // Only our own file: a second daemon refused at start-up must not remove the first's socket,
  // and a replaced file is not ours to remove either.
  struct stat st{};
  if (::stat(path_.c_str(), &st) == 0 && st.st_ino == inode_ && st.st_dev == device_) {
    ::unlink(path_.c_str());
  }
}

ControlSocket::Client* ControlSocket::find(std::uint64_t id) {
  for (Client& c : clients_) {
    if (c.id == id && !c.dead) return &c;
  }
  return nullptr;
}

void ControlSocket::queue(Client& c, const Json& reply) {
  const std::string line = dumpLine(reply);
  if (c.out.size() + line.size() > params_.max_reply_bytes) {
    ++counters_.reply_overflow;
    c.dead = true;
    return;
  }
  c.out += line;
  ++counters_.answers;
  flush(c);
}

void ControlSocket::flush(Client& c) {
  while (!c.out.empty() && !c.dead) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      c.last_activity = std::max(c.last_activity, now_);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      return;  // the client reads slowly: the rest goes on the next poll
    } else {
      c.dead = true;  // EPIPE, ECONNRESET: gone
    }
  }
}

void ControlSocket::acceptAll(TimePoint now) {
  constexpr int kAcceptsPerPoll = 64;  // a connection flood gets its share, then waits
  for (int accepted = 0; accepted < kAcceptsPerPoll; ++accepted) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      return;  // EAGAIN: no more waiting; EMFILE and the like: try again next poll
    }
    ++counters_.connections;
    auto turnAway = [&](std::string_view why) {
      const std::string line = dumpLine(makeErrorReply(why));
      [[maybe_unused]] const ssize_t n =
          ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
    };
    const std::optional<PeerCredentials> peer = read_credentials_(fd, policy_.group.has_value());
    if (!peer || !peerAllowed(*peer, policy_)) {
      ++counters_.permission_denied;
      turnAway("permission denied");
      continue;
    }
    if (clients_.size() >= params_.max_clients) {
      ++counters_.too_many_clients;
      turnAway(fmt::format("too many clients (at most {})", params_.max_clients));
      continue;
    }
    Client c;
    c.fd = fd;
    c.id = next_client_++;
    c.last_activity = now;
    clients_.push_back(std::move(c));
  }
}

void ControlSocket::readClient(Client& c, TimePoint now, std::vector<ControlRequest>& requests) {
  // Bounded work per poll: a client that streams without end gets its share, then waits.
  const std::size_t budget = 4 * params_.max_request_bytes;
  auto tooLarge = [&] {
    return fmt::format("request too large (at most {} bytes)", params_.max_request_bytes);
  };
  std::size_t taken = 0;
  char buf[4096];
  while (!c.closing && !c.dead && !c.read_closed && taken < budget) {
    const ssize_t n = ::recv(c.fd, buf, sizeof(buf), MSG_DONTWAIT);
    if (n > 0) {
      taken += static_cast<std::size_t>(n);
      c.in.append(buf, static_cast<std::size_t>(n));
      c.last_activity = now;
    } else if (n == 0) {
      c.read_closed = true;  // may still wait for its answers (a half-close after the request)
      if (!c.in.empty() && c.in.back() != '\n') c.in.push_back('\n');  // the last line, unended
    } else if (errno == EINTR) {
      continue;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      break;
    } else {
      c.dead = true;
      return;
    }

    std::size_t start = 0;
    for (std::size_t nl = c.in.find('\n'); nl != std::string::npos && !c.closing && !c.dead;
         nl = c.in.find('\n', start)) {
      std::string_view line(c.in.data() + start, nl - start);
      start = nl + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.size() > params_.max_request_bytes) {
        ++counters_.oversize;
        queue(c, makeErrorReply(tooLarge()));
        c.closing = true;
        break;
      }
      if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
      ParsedRequest parsed = parseRequest(line);
      if (!parsed.command) {
        ++counters_.malformed;
        queue(c, makeErrorReply(parsed.error, parsed.id));
        continue;
      }
      ++counters_.requests;
      ++c.pending;
      requests.push_back(ControlRequest{c.id, *parsed.command, std::move(parsed.id)});
    }
    c.in.erase(0, start);
    if (!c.closing && c.in.size() > params_.max_request_bytes) {
      ++counters_.oversize;
      queue(c, makeErrorReply(tooLarge()));
      c.closing = true;
    }
    if (c.closing) c.in.clear();
  }
}

std::vector<ControlRequest> ControlSocket::poll(TimePoint now) {
  std::vector<ControlRequest> requests;
  now_ = now;
  acceptAll(now);
  const auto idle = std::chrono::duration<double>(params_.idle_timeout_s);
  for (Client& c : clients_) {
    if (c.dead) continue;
    readClient(c, now, requests);
    flush(c);
    if (c.dead || c.pending > 0) continue;  // the daemon owes it an answer
    if (c.out.empty() && (c.closing || c.read_closed)) {
      c.dead = true;
    } else if (now - c.last_activity > idle) {
      // Silent, or not reading what it is sent.
      ++counters_.idle_closed;
      c.dead = true;
    }
  }
  // A closed client's unanswered requests are still handed out: the command was sent and acts.
  std::erase_if(clients_, [](const Client& c) {
    if (c.dead) ::close(c.fd);
    return c.dead;
  });
  return requests;
}

void ControlSocket::answer(const ControlRequest& request, const CommandResult& result,
                           const OperatorStatus* status) {
  Client* c = find(request.client);
  if (c == nullptr) {
    ++counters_.answers_dropped;
    return;
  }
  if (c->pending > 0) --c->pending;
  queue(*c, makeReply(request.command, result, status, request.id));
}

void ControlSocket::answerError(const ControlRequest& request, std::string_view error) {
  Client* c = find(request.client);
  if (c == nullptr) {
    ++counters_.answers_dropped;
    return;
  }
  if (c->pending > 0) --c->pending;
  queue(*c, makeErrorReply(error, request.id));
}

// ---- Client --------------------------------------------------------------------------------

Json sendControlRequest(const std::string& path, const Json& request, int timeout_ms) {
  try {
    checkPathLength(path, "topex ctl");
  } catch (const std::invalid_argument& e) {
    throw ControlClientError(e.what());
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ControlClientError(fmt::format("socket(): {}", errnoText(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};

  const sockaddr_un addr = unixAddress(path);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    if (e == ENOENT) {
      throw ControlClientError(
          fmt::format("topexd is not running: no control socket at {}", path));
    }
    if (e == ECONNREFUSED) {
      throw ControlClientError(
          fmt::format("topexd is not running: nobody listens on {} (a stale socket)", path));
    }
    if (e == EACCES || e == EPERM) {
      throw ControlClientError(fmt::format(
          "permission denied on {}: run as the daemon's user, root, or a member of its "
          "control group",
          path));
    }
    throw ControlClientError(fmt::format("cannot connect to {}: {}", path, errnoText(e)));
  }

  const std::string line = dumpLine(request);
  for (std::size_t sent = 0; sent < line.size();) {
    const ssize_t n = ::send(fd, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    // The daemon may have answered and closed already (permission denied, too many clients):
    // its answer is still there to read.
    if (n < 0 && (errno == EPIPE || errno == ECONNRESET)) break;
    if (n <= 0) {
      throw ControlClientError(fmt::format("sending to {}: {}", path, errnoText(errno)));
    }
    sent += static_cast<std::size_t>(n);
  }

  std::string in;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    if (const auto nl = in.find('\n'); nl != std::string::npos) {
      Json reply = Json::parse(in.substr(0, nl), nullptr, /*allow_exceptions=*/false);
      if (reply.is_discarded() || !reply.is_object()) {
        throw ControlClientError(fmt::format("the answer on {} is not a JSON object", path));
      }
      return reply;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      throw ControlClientError(
          fmt::format("no answer from topexd on {} within {} ms", path, timeout_ms));
    }
    pollfd pfd{fd, POLLIN, 0};
    const int rc = ::poll(&pfd, 1, static_cast<int>(left.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) throw ControlClientError(fmt::format("poll on {}: {}", path, errnoText(errno)));
    if (rc == 0) continue;  // the deadline check above ends it
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ControlClientError(fmt::format("reading {}: {}", path, errnoText(errno)));
    if (n == 0) {
      throw ControlClientError(
          fmt::format("topexd closed the connection on {} without answering", path));
    }
    in.append(buf, static_cast<std::size_t>(n));
    if (in.size() > (1U << 20)) {
      throw ControlClientError(fmt::format("the answer on {} is larger than 1 MiB", path));
    }
  }
}

}  // namespace topex::daemon
