// Running an external program (Graphviz, gnuplot) to completion.
#ifndef XRL_CORE_UTIL_SUBPROCESS_H_
#define XRL_CORE_UTIL_SUBPROCESS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace xrl::util {

// Runs argv[0] (looked up on PATH) with the arguments in `argv`, in directory `cwd` (empty: the
// current one), with stdin from /dev/null and stdout + stderr appended to `log_path`. Returns OK
// when it exits with status 0; FailedPreconditionError naming the program when it is not
// installed; InternalError with the log's last lines otherwise. Thread-safe (posix_spawn).
absl::Status RunProgram(const std::vector<std::string>& argv, const std::string& cwd,
                        const std::string& log_path);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_SUBPROCESS_H_
