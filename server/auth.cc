#include "server/auth.h"

#include "core/util/secret_file.h"

namespace xrl::server {

absl::StatusOr<TokenAuth> TokenAuth::FromFile(const std::string& path) {
  absl::StatusOr<util::SecretFile> file = util::ReadSecretFile(path, "--auth-token-file");
  if (!file.ok()) return file.status();
  if (file->exposed) {
    return absl::PermissionDeniedError(
        util::ExposedSecretMessage(path, "--auth-token-file", file->mode));
  }
  TokenAuth auth;
  auth.token_ = std::move(file->secret);
  return auth;
}

bool TokenAuth::Allows(std::string_view got) const {
  if (token_.empty()) return true;
  const std::string expected = "Bearer " + token_;
  // Every byte of `expected` is compared, whatever `got` holds: a short or long `got` costs the
  // same as a right one, so timing tells nothing about the token.
  unsigned char diff = got.size() == expected.size() ? 0 : 1;
  for (size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < got.size() ? static_cast<unsigned char>(got[i]) : 0;
    diff |= g ^ static_cast<unsigned char>(expected[i]);
  }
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
