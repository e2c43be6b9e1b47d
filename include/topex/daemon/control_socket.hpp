#pragma once
// The daemon's local control socket (docs/control-socket.md): a Unix-domain stream socket
// carrying newline-delimited JSON requests ({"command": "pause"}) and answers. Non-blocking,
// driven by poll() from a thread the daemon gives it; every connection's peer credentials
// (SO_PEERCRED) are checked before a request is served. Not for the real-time threads: it
// allocates and makes system calls.

#include "topex/daemon/operator_control.hpp"

#include <nlohmann/json.hpp>

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace topex::daemon {

// $XDG_RUNTIME_DIR/topexd.sock when XDG_RUNTIME_DIR is set (a user's own 0700 directory), else
// /run/topexd/control.sock (the systemd unit's RuntimeDirectory). The daemon and `topex ctl`
// agree on it.
std::string defaultControlSocketPath(const char* xdg_runtime_dir);
std::string defaultControlSocketPath();  // reads XDG_RUNTIME_DIR

struct ControlSocketParams {
  std::string path;                     // empty: defaultControlSocketPath()
  std::string group;                    // empty: mode 0600, owner only; else 0660, chgrp'd
  std::size_t max_clients = 8;          // connections beyond are told so and closed
  std::size_t max_request_bytes = 4096; // a longer line is answered with an error and closed
  std::size_t max_reply_bytes = 65536;  // a client that does not read its answers is closed
  double idle_timeout_s = 30.0;         // a connection silent this long is closed
};

// Throws std::invalid_argument naming the field.
void validate(const ControlSocketParams& params);

// ---- Who may talk to the daemon --------------------------------------------------------------

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary groups (SO_PEERGROUPS), read when a group is set
};

struct AccessPolicy {
  uid_t owner_uid = 0;           // the daemon's effective uid
  std::optional<gid_t> group;    // control_group, when configured
};

// The daemon's own uid, root, or (with a group configured) a peer whose primary or
// supplementary groups include it.
bool peerAllowed(const PeerCredentials& peer, const AccessPolicy& policy) noexcept;

// ---- The protocol as plain functions ---------------------------------------------------------

// A request line parsed: the command (with the client's optional "id", echoed back), or why not.
struct ParsedRequest {
  std::optional<OperatorCommand> command;
  nlohmann::json id;  // null when absent
  std::string error;  // set when command is empty
};
ParsedRequest parseRequest(std::string_view line);

nlohmann::json toJson(const OperatorStatus& status);
// Throws std::invalid_argument (naming the field) on a missing or mistyped field.
OperatorStatus statusFromJson(const nlohmann::json& j);

// {"ok": true, "command", "accepted", "result" (MAV_RESULT), "reason", "state"[, "status"]}.
nlohmann::json makeReply(OperatorCommand command, const CommandResult& result,
                         const OperatorStatus* status, const nlohmann::json& id);
// {"ok": false, "error": ...}.
nlohmann::json makeErrorReply(std::string_view error, const nlohmann::json& id = nullptr);

// ---- The server ------------------------------------------------------------------------------

// Thrown at start-up: another daemon serves the path, the path is not a socket, the group is
// unknown, bind/chmod/chgrp failed. The message names the path.
class ControlSocketError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request taken off the socket for the daemon to act on and answer.
struct ControlRequest {
  std::uint64_t client = 0;
  OperatorCommand command = OperatorCommand::kStatus;
  nlohmann::json id;
};

struct ControlSocketCounters {
  std::uint64_t connections = 0;        // accepted connections, refused ones included
  std::uint64_t requests = 0;           // well-formed requests handed to the daemon
  std::uint64_t answers = 0;            // answers queued to clients
  std::uint64_t permission_denied = 0;  // peers whose credentials were refused
  std::uint64_t malformed = 0;          // lines that were not a valid request
  std::uint64_t oversize = 0;           // lines longer than max_request_bytes
  std::uint64_t too_many_clients = 0;
  std::uint64_t idle_closed = 0;
  std::uint64_t reply_overflow = 0;     // clients closed for not reading their answers
  std::uint64_t answers_dropped = 0;    // answers to clients already gone
};

class ControlSocket {
 public:
  using Clock = OperatorClock;
  using TimePoint = OperatorTime;

  // Binds and listens (mode 0600, or 0660 and chgrp'd to params.group). A stale socket file (no
  // one listening) is replaced; a live one is a ControlSocketError.
  explicit ControlSocket(const ControlSocketParams& params);
  // Closes every connection and removes the socket file if it is still ours.
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  // Accepts connections, checks their credentials, reads and parses requests, answers malformed
  // and refused ones itself, sends pending answers, closes idle connections. Never blocks.
  std::vector<ControlRequest> poll(TimePoint now);

  // Queues the answer to `request` (sent on the next poll()); dropped, counted, if the client
  // has gone. `status` is attached for the status command.
  void answer(const ControlRequest& request, const CommandResult& result,
              const OperatorStatus* status = nullptr);
  void answerError(const ControlRequest& request, std::string_view error);

  const std::string& path() const noexcept { return path_; }
  std::size_t clients() const noexcept { return clients_.size(); }
  const ControlSocketCounters& counters() const noexcept { return counters_; }

  // The credential check, replaceable for tests (another uid cannot be had without root).
  using CredentialReader = std::optional<PeerCredentials> (*)(int fd, bool with_groups);
  void setCredentialReader(CredentialReader reader) noexcept { read_credentials_ = reader; }

 private:
  struct Client {
    int fd = -1;
    std::uint64_t id = 0;
    std::string in;
    std::string out;
    TimePoint last_activity{};  // last byte read or sent
    std::size_t pending = 0;    // requests handed to the daemon, not yet answered
    bool closing = false;       // close once `out` is flushed (after an oversize request)
    bool read_closed = false;   // the peer shut its side; served until its answers are sent
    bool dead = false;          // closed and removed at the end of poll()
  };

  void acceptAll(TimePoint now);
  void readClient(Client& c, TimePoint now, std::vector<ControlRequest>& requests);
  void flush(Client& c);
  void queue(Client& c, const nlohmann::json& reply);
  Client* find(std::uint64_t id);

  ControlSocketParams params_;
  std::string path_;
  AccessPolicy policy_;
  int listen_fd_ = -1;
  ino_t inode_ = 0;
  dev_t device_ = 0;
  std::uint64_t next_client_ = 1;
  TimePoint now_{};  // of the current poll()
  std::vector<Client> clients_;
  ControlSocketCounters counters_;
  CredentialReader read_credentials_;
};

// Reads SO_PEERCRED (and SO_PEERGROUPS when with_groups) of a connected Unix socket.
std::optional<PeerCredentials> readPeerCredentials(int fd, bool with_groups);

// ---- The client ------------------------------------------------------------------------------

// Thrown by the client: the daemon is not running (no socket, or no one listening), access is
// refused, it timed out, or the answer was not JSON. The message names the socket path.
class ControlClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Sends one request line and waits for its answer line (at most `timeout_ms`).
nlohmann::json sendControlRequest(const std::string& path, const nlohmann::json& request,
                                  int timeout_ms = 3000);

}  // namespace topex::daemon
