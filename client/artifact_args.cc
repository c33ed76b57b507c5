#include "client/artifact_args.h"

#include <iostream>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "core/util/file_io.h"

namespace xrl::client {

void Emit(const std::string& content, const std::string& path) {
  if (path.empty()) {
    std::cout << content;
    if (!content.empty() && content.back() != '\n') std::cout << "\n";
    return;
  }
  ThrowIfError(util::WriteFileAtomically(path, content), absl::StrCat("--out ", path));
}

}  // namespace xrl::client
