#include "client/report_bundle.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/util/base64.h"
#include "core/util/json_parse.h"

namespace xrl::client {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxPathBytes = 1024;
// A bundle is three levels deep; anything much deeper is not one.
constexpr int kMaxJsonDepth = 16;

struct BundleFile {
  std::string path;
  std::string bytes;
};

absl::StatusOr<std::vector<BundleFile>> ParseBundle(const std::string& bundle_json) {
  const absl::Status not_a_bundle =
      absl::InvalidArgumentError("not a report bundle (format xrl.report_bundle)");
  absl::StatusOr<nlohmann::json> parsed =
      util::ParseJson(bundle_json, "report bundle", {.max_depth = kMaxJsonDepth});
  if (!parsed.ok() || !parsed->is_object()) return not_a_bundle;
  const nlohmann::json& bundle = *parsed;
  const auto format = bundle.find("format");
  const auto files = bundle.find("files");
  if (format == bundle.end() || !format->is_string() || *format != "xrl.report_bundle" ||
      files == bundle.end() || !files->is_array()) {
    return not_a_bundle;
  }
  std::vector<BundleFile> out;
  std::set<std::string> paths;
  for (const nlohmann::json& f : *files) {
    const auto path = f.is_object() ? f.find("path") : f.end();
    const auto base64 = f.is_object() ? f.find("base64") : f.end();
    if (!f.is_object() || path == f.end() || !path->is_string() || base64 == f.end() ||
        !base64->is_string()) {
      return absl::InvalidArgumentError("report bundle: every file needs 'path' and 'base64'");
    }
    const std::string& name = path->get_ref<const std::string&>();
    if (absl::Status s = CheckBundlePath(name); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("report bundle: ", s.message()));
    }
    if (!paths.insert(name).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("report bundle: '", name, "' is listed twice"));
    }
    absl::StatusOr<std::string> bytes = util::Base64Decode(base64->get<std::string>());
    if (!bytes.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("report bundle: ", name, ": ", bytes.status().message()));
    }
    out.push_back({name, *std::move(bytes)});
  }
  // "a" and "a/b" cannot both be files.
  for (const BundleFile& f : out) {
    for (size_t slash = f.path.find('/'); slash != std::string::npos;
         slash = f.path.find('/', slash + 1)) {
      if (paths.count(f.path.substr(0, slash)) > 0) {
        return absl::InvalidArgumentError(absl::StrCat("report bundle: '", f.path.substr(0, slash),
                                                       "' is both a file and a directory"));
      }
    }
  }
  return out;
}

// Walks `relative` below `dir` through what already exists: no component may be a symlink,
// every existing parent must be a directory and the file itself must not be one.
absl::Status CheckExistingComponents(const fs::path& dir, const std::string& relative) {
  fs::path at = dir;
  const std::vector<std::string> parts = absl::StrSplit(relative, '/');
  for (size_t k = 0; k < parts.size(); ++k) {
    at /= parts[k];
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(at, ec);
    if (ec || !fs::exists(st)) return absl::OkStatus();  // nothing below it exists either
    const bool last = k + 1 == parts.size();
    if (fs::is_symlink(st)) {
      return absl::FailedPreconditionError(
          absl::StrCat("report bundle: '", at.string(), "' is a symlink: not writing through it"));
    }
    if (!last && !fs::is_directory(st)) {
      return absl::FailedPreconditionError(
          absl::StrCat("report bundle: '", at.string(), "' exists and is not a directory"));
    }
    if (last && fs::is_directory(st)) {
      return absl::FailedPreconditionError(
          absl::StrCat("report bundle: '", at.string(), "' is a directory"));
    }
  }
  return absl::OkStatus();
}

absl::Status Errno(const std::string& what, const std::string& path) {
  return absl::InternalError(absl::StrCat(what, " '", path, "': ", std::strerror(errno)));
}

// Writes `bytes` to a temporary name beside `path` that must not exist yet (so no symlink placed
// there is followed), then renames it over `path`.
absl::Status WriteNoFollow(const std::string& path, const std::string& bytes) {
  const std::string tmp = absl::StrCat(path, ".part.", ::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("cannot create", tmp);
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const absl::Status s = Errno("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const absl::Status s = Errno("cannot write", tmp);
    ::unlink(tmp.c_str());
    return s;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const absl::Status s = Errno("cannot rename onto", path);
    ::unlink(tmp.c_str());
    return s;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckBundlePath(const std::string& path) {
  auto refuse = [&path](const char* why) {
    return absl::InvalidArgumentError(absl::StrCat("unsafe path '", path, "': ", why));
  };
  if (path.empty()) return refuse("empty");
  if (path.size() > kMaxPathBytes) return refuse("longer than 1024 bytes");
  if (path.front() == '/') return refuse("absolute");
  for (char c : path) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '/';
    if (!ok) return refuse("characters outside [A-Za-z0-9._/-]");
  }
  for (absl::string_view part : absl::StrSplit(path, '/')) {
    if (part.empty()) return refuse("an empty component");
    if (part == "." || part == "..") return refuse("a '.' or '..' component");
  }
  return absl::OkStatus();
}

absl::Status CheckReportDestination(const std::string& dir, bool overwrite) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);  // follows a symlink: the user named it
  if (ec || !fs::exists(st)) return absl::OkStatus();
  if (!fs::is_directory(st)) {
    return absl::FailedPreconditionError(
        absl::StrCat("report folder '", dir, "' exists and is not a directory"));
  }
  if (fs::is_empty(dir, ec) && !ec) return absl::OkStatus();
  if (!overwrite) {
    return absl::FailedPreconditionError(
        absl::StrCat("report folder '", dir,
                     "' exists and is not empty: choose another --out, or pass --overwrite to "
                     "replace it whole"));
  }
  if (!fs::is_regular_file(fs::symlink_status(fs::path(dir) / "index.html", ec))) {
    return absl::FailedPreconditionError(
        absl::StrCat("report folder '", dir,
                     "' holds no index.html: it is not a report, --overwrite does not empty it"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::string>> WriteReportBundle(const std::string& bundle_json,
                                                           const std::string& dir, bool overwrite) {
  absl::StatusOr<std::vector<BundleFile>> files = ParseBundle(bundle_json);
  if (!files.ok()) return files.status();
  // Without `overwrite` the more precise refusals (a symlink in the way) come first.
  for (const BundleFile& f : *files) {
    if (overwrite) break;
    if (absl::Status s = CheckExistingComponents(dir, f.path); !s.ok()) return s;
  }
  if (absl::Status s = CheckReportDestination(dir, overwrite); !s.ok()) return s;
  if (overwrite && fs::is_directory(dir)) {
    // Entries are removed, never followed: remove_all on a symlink removes the link.
    std::error_code ec;
    std::vector<fs::path> entries;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
      entries.push_back(e.path());
    if (ec) return absl::InternalError(absl::StrCat("cannot list ", dir, ": ", ec.message()));
    for (const fs::path& e : entries) {
      fs::remove_all(e, ec);
      if (ec) {
        return absl::InternalError(absl::StrCat("cannot remove ", e.string(), ": ", ec.message()));
      }
    }
  }
  std::vector<std::string> written;
  for (const BundleFile& f : *files) {
    const fs::path full = fs::path(dir) / f.path;
    std::error_code ec;
    fs::create_directories(full.parent_path(), ec);
    if (ec) {
      return absl::InternalError(
          absl::StrCat("cannot create ", full.parent_path().string(), ": ", ec.message()));
    }
    if (absl::Status s = WriteNoFollow(full.string(), f.bytes); !s.ok()) return s;
    written.push_back(f.path);
  }
  return written;
}

}  // namespace xrl::client
