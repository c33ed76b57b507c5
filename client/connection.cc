#include "client/connection.h"

#include <grpcpp/grpcpp.h>

#include "absl/strings/str_cat.h"
#include "client/bounded_read.h"
#include "client/command_error.h"

namespace xrl::client {
namespace {

std::shared_ptr<grpc::Channel> MakeChannel(const GlobalOptions& global) {
  grpc::ChannelArguments args;
  // Fail fast (UNAVAILABLE) when xrld is not running instead of retrying for the whole deadline.
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 0);
  // A full-view job (a frontier pipeline's result, a long training curve) can pass gRPC's 4 MiB
  // default; listings are paged by the server at about 4 MiB. Artifacts stream in 1 MiB chunks.
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  if (global.tls_ca.empty()) {
    return grpc::CreateCustomChannel(global.server, grpc::InsecureChannelCredentials(), args);
  }
  // A PEM bundle of root certificates is a few hundred KiB at most.
  absl::StatusOr<std::string> roots = ReadFileAtMost(global.tls_ca, size_t{4} << 20);
  if (!roots.ok()) {
    throw CommandError(kExitUsage, absl::StrCat("--tls-ca: ", roots.status().message()));
  }
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = *roots;
  return grpc::CreateCustomChannel(global.server, grpc::SslCredentials(ssl), args);
}

}  // namespace

EnvClient MakeEnvClient(const GlobalOptions& global) {
  return EnvClient(MakeChannel(global), global.server, global.timeout_seconds, global.token);
}

JobClient MakeJobClient(const GlobalOptions& global) {
  return JobClient(MakeChannel(global), global.server, global.timeout_seconds, global.token);
}

ArtifactClient MakeArtifactClient(const GlobalOptions& global) {
  return ArtifactClient(MakeChannel(global), global.server, global.timeout_seconds, global.token);
}

}  // namespace xrl::client
