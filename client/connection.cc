#include "client/connection.h"

#include <grpcpp/grpcpp.h>

namespace xrl::client {
namespace {

std::shared_ptr<grpc::Channel> MakeChannel(const GlobalOptions& global) {
  grpc::ChannelArguments args;
  // Fail fast (UNAVAILABLE) when xrld is not running instead of retrying for the whole deadline.
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 0);
  return grpc::CreateCustomChannel(global.server, grpc::InsecureChannelCredentials(), args);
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
