#include "core/util/secret_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace xrl::util {
namespace {
constexpr off_t kMaxSecretFileBytes = 64 << 10;
}  // namespace

absl::StatusOr<SecretFile> ReadSecretFile(const std::string& path, absl::string_view flag) {
  const std::string where = absl::StrCat(flag, " '", path, "'");
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    return absl::NotFoundError(absl::StrCat(where, ": ", std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) return absl::InvalidArgumentError(where + ": not a regular file");
  if (st.st_size > kMaxSecretFileBytes) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": ", st.st_size,
                                                   " bytes; a token file holds one line "
                                                   "(at most 65536 bytes)"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::PermissionDeniedError(absl::StrCat(where, ": cannot be read"));
  std::string line;
  std::getline(in, line);
  SecretFile out;
  out.secret = std::string(absl::StripAsciiWhitespace(line));
  if (out.secret.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, " is empty (the token is its first line)"));
  }
  out.mode = static_cast<unsigned>(st.st_mode) & 07777u;
  out.exposed = (out.mode & 077u) != 0;
  return out;
}

std::string ExposedSecretMessage(const std::string& path, absl::string_view flag, unsigned mode) {
  return absl::StrFormat(
      "%s '%s' is readable or writable by others (mode %04o): run chmod 600 '%s'", flag, path, mode,
      path);
}

}  // namespace xrl::util
