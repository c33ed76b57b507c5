// The per-process scratch directory under the data dir (report building, dashboard downloads).
#ifndef XRL_SERVER_SCRATCH_DIR_H_
#define XRL_SERVER_SCRATCH_DIR_H_

#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

// Creates `parent`/run-<pid> for this process (mode 0700) and removes what earlier processes
// left in `parent`: every run-<pid> whose process no longer exists, and any other entry (scratch
// of versions before this layout). A live process's directory is never touched, so two servers
// may share `parent`. Returns the new directory. A SIGKILL during report building therefore
// leaves its scratch only until the next start.
absl::StatusOr<std::string> MakeScratchDir(const std::string& parent);

}  // namespace xrl::server

#endif  // XRL_SERVER_SCRATCH_DIR_H_
