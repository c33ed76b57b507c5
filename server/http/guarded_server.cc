#include "server/http/guarded_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <nlohmann/json.hpp>
#include <optional>

namespace xrl::server::http {
namespace {

using Clock = std::chrono::steady_clock;

// Waits until `sock` is ready for `events` or `timeout` passes; true when ready.
bool WaitFor(int sock, short events, std::chrono::milliseconds timeout) {
  pollfd p{sock, events, 0};
  const int ms = static_cast<int>(std::max<int64_t>(0, timeout.count()));
  int rc;
  do {
    rc = poll(&p, 1, ms);
  } while (rc < 0 && errno == EINTR);
  return rc > 0 && (p.revents & (events | POLLHUP | POLLERR)) != 0;
}

// "127.0.0.1" / "::1" of a socket's peer (or local end); empty when unknown.
std::string Address(int sock, bool peer, int* port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof(addr);
  const int rc = peer ? getpeername(sock, reinterpret_cast<sockaddr*>(&addr), &len)
                      : getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len);
  if (rc != 0) return "";
  std::array<char, INET6_ADDRSTRLEN> text{};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    inet_ntop(AF_INET, &a->sin_addr, text.data(), text.size());
    if (port != nullptr) *port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    inet_ntop(AF_INET6, &a->sin6_addr, text.data(), text.size());
    if (port != nullptr) *port = ntohs(a->sin6_port);
  }
  return text.data();
}

// A buffered socket stream whose reads fail once a header deadline (while armed) has passed,
// however steadily bytes trickle in.
class DeadlineStream final : public httplib::Stream {
 public:
  DeadlineStream(int sock, std::chrono::milliseconds read_timeout,
                 std::chrono::milliseconds write_timeout)
      : sock_(sock), read_timeout_(read_timeout), write_timeout_(write_timeout) {}

  void Arm(Clock::time_point deadline) { deadline_ = deadline; }
  void Disarm() { deadline_.reset(); }
  // Bytes already received and not yet read (a pipelined next request).
  bool HasBuffered() const { return begin_ < end_; }

  bool is_readable() const override {
    if (begin_ < end_) return true;
    std::chrono::milliseconds wait = read_timeout_;
    if (deadline_.has_value()) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(*deadline_ - Clock::now());
      if (left.count() <= 0) return false;
      wait = std::min(wait, left);
    }
    return WaitFor(sock_, POLLIN, wait);
  }
  bool is_writable() const override { return WaitFor(sock_, POLLOUT, write_timeout_); }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!is_readable()) return -1;
      ssize_t n;
      do {
        n = recv(sock_, buffer_.data(), buffer_.size(), 0);
      } while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<size_t>(n);
    }
    const size_t n = std::min(size, end_ - begin_);
    std::copy_n(buffer_.data() + begin_, n, ptr);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do {
      n = send(sock_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = Address(sock_, /*peer=*/true, &port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = Address(sock_, /*peer=*/false, &port);
  }
  socket_t socket() const override { return sock_; }

 private:
  const int sock_;
  const std::chrono::milliseconds read_timeout_;
  const std::chrono::milliseconds write_timeout_;
  std::optional<Clock::time_point> deadline_;
  std::array<char, 4096> buffer_{};
  size_t begin_ = 0;  // unread bytes are buffer_[begin_, end_)
  size_t end_ = 0;
};

// Answers 503 with the dashboard's JSON error shape, best effort, and does not wait for the peer.
void RefuseBusy(int sock, const std::string& why) {
  const std::string body = nlohmann::json{{"code", "UNAVAILABLE"}, {"message", why}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::string reply =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nRetry-After: "
      "1\r\nConnection: close\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body;
  if (WaitFor(sock, POLLOUT, std::chrono::milliseconds(100))) {
    (void)!send(sock, reply.data(), reply.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  }
}

std::chrono::milliseconds Ms(time_t sec, time_t usec) {
  return std::chrono::milliseconds(sec * 1000 + usec / 1000);
}

}  // namespace

bool GuardedServer::Admit(const std::string& client, std::string* why) {
  std::lock_guard<std::mutex> lock(mu_);
  if (open_ >= limits_.max_connections) {
    *why =
        "too many connections open (" + std::to_string(limits_.max_connections) + "); retry later";
    return false;
  }
  int& mine = clients_[client];
  if (mine >= limits_.max_per_client) {
    *why = "too many connections open from this address (" +
           std::to_string(limits_.max_per_client) + "); close some or retry later";
    if (mine == 0) clients_.erase(client);
    return false;
  }
  ++mine;
  ++open_;
  return true;
}

void GuardedServer::Release(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  --open_;
  auto it = clients_.find(client);
  if (it != clients_.end() && --it->second <= 0) clients_.erase(it);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  const std::string client = Address(sock, /*peer=*/true, nullptr);
  std::string why;
  bool served_ok = false;
  if (!Admit(client, &why)) {
    RefuseBusy(sock, why);
  } else {
    DeadlineStream stream(sock, Ms(read_timeout_sec_, read_timeout_usec_),
                          Ms(write_timeout_sec_, write_timeout_usec_));
    const auto idle = std::chrono::seconds(keep_alive_timeout_sec_);
    for (int served = 0; served < limits_.max_requests_per_connection; ++served) {
      // Idle between requests (and before the first) up to the keep-alive timeout, in slices
      // so that a stop is seen; the header deadline starts with the request's first byte.
      bool readable = false;
      for (auto waited = std::chrono::milliseconds(0); waited < idle && !Stopping();
           waited += std::chrono::milliseconds(200)) {
        readable = stream.HasBuffered() || WaitFor(sock, POLLIN, std::chrono::milliseconds(200));
        if (readable) break;
      }
      if (!readable || Stopping()) break;
      stream.Arm(Clock::now() + limits_.header_timeout);
      const bool last = served + 1 == limits_.max_requests_per_connection;
      bool connection_closed = false;
      served_ok = process_request(stream, last, connection_closed,
                                  [&stream](httplib::Request&) { stream.Disarm(); });
      if (!served_ok || connection_closed || last) break;
    }
    Release(client);
  }
  shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return served_ok;
}

}  // namespace xrl::server::http
