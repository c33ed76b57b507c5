// cpp-httplib's Server with the connection handling a hostile network needs: a deadline on a
// request's headers (slowloris: a header line a second keeps every per-read timeout happy),
// bounds on the connections served at once in total and per client address, and a bound on the
// requests one kept-alive connection may make. Include after other headers (see http_server.cc:
// httplib.h pulls in <resolv.h>).
#ifndef XRL_SERVER_HTTP_GUARDED_SERVER_H_
#define XRL_SERVER_HTTP_GUARDED_SERVER_H_

#include <httplib.h>

#include <chrono>
#include <map>
#include <mutex>
#include <string>

namespace xrl::server::http {

struct ConnectionLimits {
  // From the first byte of a request to the end of its headers, at most this long; the
  // connection is closed otherwise.
  std::chrono::milliseconds header_timeout{10000};
  // Connections served at once (each holds a worker thread); beyond, a new one is answered 503
  // and closed. Keep it below the worker threads, so that a refusal always finds a thread.
  int max_connections = 14;
  // Connections served at once from one client address (503 beyond).
  int max_per_client = 7;
  // Requests one connection may make before it is closed (keep-alive).
  int max_requests_per_connection = 100;
};

// Thread-safe as httplib::Server is. Connections wait for their next request for
// set_keep_alive_timeout() seconds at most; reads and writes time out as set_read_timeout() and
// set_write_timeout() say.
class GuardedServer final : public httplib::Server {
 public:
  explicit GuardedServer(const ConnectionLimits& limits) : limits_(limits) {}

 private:
  // Replaces httplib's per-connection loop (its own is not reachable from here): admission, the
  // keep-alive loop with the header deadline, then the socket's close.
  bool process_and_close_socket(socket_t sock) override;
  // Counts a connection from `client`; false when a bound is reached (`why` says which).
  bool Admit(const std::string& client, std::string* why);
  void Release(const std::string& client);
  // True once stop() has been called.
  bool Stopping() const { return svr_sock_ == INVALID_SOCKET; }

  const ConnectionLimits limits_;
  std::mutex mu_;
  int open_ = 0;                        // guarded by mu_
  std::map<std::string, int> clients_;  // guarded by mu_
};

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_GUARDED_SERVER_H_
