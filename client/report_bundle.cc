#include "client/report_bundle.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "core/util/base64.h"
#include "core/util/file_io.h"

namespace xrl::client {
namespace {

bool SafeRelativePath(const std::string& path) {
  if (path.empty() || path.front() == '/' || path.back() == '/') return false;
  for (char c : path) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '/';
    if (!ok) return false;
  }
  for (const auto& part : std::filesystem::path(path)) {
    if (part == ".." || part == ".") return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<std::vector<std::string>> WriteReportBundle(const std::string& bundle_json,
                                                           const std::string& dir) {
  const nlohmann::json bundle = nlohmann::json::parse(bundle_json, nullptr, false);
  if (bundle.is_discarded() || !bundle.is_object() ||
      bundle.value("format", "") != "xrl.report_bundle" || !bundle.contains("files") ||
      !bundle["files"].is_array()) {
    return absl::InvalidArgumentError("not a report bundle (format xrl.report_bundle)");
  }
  std::vector<std::pair<std::string, std::string>> files;
  for (const nlohmann::json& f : bundle["files"]) {
    if (!f.is_object() || !f.contains("path") || !f["path"].is_string() || !f.contains("base64") ||
        !f["base64"].is_string()) {
      return absl::InvalidArgumentError("report bundle: every file needs 'path' and 'base64'");
    }
    const std::string path = f["path"];
    if (!SafeRelativePath(path)) {
      return absl::InvalidArgumentError(absl::StrCat("report bundle: unsafe path '", path, "'"));
    }
    absl::StatusOr<std::string> bytes = util::Base64Decode(f["base64"]);
    if (!bytes.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("report bundle: ", path, ": ", bytes.status().message()));
    }
    files.emplace_back(path, *std::move(bytes));
  }
  std::vector<std::string> written;
  for (const auto& [path, bytes] : files) {
    const std::filesystem::path full = std::filesystem::path(dir) / path;
    std::error_code ec;
    std::filesystem::create_directories(full.parent_path(), ec);
    if (ec) {
      return absl::InternalError(
          absl::StrCat("cannot create ", full.parent_path().string(), ": ", ec.message()));
    }
    if (absl::Status s = util::WriteFileAtomically(full.string(), bytes); !s.ok()) return s;
    written.push_back(path);
  }
  return written;
}

}  // namespace xrl::client
