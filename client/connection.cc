#include "client/connection.h"

#include <grpcpp/grpcpp.h>

namespace xrl::client {

EnvClient MakeEnvClient(const GlobalOptions& global) {
  grpc::ChannelArguments args;
  // Fail fast (UNAVAILABLE) when xrld is not running instead of retrying for the whole deadline.
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 0);
  auto channel = grpc::CreateCustomChannel(global.server, grpc::InsecureChannelCredentials(), args);
  return EnvClient(channel, global.server, global.timeout_seconds);
}

}  // namespace xrl::client
