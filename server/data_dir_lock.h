// The exclusive lock that makes one xrld the only user of a data directory's job database.
#ifndef XRL_SERVER_DATA_DIR_LOCK_H_
#define XRL_SERVER_DATA_DIR_LOCK_H_

#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

// Holds an exclusive flock(2) on `<dir>/xrld.lock` for as long as the object lives; the file
// holds the holder's pid (text), so that a refused server can name it. The kernel drops the lock
// when its process dies in any way (SIGKILL included): a stale file never blocks a restart.
// Movable, not copyable; not thread-safe.
class DataDirLock {
 public:
  static constexpr char kFileName[] = "xrld.lock";

  // Takes the lock on `dir` (which must exist) without waiting. FAILED_PRECONDITION naming the
  // directory and the other process's pid while another process (or another DataDirLock in this
  // one) holds it; INTERNAL when the file cannot be opened or written.
  static absl::StatusOr<DataDirLock> Acquire(const std::string& dir);

  DataDirLock(DataDirLock&& other) noexcept;
  DataDirLock& operator=(DataDirLock&& other) noexcept;
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;
  // Releases the lock (the file stays, with the last holder's pid).
  ~DataDirLock();

 private:
  explicit DataDirLock(int fd) : fd_(fd) {}
  int fd_ = -1;  // owned; -1 after a move
};

}  // namespace xrl::server

#endif  // XRL_SERVER_DATA_DIR_LOCK_H_
