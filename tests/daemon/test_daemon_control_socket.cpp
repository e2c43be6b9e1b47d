#include "topex/daemon/control_socket.hpp"

#include <gtest/gtest.h>

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace std::chrono_literals;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "topex-ctl-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const char* name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// A raw connection, for what the real client never sends.
class RawClient {
 public:
  explicit RawClient(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool connected() const { return connected_; }
  void send(const std::string& bytes) {
    ASSERT_EQ(::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(bytes.size()));
  }
  void shutdownWrite() { ::shutdown(fd_, SHUT_WR); }
  // Reads until a newline, end of stream or the timeout; "" on nothing.
  std::string readLine(ControlSocket& server, std::chrono::milliseconds timeout = 2000ms) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return line;
      }
      server.poll(ControlSocket::Clock::now());
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 5) > 0) {
        char b[8192];
        const ssize_t n = ::recv(fd_, b, sizeof(b), 0);
        if (n <= 0) {
          eof_ = true;
          break;
        }
        buf_.append(b, static_cast<std::size_t>(n));
      }
    }
    return "";
  }
  // True when the server closed the connection (within the timeout).
  bool closedByServer(ControlSocket& server) {
    if (eof_) return true;
    const auto end = std::chrono::steady_clock::now() + 2000ms;
    while (std::chrono::steady_clock::now() < end) {
      server.poll(ControlSocket::Clock::now());
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 5) > 0) {
        char b[8192];
        const ssize_t n = ::recv(fd_, b, sizeof(b), 0);
        if (n <= 0) return true;
      }
    }
    return false;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  bool eof_ = false;
  std::string buf_;
};

// Leaves a socket file nobody listens on, as a crashed daemon does.
void makeStaleSocket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  ::close(fd);
  ASSERT_TRUE(fs::is_socket(path));
}

// Designated initializers would do, but GCC 12 warns on the std::string members they skip.
ControlSocketParams at(const std::string& path) {
  ControlSocketParams p;
  p.path = path;
  return p;
}
template <class F>
ControlSocketParams at(const std::string& path, F&& edit) {
  ControlSocketParams p = at(path);
  edit(p);
  return p;
}

mode_t fileMode(const std::string& path) {
  struct stat st{};
  EXPECT_EQ(::stat(path.c_str(), &st), 0);
  return st.st_mode & 0777;
}

// Serves the socket from a thread the way the daemon would: poll, act, answer.
class Server {
 public:
  explicit Server(ControlSocket& socket)
      : socket_(socket), control_({}, OperatorClock::now()), thread_([this] { run(); }) {}
  ~Server() {
    done_ = true;
    thread_.join();
  }

 private:
  void run() {
    while (!done_) {
      const auto now = OperatorClock::now();
      for (const ControlRequest& r : socket_.poll(now)) {
        const CommandResult result = control_.handle(r.command, now);
        OperatorStatus status;
        status.state = control_.state();
        status.coverage_nodes = 42;
        socket_.answer(r, result, r.command == OperatorCommand::kStatus ? &status : nullptr);
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  ControlSocket& socket_;
  OperatorControl control_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// ---- Pure parts ------------------------------------------------------------------------------

TEST(ControlSocketPath, RuntimeDirOrTheSystemdRuntimeDirectory) {
  EXPECT_EQ(defaultControlSocketPath("/run/user/1000"), "/run/user/1000/topexd.sock");
  EXPECT_EQ(defaultControlSocketPath(nullptr), "/run/topexd/control.sock");
  EXPECT_EQ(defaultControlSocketPath(""), "/run/topexd/control.sock");
  EXPECT_EQ(defaultControlSocketPath("relative"), "/run/topexd/control.sock");
}

TEST(ControlSocketAccess, OwnerRootAndGroupMembersOnly) {
  const AccessPolicy owner_only{1000, std::nullopt};
  EXPECT_TRUE(peerAllowed({1, 1000, 1000, {}}, owner_only));
  EXPECT_TRUE(peerAllowed({1, 0, 0, {}}, owner_only));
  EXPECT_FALSE(peerAllowed({1, 1001, 1000, {1000}}, owner_only));  // a group is not enough here

  const AccessPolicy with_group{1000, gid_t{500}};
  EXPECT_TRUE(peerAllowed({1, 1001, 500, {}}, with_group));        // primary group
  EXPECT_TRUE(peerAllowed({1, 1001, 100, {20, 500}}, with_group));  // supplementary group
  EXPECT_FALSE(peerAllowed({1, 1001, 100, {20, 501}}, with_group));
  EXPECT_TRUE(peerAllowed({1, 1000, 1, {}}, with_group));
}

TEST(ControlProtocol, ParsesRequests) {
  ParsedRequest r = parseRequest(R"({"command": "pause"})");
  EXPECT_EQ(r.command, OperatorCommand::kPause);
  EXPECT_TRUE(r.id.is_null());
  r = parseRequest(R"({"command": "status", "id": 7, "extra": [1]})");
  EXPECT_EQ(r.command, OperatorCommand::kStatus);
  EXPECT_EQ(r.id, 7);
}

TEST(ControlProtocol, RefusesMalformedRequestsWithAReason) {
  EXPECT_EQ(parseRequest("{\"command\": ").error, "malformed request: not JSON");
  EXPECT_EQ(parseRequest("[\"pause\"]").error, "malformed request: expected a JSON object");
  EXPECT_EQ(parseRequest("{\"cmd\": \"pause\"}").error,
            "malformed request: \"command\" must be a string");
  EXPECT_EQ(parseRequest("{\"command\": 3}").error,
            "malformed request: \"command\" must be a string");
  EXPECT_EQ(parseRequest("{\"command\": \"pause\", \"id\": {}}").error,
            "malformed request: id must be a string, a number or null");
  const ParsedRequest launch = parseRequest(R"({"command": "launch", "id": "a"})");
  EXPECT_FALSE(launch.command.has_value());
  EXPECT_EQ(launch.error, "unknown command \"launch\" (start, pause, resume, home, stop, status)");
  EXPECT_EQ(launch.id, "a");  // echoed in the error answer
}

TEST(ControlProtocol, StatusRoundTripsThroughJson) {
  OperatorStatus s;
  s.state = OperatorState::kReturningHome;
  s.home_reason = HomeReason::kTimeBudget;
  s.planner_status = "exploring";
  s.planner_mode = "global";
  s.position = Eigen::Vector3d(1.5, -2, 3);
  s.yaw = 0.25;
  s.home = Eigen::Vector3d::Zero();
  s.explored_volume_m3 = 812.5;
  s.coverage = 0.4;
  s.coverage_nodes = 12;
  s.frontier_nodes = 4;
  s.graph_edges = 19;
  s.mission_time_s = 300;
  s.budget_remaining_s = -1.5;
  s.battery_percent = 55;
  s.fc_alive = true;
  s.deadline_misses = 3;
  s.drops = 9;
  s.shed = 2;
  s.uptime_s = 320;
  const Json j = toJson(s);
  EXPECT_EQ(j["state"], "returning_home");
  EXPECT_EQ(j["graph"]["frontier_nodes"], 4);
  EXPECT_TRUE(j["goal"].is_null());
  EXPECT_EQ(statusFromJson(j), s);
  // Through text as well: what the socket carries.
  EXPECT_EQ(statusFromJson(Json::parse(j.dump())), s);
  EXPECT_EQ(statusFromJson(toJson(OperatorStatus{})), OperatorStatus{});
}

TEST(ControlProtocol, StatusFromJsonNamesTheBadField) {
  Json j = toJson(OperatorStatus{});
  j["drops"] = "many";
  try {
    statusFromJson(j);
    FAIL() << "accepted a string for drops";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("status.drops"), std::string::npos) << e.what();
  }
  j = toJson(OperatorStatus{});
  j["state"] = "flying";
  EXPECT_THROW(statusFromJson(j), std::invalid_argument);
  j = toJson(OperatorStatus{});
  j["position"] = Json::array({1, 2});
  EXPECT_THROW(statusFromJson(j), std::invalid_argument);
}

TEST(ControlProtocol, GarbageNeverThrowsAndEveryAnswerIsJson) {
  // Mutations of good requests and plain noise: parseRequest() answers each with a command or a
  // reason, and the error answer (which echoes the id and part of the name) always serialises.
  std::mt19937 rng(7);
  const std::vector<std::string> seeds = {R"({"command":"pause","id":"x"})",
                                          R"({"command":"status","id":12})", "{}", "[]", "\"\""};
  int commands = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string line = seeds[static_cast<std::size_t>(i) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = line.empty() ? 0 : rng() % line.size();
      const char c = static_cast<char>(rng() % 256);
      switch (rng() % 3) {
        case 0: line.insert(line.begin() + static_cast<long>(at), c); break;
        case 1: if (!line.empty()) line[at] = c; break;
        default: if (!line.empty()) line.erase(at, 1); break;
      }
    }
    ParsedRequest r;
    ASSERT_NO_THROW(r = parseRequest(line)) << line;
    if (r.command) {
      ++commands;
      EXPECT_TRUE(r.error.empty());
    } else {
      EXPECT_FALSE(r.error.empty()) << line;
      std::string dumped;
      ASSERT_NO_THROW(dumped = makeErrorReply(r.error, r.id).dump(
                          -1, ' ', false, nlohmann::json::error_handler_t::replace));
      EXPECT_FALSE(Json::parse(dumped, nullptr, false).is_discarded());
    }
  }
  EXPECT_GT(commands, 0);  // some mutations leave a valid request (a changed id, say)
}

// ---- A real socket ---------------------------------------------------------------------------

TEST(ControlSocket, FileIsOwnerOnlyAndRemovedOnExit) {
  TempDir dir;
  const std::string path = dir.file("c.sock");
  {
    ControlSocket socket(at(path));
    EXPECT_EQ(socket.path(), path);
    ASSERT_TRUE(fs::is_socket(path));
    EXPECT_EQ(fileMode(path), 0600U);
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(ControlSocket, GroupModeIsGroupReadableAndChgrpd) {
  TempDir dir;
  const std::string path = dir.file("g.sock");
  const group* own = ::getgrgid(::getegid());
  ASSERT_NE(own, nullptr);
  ControlSocket socket(at(path, [&](auto& p) { p.group = own->gr_name; }));
  EXPECT_EQ(fileMode(path), 0660U);
  struct stat st{};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_gid, ::getegid());
}

TEST(ControlSocket, UnknownGroupIsAStartUpError) {
  TempDir dir;
  auto unknown = [](auto& p) { p.group = "no-such-group-topex"; };
  EXPECT_THROW(ControlSocket(at(dir.file("u.sock"), unknown)),
               ControlSocketError);
  EXPECT_FALSE(fs::exists(dir.file("u.sock")));
}

TEST(ControlSocket, StaleSocketIsReplaced) {
  TempDir dir;
  const std::string path = dir.file("s.sock");
  makeStaleSocket(path);
  ControlSocket socket(at(path));
  Server server(socket);
  EXPECT_EQ(sendControlRequest(path, {{"command", "status"}})["ok"], true);
}

TEST(ControlSocket, LiveSocketIsAClearStartUpErrorAndStaysIntact) {
  TempDir dir;
  const std::string path = dir.file("l.sock");
  ControlSocket first(at(path));
  try {
    ControlSocket second(at(path));
    FAIL() << "a second server took a live socket";
  } catch (const ControlSocketError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("another topexd"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
  Server server(first);
  EXPECT_EQ(sendControlRequest(path, {{"command", "status"}})["ok"], true);
}

TEST(ControlSocket, LeavesASocketFileThatIsNoLongerItsOwn) {
  TempDir dir;
  const std::string path = dir.file("o.sock");
  auto first = std::make_unique<ControlSocket>(at(path));
  fs::remove(path);  // someone removed it, and a second daemon started on the path
  ControlSocket second(at(path));
  first.reset();
  EXPECT_TRUE(fs::is_socket(path));
  Server server(second);
  EXPECT_EQ(sendControlRequest(path, {{"command", "status"}})["ok"], true);
}

TEST(ControlSocket, RefusesToReplaceAFileThatIsNotASocket) {
  TempDir dir;
  const std::string path = dir.file("f.sock");
  std::ofstream(path) << "precious";
  EXPECT_THROW(ControlSocket(at(path)), ControlSocketError);
  std::ifstream in(path);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
}

TEST(ControlSocket, PathTooLongIsRefused) {
  EXPECT_THROW(ControlSocket(at("/tmp/" + std::string(200, 'x'))), std::invalid_argument);
}

TEST(ControlSocket, CommandRoundTrip) {
  TempDir dir;
  const std::string path = dir.file("r.sock");
  ControlSocket socket(at(path));
  Server server(socket);

  Json reply = sendControlRequest(path, {{"command", "resume"}, {"id", 5}});
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(reply["accepted"], false);
  EXPECT_EQ(reply["reason"], "resume refused: not paused");
  EXPECT_EQ(reply["result"], kMavResultTemporarilyRejected);
  EXPECT_EQ(reply["state"], "waiting");
  EXPECT_EQ(reply["id"], 5);

  reply = sendControlRequest(path, {{"command", "start"}});
  EXPECT_EQ(reply["accepted"], true);
  EXPECT_EQ(reply["state"], "exploring");
  EXPECT_FALSE(reply.contains("status"));

  reply = sendControlRequest(path, {{"command", "status"}});
  ASSERT_TRUE(reply.contains("status"));
  const OperatorStatus status = statusFromJson(reply["status"]);
  EXPECT_EQ(status.state, OperatorState::kExploring);
  EXPECT_EQ(status.coverage_nodes, 42);
}

TEST(ControlSocket, SeveralRequestsOnOneConnectionAndAHalfClose) {
  TempDir dir;
  const std::string path = dir.file("m.sock");
  ControlSocket socket(at(path));
  OperatorControl control({}, OperatorClock::now());
  RawClient client(path);
  ASSERT_TRUE(client.connected());
  // Two lines in one write, the last one unended and followed by a half-close.
  client.send("{\"command\":\"start\"}\r\n\n{\"command\":\"pause\",\"id\":\"p\"}");
  client.shutdownWrite();
  std::vector<ControlRequest> got;
  for (int i = 0; i < 200 && got.size() < 2; ++i) {
    for (const ControlRequest& r : socket.poll(OperatorClock::now())) got.push_back(r);
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].command, OperatorCommand::kStart);
  EXPECT_EQ(got[1].command, OperatorCommand::kPause);
  EXPECT_EQ(got[1].id, "p");
  // The peer's half-close does not drop it while answers are owed.
  socket.poll(OperatorClock::now());
  EXPECT_EQ(socket.clients(), 1U);
  for (const ControlRequest& r : got) {
    socket.answer(r, control.handle(r.command, OperatorClock::now()));
  }
  EXPECT_EQ(Json::parse(client.readLine(socket))["state"], "exploring");
  const Json second = Json::parse(client.readLine(socket));
  EXPECT_EQ(second["state"], "paused");
  EXPECT_EQ(second["id"], "p");
  EXPECT_TRUE(client.closedByServer(socket));
  EXPECT_EQ(socket.clients(), 0U);
  EXPECT_EQ(socket.counters().requests, 2U);
}

TEST(ControlSocket, MalformedRequestIsAnsweredAndTheConnectionStays) {
  TempDir dir;
  const std::string path = dir.file("bad.sock");
  ControlSocket socket(at(path));
  RawClient client(path);
  ASSERT_TRUE(client.connected());
  client.send("this is not json\n");
  Json reply = Json::parse(client.readLine(socket));
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(reply["error"], "malformed request: not JSON");
  // Invalid UTF-8 is not JSON.
  client.send("{\"command\":\"\xff\xfe\"}\n");
  EXPECT_EQ(Json::parse(client.readLine(socket))["error"], "malformed request: not JSON");
  // An unknown name is echoed cut at 32 bytes, here inside a two-byte "é": the answer must
  // still be sent (with the broken character replaced), not thrown on.
  client.send("{\"command\":\"" + std::string(31, 'x') + "\xc3\xa9\"}\n");
  reply = Json::parse(client.readLine(socket));
  EXPECT_EQ(reply["ok"], false);
  EXPECT_NE(reply["error"].get<std::string>().find("unknown command \"xxx"), std::string::npos);
  client.send("{\"command\":\"status\"}\n");
  std::vector<ControlRequest> got;
  for (int i = 0; i < 200 && got.empty(); ++i) {
    got = socket.poll(OperatorClock::now());
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(socket.counters().malformed, 3U);
}

TEST(ControlSocket, OversizeRequestIsAnsweredAndClosed) {
  TempDir dir;
  const std::string path = dir.file("big.sock");
  ControlSocket socket(at(path, [](auto& p) { p.max_request_bytes = 256; }));
  for (bool ended : {false, true}) {
    RawClient client(path);
    ASSERT_TRUE(client.connected());
    client.send(std::string(1000, ' ') + (ended ? "{\"command\":\"stop\"}\n" : ""));
    const Json reply = Json::parse(client.readLine(socket));
    EXPECT_EQ(reply["ok"], false);
    EXPECT_EQ(reply["error"], "request too large (at most 256 bytes)");
    EXPECT_TRUE(client.closedByServer(socket));
  }
  EXPECT_EQ(socket.counters().oversize, 2U);
  EXPECT_EQ(socket.counters().requests, 0U);  // the stop hidden behind the padding never acted
}

std::optional<PeerCredentials> stranger(int, bool) { return PeerCredentials{4242, 4242, 4242, {}}; }
std::optional<PeerCredentials> unreadable(int, bool) { return std::nullopt; }

TEST(ControlSocket, ForeignPeerIsDeniedAndCounted) {
  TempDir dir;
  const std::string path = dir.file("p.sock");
  ControlSocket socket(at(path));
  socket.setCredentialReader(&stranger);
  Server server(socket);
  Json reply = sendControlRequest(path, {{"command", "stop"}});
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(reply["error"], "permission denied");
  socket.setCredentialReader(&unreadable);
  reply = sendControlRequest(path, {{"command", "stop"}});
  EXPECT_EQ(reply["error"], "permission denied");
  socket.setCredentialReader(&readPeerCredentials);
  reply = sendControlRequest(path, {{"command", "status"}});
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(reply["state"], "waiting");  // the refused stops never reached the state machine
  EXPECT_EQ(socket.counters().permission_denied, 2U);
}

TEST(ControlSocket, OwnCredentialsAreRead) {
  TempDir dir;
  const std::string path = dir.file("own.sock");
  ControlSocket socket(at(path));
  RawClient client(path);
  ASSERT_TRUE(client.connected());
  socket.poll(OperatorClock::now());
  EXPECT_EQ(socket.clients(), 1U);
  EXPECT_EQ(socket.counters().permission_denied, 0U);
  // And the reader itself, on a socket pair: this process on both ends.
  int pair[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, pair), 0);
  const auto cred = readPeerCredentials(pair[0], true);
  ::close(pair[0]);
  ::close(pair[1]);
  ASSERT_TRUE(cred.has_value());
  EXPECT_EQ(cred->uid, ::geteuid());
  EXPECT_EQ(cred->gid, ::getegid());
  EXPECT_EQ(cred->pid, ::getpid());
}

TEST(ControlSocket, NoiseOnTheWireIsAnsweredNotFatal) {
  TempDir dir;
  const std::string path = dir.file("noise.sock");
  ControlSocket socket(at(path));
  std::mt19937 rng(11);
  for (int round = 0; round < 20; ++round) {
    RawClient client(path);
    ASSERT_TRUE(client.connected());
    std::string noise(200 + rng() % 3000, '\0');
    for (char& c : noise) c = static_cast<char>(rng() % 256);
    client.send(noise);
    for (int i = 0; i < 5; ++i) socket.poll(OperatorClock::now());
  }
  // Still serving.
  RawClient client(path);
  client.send("{\"command\":\"status\"}\n");
  std::vector<ControlRequest> got;
  for (int i = 0; i < 200 && got.empty(); ++i) {
    got = socket.poll(OperatorClock::now());
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(got.size(), 1U);
  socket.answer(got[0], CommandResult{});
  const Json reply = Json::parse(client.readLine(socket));
  EXPECT_EQ(reply["ok"], true);
  EXPECT_GT(socket.counters().malformed + socket.counters().oversize, 0U);
}

TEST(ControlSocket, TooManyClientsAreTurnedAway) {
  TempDir dir;
  const std::string path = dir.file("n.sock");
  ControlSocket socket(at(path, [](auto& p) { p.max_clients = 1; }));
  RawClient first(path);
  socket.poll(OperatorClock::now());
  RawClient second(path);
  const Json reply = Json::parse(second.readLine(socket));
  EXPECT_EQ(reply["error"], "too many clients (at most 1)");
  EXPECT_TRUE(second.closedByServer(socket));
  EXPECT_EQ(socket.clients(), 1U);
  EXPECT_EQ(socket.counters().too_many_clients, 1U);
}

TEST(ControlSocket, IdleClientsAreClosed) {
  TempDir dir;
  const std::string path = dir.file("i.sock");
  ControlSocket socket(at(path, [](auto& p) { p.idle_timeout_s = 5.0; }));
  RawClient client(path);
  const auto t = OperatorClock::now();
  socket.poll(t);
  ASSERT_EQ(socket.clients(), 1U);
  socket.poll(t + 4s);
  EXPECT_EQ(socket.clients(), 1U);
  socket.poll(t + 6s);
  EXPECT_EQ(socket.clients(), 0U);
  EXPECT_EQ(socket.counters().idle_closed, 1U);
}

TEST(ControlSocket, AnswerToAGoneClientIsDropped) {
  TempDir dir;
  const std::string path = dir.file("g.sock");
  ControlSocket socket(at(path));
  std::vector<ControlRequest> got;
  {
    RawClient client(path);
    client.send("{\"command\":\"status\"}\n");
    for (int i = 0; i < 200 && got.empty(); ++i) {
      got = socket.poll(OperatorClock::now());
      std::this_thread::sleep_for(1ms);
    }
  }
  ASSERT_EQ(got.size(), 1U);
  CommandResult result;
  socket.answer(got[0], result);  // may still be queued: the close is seen on a read
  for (int i = 0; i < 10; ++i) socket.poll(OperatorClock::now());
  socket.answer(got[0], result);
  EXPECT_EQ(socket.clients(), 0U);
  EXPECT_GE(socket.counters().answers_dropped, 1U);
}

TEST(ControlClient, SaysTheDaemonIsNotRunningAndNamesThePath) {
  TempDir dir;
  const std::string missing = dir.file("missing.sock");
  try {
    sendControlRequest(missing, {{"command", "status"}});
    FAIL();
  } catch (const ControlClientError& e) {
    EXPECT_EQ(std::string(e.what()), "topexd is not running: no control socket at " + missing);
  }
  const std::string stale = dir.file("stale.sock");
  makeStaleSocket(stale);
  try {
    sendControlRequest(stale, {{"command", "status"}});
    FAIL();
  } catch (const ControlClientError& e) {
    EXPECT_NE(std::string(e.what()).find("nobody listens on " + stale), std::string::npos);
  }
}

TEST(ControlClient, TimesOutWhenNobodyAnswers) {
  TempDir dir;
  const std::string path = dir.file("t.sock");
  ControlSocket socket(at(path));  // never polled
  EXPECT_THROW(sendControlRequest(path, {{"command", "status"}}, 100), ControlClientError);
}

}  // namespace
}  // namespace topex::daemon
