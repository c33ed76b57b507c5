// xrl.v1.EnvironmentService: validates requests, converts them, and delegates to core/envs and
// the SessionManager. Thread-safe (all state lives in the SessionManager).
#ifndef XRL_SERVER_ENVIRONMENT_SERVICE_H_
#define XRL_SERVER_ENVIRONMENT_SERVICE_H_

#include "server/auth.h"
#include "server/env_registrations.h"
#include "server/session_manager.h"
#include "xrl/v1/environment.grpc.pb.h"

namespace xrl::server {

class EnvironmentServiceImpl final : public xrl::v1::EnvironmentService::Service {
 public:
  // `sessions`, `auth` and `registrations` must outlive the service. Without `registrations`,
  // AddEnv and RemoveEnv answer FAILED_PRECONDITION and only built-ins are listed.
  EnvironmentServiceImpl(SessionManager* sessions, const TokenAuth* auth,
                         EnvRegistrations* registrations = nullptr)
      : sessions_(sessions), auth_(auth), registrations_(registrations) {}

  grpc::Status ListEnvironments(grpc::ServerContext* context,
                                const xrl::v1::ListEnvironmentsRequest* request,
                                xrl::v1::ListEnvironmentsResponse* response) override;
  grpc::Status ResetSession(grpc::ServerContext* context,
                            const xrl::v1::ResetSessionRequest* request,
                            xrl::v1::ResetSessionResponse* response) override;
  grpc::Status StepSession(grpc::ServerContext* context, const xrl::v1::StepSessionRequest* request,
                           xrl::v1::StepResponse* response) override;
  grpc::Status CloseSession(grpc::ServerContext* context,
                            const xrl::v1::CloseSessionRequest* request,
                            xrl::v1::CloseSessionResponse* response) override;
  grpc::Status StepFromState(grpc::ServerContext* context,
                             const xrl::v1::StepFromStateRequest* request,
                             xrl::v1::StepResponse* response) override;
  grpc::Status AddEnv(grpc::ServerContext* context, const xrl::v1::AddEnvRequest* request,
                      xrl::v1::AddEnvResponse* response) override;
  grpc::Status RemoveEnv(grpc::ServerContext* context, const xrl::v1::RemoveEnvRequest* request,
                         xrl::v1::RemoveEnvResponse* response) override;

 private:
  SessionManager* sessions_;         // not owned
  const TokenAuth* auth_;            // not owned
  EnvRegistrations* registrations_;  // not owned; may be null
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ENVIRONMENT_SERVICE_H_
