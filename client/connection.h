// Builds the gRPC channel and clients for a verb from the global options.
#ifndef XRL_CLIENT_CONNECTION_H_
#define XRL_CLIENT_CONNECTION_H_

#include "client/artifact_client.h"
#include "client/env_client.h"
#include "client/global_options.h"
#include "client/job_client.h"

namespace xrl::client {

EnvClient MakeEnvClient(const GlobalOptions& global);
JobClient MakeJobClient(const GlobalOptions& global);
ArtifactClient MakeArtifactClient(const GlobalOptions& global);

}  // namespace xrl::client

#endif  // XRL_CLIENT_CONNECTION_H_
