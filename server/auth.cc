#include "server/auth.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"

namespace xrl::server {

absl::StatusOr<TokenAuth> TokenAuth::FromFile(const std::string& path) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  std::string token(absl::StripAsciiWhitespace(text->substr(0, text->find('\n'))));
  if (token.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("--auth-token-file '", path, "' is empty"));
  }
  TokenAuth auth;
  auth.token_ = std::move(token);
  return auth;
}

bool TokenAuth::Allows(std::string_view got) const {
  if (token_.empty()) return true;
  const std::string expected = "Bearer " + token_;
  // Constant-time comparison of equal-length values.
  unsigned char diff = got.size() == expected.size() ? 0 : 1;
  for (size_t i = 0; i < expected.size() && i < got.size(); ++i) diff |= got[i] ^ expected[i];
  return diff == 0;
}

grpc::Status TokenAuth::Check(const grpc::ServerContext* context) const {
  if (token_.empty()) return grpc::Status::OK;
  const auto& metadata = context->client_metadata();
  auto it = metadata.find("authorization");
  if (it != metadata.end() && Allows(std::string_view(it->second.data(), it->second.size()))) {
    return grpc::Status::OK;
  }
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                      "missing or invalid bearer token (xrlctl --token-file)");
}

}  // namespace xrl::server
